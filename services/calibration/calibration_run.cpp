#include "calibration_run.hpp"

#include <algorithm>

#include "bus/strings.hpp"
#include "estimation/sighting.hpp"
#include "messages/messages.hpp"
#include "model/param_set.hpp"
#include "report/calibration_json.hpp"
#include "service/config.hpp"

namespace ldst::calibration {
namespace {

// kind NETWORK: tracker_id "", tracker_ids >= 1 distinct non-empty ids.
Status ParseNetworkTrackers(const ldst_CalibrationRequest& request, RunSpec* spec) {
  if (!spec->tracker_id.empty())
    return InvalidArgument(
        "tracker_id: must be empty for kind CALIBRATION_REQUEST_NETWORK (the "
        "trackers are in tracker_ids)");
  for (const auto& id : bus::ViewSequence(request.tracker_ids)) {
    std::string tracker = bus::FromFixed(id);
    if (tracker.empty()) return InvalidArgument("tracker_ids: an empty tracker id");
    if (std::find(spec->network_trackers.begin(), spec->network_trackers.end(), tracker) !=
        spec->network_trackers.end())
      return InvalidArgument("tracker_ids: \"" + tracker + "\" is listed twice");
    spec->network_trackers.push_back(std::move(tracker));
  }
  if (spec->network_trackers.empty())
    return InvalidArgument("tracker_ids: at least one tracker is needed");
  return Status::Ok();
}

}  // namespace

Result<RunSpec> ParseRequest(const ldst_CalibrationRequest& request,
                             std::int64_t default_timeout_ms) {
  RunSpec spec;
  spec.request_id = bus::FromFixed(request.request_id);
  spec.tracker_id = bus::FromFixed(request.tracker_id);
  if (spec.request_id.empty()) return InvalidArgument("request_id: must not be empty");
  if (request.kind == ldst_CALIBRATION_REQUEST_NETWORK) {
    if (Status s = ParseNetworkTrackers(request, &spec); !s.ok()) return s;
  } else if (spec.tracker_id.empty()) {
    return InvalidArgument("tracker_id: must not be empty");
  } else if (!bus::ViewSequence(request.tracker_ids).empty()) {
    return InvalidArgument("tracker_ids: only meaningful for kind CALIBRATION_REQUEST_NETWORK");
  }
  spec.calibration_id = bus::FromFixed(request.calibration_id);
  switch (request.kind) {
    case ldst_CALIBRATION_REQUEST_ACTIVATE:
      if (spec.calibration_id.empty())
        return InvalidArgument("calibration_id: required for kind CALIBRATION_REQUEST_ACTIVATE");
      spec.activate = true;
      return spec;
    case ldst_CALIBRATION_REQUEST_RUN:
    case ldst_CALIBRATION_REQUEST_NETWORK:
      break;
    default:
      return InvalidArgument("kind: unknown CalibrationRequestKind value " +
                             std::to_string(static_cast<int>(request.kind)));
  }
  if (!spec.calibration_id.empty())
    return InvalidArgument("calibration_id: only meaningful for kind CALIBRATION_REQUEST_ACTIVATE");
  Result<AttitudeModel> model = msg::ModelFromIdl(request.model, "model");
  if (!model.ok()) return model.status();
  spec.model = *model;

  io::JsonValue params = io::JsonValue(io::JsonValue::Object{});
  if (const std::string_view text = bus::ViewDds(request.params); !text.empty()) {
    Result<io::JsonValue> parsed = io::ParseJson(text);
    if (!parsed.ok()) return InvalidArgument("params: not JSON: " + parsed.status().message());
    if (!parsed->is_object()) return InvalidArgument("params: must be a JSON object");
    params = std::move(parsed).value();
  }
  std::vector<std::string> param_items;
  std::string estimator = "auto", loss = "cauchy";
  service::ConfigReader reader(params, "params");
  reader.Strings("params", &param_items)
      .String("estimator", &estimator)
      .String("loss", &loss)
      .Number("random_walk_psd", &spec.random_walk_psd);
  if (Status s = reader.Finish(); !s.ok()) return s;
  spec.params_given = params.Find("params") != nullptr && !params.Find("params")->is_null();

  spec.params = DefaultParams(spec.model);
  if (spec.params_given) {
    Result<std::vector<Param>> chosen = ResolveParamSet(param_items, spec.params, "params.params");
    if (!chosen.ok()) return chosen.status();
    spec.params = std::move(chosen).value();
  }
  Result<EstimatorKind> kind =
      ChooseEstimator(estimator, spec.model, spec.params_given, "params.estimator");
  if (!kind.ok()) return kind.status();
  spec.estimator = *kind;
  Result<RobustLoss> robust = RobustLossFromName(loss, "params.loss");
  if (!robust.ok()) return robust.status();
  spec.loss = *robust;
  if (spec.random_walk_psd < 0.0) return InvalidArgument("params.random_walk_psd: must be >= 0");

  if (request.window_end_ns > 0 || request.window_start_ns > 0) {
    if (!(request.window_start_ns < request.window_end_ns)) {
      return InvalidArgument("window_start_ns: must be < window_end_ns (got " +
                             std::to_string(request.window_start_ns) + " and " +
                             std::to_string(request.window_end_ns) + ")");
    }
    spec.window = true;
    spec.window_start_ns = request.window_start_ns;
    spec.window_end_ns = request.window_end_ns;
  } else {
    if (request.collect_count == 0) {
      return InvalidArgument("collect_count: must be > 0 in collect mode (window_end_ns = 0)");
    }
    if (request.collect_count > kMaxCollectCount) {
      return InvalidArgument("collect_count: at most " + std::to_string(kMaxCollectCount));
    }
    spec.collect_count = request.collect_count;
    spec.timeout_ms = request.timeout_ms == 0 ? default_timeout_ms : request.timeout_ms;
  }
  return spec;
}

namespace {

std::string WithReport(const std::string& what, const EstimationSummary& summary) {
  return what + "; observability: " + summary.observability.ToString();
}

}  // namespace

Result<RunOutcome> Estimate(const RunSpec& spec, const std::vector<Observation>& observations,
                            const std::vector<ReferencePoint>& references, int min_sightings) {
  RunOutcome outcome;
  outcome.sightings_offered = observations.size();
  // Pair each sighting with its reference on its own, so one unknown reference (or a point
  // inside the lever arm) skips that sighting instead of failing the run.
  std::vector<ReferenceSighting> sightings;
  for (std::size_t i = 0; i < observations.size(); ++i) {
    Result<std::vector<ReferenceSighting>> one =
        PrepareReferenceSightings({observations[i]}, references);
    if (!one.ok() || one->size() != 1) {
      ++outcome.sightings_skipped;
      if (outcome.skipped_reason.empty()) {
        outcome.skipped_reason = one.ok() ? "not a reference sighting" : one.status().message();
      }
      continue;
    }
    ReferenceSighting s = std::move(one->front());
    s.source_index = i;
    sightings.push_back(std::move(s));
  }

  EstimatorSpec estimator;
  estimator.kind = spec.estimator;
  estimator.model = spec.model;
  estimator.params = spec.params;
  estimator.loss = spec.loss;
  estimator.random_walk_psd = spec.random_walk_psd;
  Result<EstimationSummary> ran = RunEstimator(estimator, sightings);
  if (!ran.ok()) {
    return ran.status().code() == StatusCode::kInvalidArgument
               ? InvalidArgument("params: " + ran.status().message())
               : ran.status();
  }
  EstimationSummary summary = std::move(ran).value();
  std::string skipped;
  if (outcome.sightings_skipped > 0) {
    skipped = " (" + std::to_string(outcome.sightings_skipped) + " of " +
              std::to_string(observations.size()) + " skipped: " + outcome.skipped_reason + ")";
  }
  if (!summary.status.ok()) {
    const StatusCode code = summary.status.code() == StatusCode::kInvalidArgument
                                ? StatusCode::kInvalidArgument
                                : StatusCode::kFailedPrecondition;
    return Status(code, WithReport(summary.status.message() + skipped, summary));
  }
  if (static_cast<int>(sightings.size()) < min_sightings) {
    return FailedPrecondition(
        WithReport("too few reference sightings: " + std::to_string(sightings.size()) +
                       " usable, at least " + std::to_string(min_sightings) + " needed" + skipped,
                   summary));
  }
  if (!summary.IsSolutionUsable()) {
    return FailedPrecondition(WithReport(
        "unobservable: the sightings determine no parameter direction" + skipped, summary));
  }
  outcome.calibration = summary.ToCalibration("", spec.tracker_id);
  outcome.calibration.calibration_id =
      report::CalibrationIdFor(spec.tracker_id, outcome.calibration.values);
  outcome.report = report::CalibrationToJson(outcome.calibration, summary);
  outcome.summary = std::move(summary);
  return outcome;
}

}  // namespace ldst::calibration
