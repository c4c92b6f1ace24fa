#include "gateway/run_reply.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "bus/bus.hpp"
#include "gateway/api_util.hpp"
#include "gateway/convert.hpp"
#include "gateway/run_coordinator.hpp"
#include "io/json.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {
namespace {

// A NETWORK reply's result as RunRow::network_result_pb keeps it: a serialized
// NetworkCalibrationRun with only results, targets, report and undetermined.
std::string NetworkResult(const ldst_CalibrationReply& reply) {
  v1::NetworkCalibrationRun result;
  Result<io::JsonValue> json = io::ParseJson(bus::ViewDds(reply.result));
  const io::JsonValue* trackers = json.ok() ? json->Find("trackers") : nullptr;
  if (json.ok()) {
    if (const io::JsonValue* r = json->Find("report"); r != nullptr && r->is_string())
      result.set_report(r->AsString());
    if (const io::JsonValue* u = json->Find("undetermined"); u != nullptr && u->is_array())
      for (const io::JsonValue& d : u->AsArray())
        if (d.is_string()) result.add_undetermined(d.AsString());
  }
  for (const ldst_NetworkCalibrationResult& c : bus::ViewSequence(reply.calibrations)) {
    const std::string tracker = bus::FromFixed(c.tracker_id);
    v1::NetworkTrackerResult* r = result.add_results();
    r->set_tracker(TrackerName(tracker));
    r->set_calibration(CalibrationName(tracker, bus::FromFixed(c.calibration_id)));
    r->set_calibration_version(c.version);
    if (const io::JsonValue* report = trackers != nullptr ? trackers->Find(tracker) : nullptr)
      *r->mutable_observability() = ObservabilityFromJson(*report);
  }
  for (const ldst_NetworkTargetResult& t : bus::ViewSequence(reply.targets))
    *result.add_targets() = ToProto(t);
  return result.SerializeAsString();
}

}  // namespace

bool ApplyReply(const ldst_CalibrationReply& reply, RunRow* r) {
  if (IsTerminal(r->state)) return false;
  const RunRow before = *r;
  const bool network = KindOf(*r) == RunKind::kNetwork;
  const std::int32_t code = reply.status_code;
  if (reply.kind == ldst_CALIBRATION_REPLY_PROGRESS) {
    const ldst_CalibrationProgress& p = reply.progress;
    r->sightings_collected = p.sightings_collected;
    if (p.sightings_needed > 0) r->sightings_needed = p.sightings_needed;
    const bool estimating =
        p.phase == ldst_CALIBRATION_PHASE_ESTIMATING ||
        (r->sightings_needed > 0 && r->sightings_collected >= r->sightings_needed);
    r->state = estimating ? RunState::kRunning : RunState::kCollecting;
  } else if (code == 0) {
    const std::string result = bus::FromDds(reply.result);
    r->state = RunState::kSucceeded;
    r->calibration_id = bus::FromFixed(reply.calibration_id);
    if (network)
      r->network_result_pb = NetworkResult(reply);
    else
      r->result_json = result;
    r->error_code = 0;
    r->error_message.clear();
    if (Result<io::JsonValue> json = io::ParseJson(result); json.ok()) {
      const v1::ObservabilityReport report = ObservabilityFromJson(*json);
      if (report.sightings_used() > 0 && r->collect_count == 0)
        r->sightings_collected = report.sightings_used();
    }
    // A collect run succeeds only once it has all its sightings; the last progress reply may
    // have been superseded before it arrived.
    if (r->collect_count > 0)
      r->sightings_collected = std::max(r->sightings_collected, r->sightings_needed);
  } else {
    const std::string message = bus::FromDds(reply.message);
    r->state = RunState::kFailed;
    r->error_code = GrpcCodeOf(code);
    r->error_message =
        message.empty() ? fmt::format("calibration failed (status {})", code) : message;
    r->result_json = network ? "" : bus::FromDds(reply.result);
  }
  const bool change = r->state != before.state ||
                      r->sightings_collected != before.sightings_collected ||
                      r->sightings_needed != before.sightings_needed;
  if (change) r->update_ns = msg::NowNs();
  return change;
}

}  // namespace ldst::gateway
