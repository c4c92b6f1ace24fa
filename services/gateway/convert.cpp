#include "gateway/convert.hpp"

#include <cmath>

#include <fmt/format.h>

#include "bus/strings.hpp"
#include "gateway/api_util.hpp"
#include "messages/row_major.hpp"

namespace ldst::gateway {

// RunRow::state (store.hpp RunState) is written into CalibrationRun.state by value (FillRunCommon).
static_assert(static_cast<int>(RunState::kPending) == v1::CalibrationRun::PENDING);
static_assert(static_cast<int>(RunState::kCollecting) == v1::CalibrationRun::COLLECTING);
static_assert(static_cast<int>(RunState::kRunning) == v1::CalibrationRun::RUNNING);
static_assert(static_cast<int>(RunState::kSucceeded) == v1::CalibrationRun::SUCCEEDED);
static_assert(static_cast<int>(RunState::kFailed) == v1::CalibrationRun::FAILED);
static_assert(v1::CalibrationRun::State_MAX == v1::CalibrationRun::FAILED,
              "a CalibrationRun.State the store's RunState does not have");
namespace {

constexpr std::int64_t kNsPerSecond = 1000000000;

double NumberOr(const io::JsonValue& json, std::string_view key, double fallback) {
  const io::JsonValue* v = json.Find(key);
  return v != nullptr && v->is_number() && std::isfinite(v->AsNumber()) ? v->AsNumber() : fallback;
}

}  // namespace

google::protobuf::Timestamp TimestampOf(std::int64_t ns) {
  google::protobuf::Timestamp t;
  std::int64_t seconds = ns / kNsPerSecond;
  std::int64_t nanos = ns % kNsPerSecond;
  if (nanos < 0) {
    nanos += kNsPerSecond;
    seconds -= 1;
  }
  t.set_seconds(seconds);
  t.set_nanos(static_cast<std::int32_t>(nanos));
  return t;
}

std::int64_t NsOf(const google::protobuf::Timestamp& t) {
  return t.seconds() * kNsPerSecond + t.nanos();
}

bool ValidTimestamp(const google::protobuf::Timestamp& t) {
  // int64 ns covers 1677-09-21 .. 2262-04-11.
  constexpr std::int64_t kMinSeconds = -9223372036LL + 1, kMaxSeconds = 9223372036LL - 1;
  return t.nanos() >= 0 && t.nanos() < kNsPerSecond && t.seconds() >= kMinSeconds &&
         t.seconds() <= kMaxSeconds;
}

v1::ReferencePoint ToProto(const ReferencePointRow& row) {
  v1::ReferencePoint p;
  p.set_name(ReferencePointName(row.reference_id));
  p.set_lat_deg(row.lat_deg);
  p.set_lon_deg(row.lon_deg);
  p.set_height_m(row.height_m);
  p.set_sigma_m(row.sigma_m);
  *p.mutable_create_time() = TimestampOf(row.create_ns);
  return p;
}

v1::AttitudeModel ModelToProto(AttitudeModel model) {
  switch (model) {
    case AttitudeModel::kPaper:
      return v1::ATTITUDE_MODEL_PAPER;
    case AttitudeModel::kTilt:
      return v1::ATTITUDE_MODEL_TILT;
    case AttitudeModel::kEuler:
      return v1::ATTITUDE_MODEL_EULER;
  }
  return v1::ATTITUDE_MODEL_UNSPECIFIED;
}

std::optional<AttitudeModel> ModelFromProto(int model) {
  switch (model) {
    case v1::ATTITUDE_MODEL_UNSPECIFIED:
    case v1::ATTITUDE_MODEL_TILT:
      return AttitudeModel::kTilt;
    case v1::ATTITUDE_MODEL_PAPER:
      return AttitudeModel::kPaper;
    case v1::ATTITUDE_MODEL_EULER:
      return AttitudeModel::kEuler;
    default:
      return std::nullopt;
  }
}

v1::ObservabilityReport ObservabilityFromJson(const io::JsonValue& json) {
  v1::ObservabilityReport report;
  const io::JsonValue* source = &json;
  if (const io::JsonValue* nested = json.Find("report"); nested != nullptr && nested->is_object())
    source = nested;
  if (!source->is_object()) return report;
  const io::JsonValue& r = *source;
  report.set_parameters(
      static_cast<std::int32_t>(NumberOr(r, "parameters_asked", NumberOr(r, "parameters", 0))));
  report.set_rank(static_cast<std::int32_t>(NumberOr(r, "rank", 0)));
  report.set_numerical_rank(static_cast<std::int32_t>(NumberOr(r, "numerical_rank", 0)));
  report.set_condition_number(NumberOr(r, "condition_number", 0));
  if (const io::JsonValue* sv = r.Find("singular_values"); sv != nullptr && sv->is_array()) {
    for (const io::JsonValue& v : sv->AsArray())
      if (v.is_number()) report.add_singular_values(v.AsNumber());
  }
  if (const io::JsonValue* und = r.Find("undetermined"); und != nullptr && und->is_array()) {
    for (const io::JsonValue& entry : und->AsArray()) {
      if (!entry.is_object()) continue;
      v1::ParameterCombination* c = report.add_undetermined();
      if (const io::JsonValue* text = entry.Find("combination");
          text != nullptr && text->is_string())
        c->set_text(text->AsString());
      else if (const io::JsonValue* t2 = entry.Find("text"); t2 != nullptr && t2->is_string())
        c->set_text(t2->AsString());
      c->set_information(NumberOr(entry, "information", 0));
      if (const io::JsonValue* terms = entry.Find("terms");
          terms != nullptr && terms->is_object()) {
        for (const auto& [name, value] : terms->AsObject())
          if (value.is_number()) (*c->mutable_terms())[name] = value.AsNumber();
      }
    }
  }
  report.set_sightings_used(
      static_cast<std::uint32_t>(std::max(0.0, NumberOr(r, "sightings_used", 0))));
  report.set_outliers(static_cast<std::uint32_t>(std::max(0.0, NumberOr(r, "outliers", 0))));
  if (const io::JsonValue* text = r.Find("text"); text != nullptr && text->is_string()) {
    report.set_text(text->AsString());
  } else {
    std::string out =
        fmt::format("rank {} of {} parameters, condition number {:g}, {} sightings ({} outliers)",
                    report.rank(), report.parameters(), report.condition_number(),
                    report.sightings_used(), report.outliers());
    if (report.undetermined_size() > 0) {
      out += "; undetermined (held at prior):";
      for (const v1::ParameterCombination& c : report.undetermined())
        out += fmt::format(" [{}, information {:g}]", c.text(), c.information());
    }
    if (const io::JsonValue* m = r.Find("message");
        m != nullptr && m->is_string() && !m->AsString().empty())
      out += "; " + m->AsString();
    report.set_text(out);
  }
  return report;
}

v1::ObservabilityReport ObservabilityFromJsonText(const std::string& text) {
  if (text.empty()) return {};
  Result<io::JsonValue> json = io::ParseJson(text);
  if (!json.ok()) {
    v1::ObservabilityReport report;
    report.set_text(text);  // not JSON: keep it for people
    return report;
  }
  return ObservabilityFromJson(*json);
}

v1::Calibration ToProto(const CalibrationRow& row, bool active) {
  const msg::PublishedCalibration& p = row.published;
  const Calibration& c = p.calibration;
  v1::Calibration out;
  out.set_name(CalibrationName(c.tracker_id, c.calibration_id));
  out.set_calibration_id(c.calibration_id);
  out.set_version(p.version);
  out.set_model(ModelToProto(c.model));
  for (Param param : AllParams()) {
    (*out.mutable_parameters())[std::string(ParamName(param))] = c.values(Index(param));
    out.add_covariance_order(std::string(ParamName(param)));
  }
  for (Param param : ParamsOf(c.estimated)) out.add_estimated(std::string(ParamName(param)));
  for (int i = 0; i < kParamCount; ++i)
    for (int j = 0; j < kParamCount; ++j) out.add_covariance(c.covariance(i, j));
  *out.mutable_observability() = ObservabilityFromJsonText(p.report_json);
  // The topic's own summary numbers win over a report that lacks them.
  if (out.observability().rank() == 0) out.mutable_observability()->set_rank(p.rank);
  if (out.observability().condition_number() == 0)
    out.mutable_observability()->set_condition_number(p.condition_number);
  if (out.observability().sightings_used() == 0)
    out.mutable_observability()->set_sightings_used(p.sightings_used);
  out.set_active(active);
  *out.mutable_create_time() = TimestampOf(p.created_ns);
  return out;
}

namespace {

// The members CalibrationRun and NetworkCalibrationRun share, from a run row.
template <typename Run>
void FillRunCommon(const RunRow& row, Run* run) {
  run->set_model(ModelToProto(row.model));
  for (const std::string& p : row.params) run->add_params(p);
  if (row.window_end_ns > 0) {
    *run->mutable_window()->mutable_start_time() = TimestampOf(row.window_start_ns);
    *run->mutable_window()->mutable_end_time() = TimestampOf(row.window_end_ns);
  } else {
    run->mutable_collect()->set_count(row.collect_count);
    run->mutable_collect()->mutable_timeout()->set_seconds(row.timeout_ms / 1000);
    run->mutable_collect()->mutable_timeout()->set_nanos(
        static_cast<std::int32_t>(row.timeout_ms % 1000) * 1000000);
  }
  run->set_state(static_cast<v1::CalibrationRun::State>(static_cast<int>(row.state)));
  run->set_sightings_collected(row.sightings_collected);
  run->set_sightings_needed(row.sightings_needed);
  run->set_error_code(row.error_code);
  run->set_error_message(row.error_message);
  *run->mutable_create_time() = TimestampOf(row.create_ns);
  *run->mutable_update_time() = TimestampOf(row.update_ns);
}

}  // namespace

v1::CalibrationRun ToProto(const RunRow& row) {
  v1::CalibrationRun run;
  run.set_name(RunName(row.tracker_id, row.run_id));
  FillRunCommon(row, &run);
  if (!row.calibration_id.empty())
    run.set_calibration(CalibrationName(row.tracker_id, row.calibration_id));
  if (!row.result_json.empty())
    *run.mutable_observability() = ObservabilityFromJsonText(row.result_json);
  return run;
}

v1::NetworkCalibrationRun ToNetworkProto(const RunRow& row) {
  v1::NetworkCalibrationRun run;
  // The stored result holds only the result members; a row without one (or a broken one)
  // has none.
  if (!row.network_result_pb.empty() && !run.ParseFromString(row.network_result_pb)) run.Clear();
  run.set_name(NetworkRunName(row.run_id));
  for (const std::string& t : row.trackers) run.add_trackers(TrackerName(t));
  FillRunCommon(row, &run);
  return run;
}

v1::TargetPosition ToProto(const PositionRecord& s) {
  v1::TargetPosition p;
  p.set_tracker(TrackerName(s.tracker_id));
  p.set_target_id(s.target_id);
  *p.mutable_time() = TimestampOf(s.stamp_ns);
  p.set_lat_deg(s.lat_deg);
  p.set_lon_deg(s.lon_deg);
  p.set_height_m(s.height_m);
  p.set_ecef_x_m(s.ecef_m.x());
  p.set_ecef_y_m(s.ecef_m.y());
  p.set_ecef_z_m(s.ecef_m.z());
  if ((s.flags & ldst_TARGET_COVARIANCE_VALID) != 0) {
    p.mutable_covariance_enu_m2()->Resize(9, 0.0);
    msg::ToRowMajor(s.cov_enu_m2, p.mutable_covariance_enu_m2()->mutable_data());
    SetEnuSigmas(p.covariance_enu_m2().data(), &p);
  }
  if (!s.calibration_id.empty()) p.set_calibration(CalibrationName(s.tracker_id, s.calibration_id));
  p.set_calibration_version(s.calibration_version);
  p.set_flags(s.flags);
  p.set_observation_sequence(s.observation_sequence);
  return p;
}

v1::NetworkTarget ToProto(const ldst_NetworkTargetResult& t) {
  v1::NetworkTarget p;
  p.set_target_id(bus::FromFixed(t.target_id));
  p.set_lat_deg(t.lat_deg);
  p.set_lon_deg(t.lon_deg);
  p.set_height_m(t.height_m);
  p.set_ecef_x_m(t.ecef_x_m);
  p.set_ecef_y_m(t.ecef_y_m);
  p.set_ecef_z_m(t.ecef_z_m);
  SetEnuSigmas(t.cov_enu_m2, &p);
  for (double c : t.cov_enu_m2) p.add_covariance_enu_m2(c);
  p.set_sightings(t.sightings);
  p.set_trackers(t.trackers);
  p.set_constrains_trackers(t.constrains_trackers);
  return p;
}

v1::PositionGap ToProto(const PositionGapRow& row) {
  v1::PositionGap gap;
  gap.set_tracker(TrackerName(row.tracker_id));
  if (row.start_ns != 0) *gap.mutable_start_time() = TimestampOf(row.start_ns);
  *gap.mutable_end_time() = TimestampOf(row.end_ns);
  gap.set_last_stored_observation_sequence(row.last_stored_sequence);
  gap.set_next_observation_sequence(row.next_sequence);
  gap.set_lost_observation_sequence(row.lost_sequence);
  *gap.mutable_detect_time() = TimestampOf(row.detect_ns);
  return gap;
}

}  // namespace ldst::gateway
