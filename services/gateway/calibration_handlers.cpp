// TrackerApiService: calibrations (trackers/{t}/calibrations/{c}) and their activation.
#include "gateway/api_util.hpp"
#include "gateway/call.hpp"
#include "gateway/convert.hpp"
#include "gateway/service.hpp"

namespace ldst::gateway {

using grpc::CallbackServerContext;
using grpc::ServerUnaryReactor;

ServerUnaryReactor* TrackerApiService::GetCalibration(CallbackServerContext* context,
                                                      const v1::GetCalibrationRequest* request,
                                                      v1::Calibration* response) {
  return parts_.gate->Unary(context, "GetCalibration", request->name(), [&](UnaryCall&) -> Reply {
    Result<ChildName> name = ParseTrackerChild("name", request->name(), "calibrations");
    if (!name.ok()) return name.status();
    const std::optional<TrackerInfo> info = parts_.trackers->Tracker(name->tracker);
    const std::string current_id = info ? info->current_calibration_id : "";
    const std::int64_t current_version = info ? info->current_version : 0;
    Result<std::optional<CalibrationRow>> row = std::optional<CalibrationRow>();
    if (name->child == "current") {
      if (current_id.empty())
        return Missing("tracker " + name->tracker +
                       " has no current calibration (none seen on the bus)");
      row = parts_.store->GetCalibrationVersion(name->tracker, current_id, current_version);
    } else {
      row = parts_.store->GetCalibration(name->tracker, name->child);
    }
    if (!row.ok()) return row.status();
    if (!row->has_value()) return Missing(request->name() + " does not exist");
    const CalibrationRow& r = **row;
    *response = ToProto(r, r.published.calibration.calibration_id == current_id);
    return grpc::Status::OK;
  });
}

ServerUnaryReactor* TrackerApiService::ListCalibrations(CallbackServerContext* context,
                                                        const v1::ListCalibrationsRequest* request,
                                                        v1::ListCalibrationsResponse* response) {
  return parts_.gate->Unary(
      context, "ListCalibrations", request->parent(), [&](UnaryCall&) -> Reply {
        Result<std::string> tracker = ParseTrackerName("parent", request->parent());
        if (!tracker.ok()) return tracker.status();
        Result<Page<CalibrationRow>> page = Paginate<CalibrationRow>(
            {request->page_size(), request->page_token(), "calibrations", *tracker, 2},
            [&](const std::vector<std::string>& keys,
                int limit) -> Result<std::vector<CalibrationRow>> {
              Result<std::int64_t> after_version = KeyInt(keys, 0);
              if (!after_version.ok()) return after_version.status();
              Result<std::int64_t> after_seq = KeyInt(keys, 1);
              if (!after_seq.ok()) return after_seq.status();
              return parts_.store->ListCalibrations(*tracker, !keys.empty(), *after_version,
                                                    *after_seq, limit);
            },
            [](const CalibrationRow& r) {
              return std::vector<std::string>{std::to_string(r.published.version),
                                              std::to_string(r.seq)};
            });
        if (!page.ok()) return page.status();
        const std::optional<TrackerInfo> info = parts_.trackers->Tracker(*tracker);
        for (const CalibrationRow& r : page->rows) {
          const bool active =
              info && r.published.calibration.calibration_id == info->current_calibration_id &&
              r.published.version == info->current_version;
          *response->add_calibrations() = ToProto(r, active);
        }
        response->set_next_page_token(page->next_page_token);
        return grpc::Status::OK;
      });
}

ServerUnaryReactor* TrackerApiService::ActivateCalibration(
    CallbackServerContext* context, const v1::ActivateCalibrationRequest* request,
    v1::Calibration* response) {
  return parts_.gate->Unary(
      context, "ActivateCalibration", request->name(), [&](UnaryCall& call) -> Reply {
        Result<ChildName> name = ParseTrackerChild("name", request->name(), "calibrations");
        if (!name.ok()) return name.status();
        if (name->child == "current")
          return Invalid("name: name a calibration by its id, not \"current\"");
        Result<std::optional<CalibrationRow>> row =
            parts_.store->GetCalibration(name->tracker, name->child);
        if (!row.ok()) return row.status();
        if (!row->has_value()) return Missing(request->name() + " does not exist");
        parts_.activations->Start(name->tracker, name->child, call.Defer(), response);
        return Reply::Deferred();
      });
}

}  // namespace ldst::gateway
