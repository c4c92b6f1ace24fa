#pragma once
// What one CalibrationRequest asks for (parsed and checked), and the estimation itself, without
// DDS or SQLite. The estimator is chosen and run as for `ldst calibrate`, by
// common/estimation/estimator_choice.hpp; the parameter set resolved by common/model/param_set.hpp.
//
// CalibrationRequest.params is a JSON object, every member optional:
//   {"params": ["+range_bias_m"] or ["psi_e_rad", "alpha_rad"],   // set, or +/- the model's set
//    "estimator": "auto" | "paper" | "batch" | "recursive",
//    "loss": "cauchy" | "huber" | "none",                          // batch estimator
//    "random_walk_psd": 0.0}    // recursive: attitude-error random walk, rad^2/s (extension)
// An activation is kind CALIBRATION_REQUEST_ACTIVATE with calibration_id (params unused).

#include <cstdint>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "bus/topics.hpp"
#include "estimation/batch_estimator.hpp"
#include "estimation/estimator_choice.hpp"
#include "estimation/summary.hpp"
#include "io/json.hpp"
#include "model/observation.hpp"
#include "model/parameters.hpp"

namespace ldst::calibration {

struct RunSpec {
  std::string request_id;
  std::string tracker_id;
  bool activate = false;  ///< kind ACTIVATE: make calibration_id current again
  /// kind NETWORK: the trackers calibrated together (tracker_id is then ""); empty otherwise.
  std::vector<std::string> network_trackers;
  std::string calibration_id;  ///< activate: the id to roll back to
  AttitudeModel model = AttitudeModel::kTilt;
  std::vector<Param> params;  ///< resolved parameter set
  bool params_given = false;
  EstimatorKind estimator = EstimatorKind::kBatch;  ///< resolved ("auto" chosen)
  RobustLoss loss = RobustLoss::kCauchy;
  double random_walk_psd = 0.0;  ///< rad^2/s
  bool window = false;           ///< true: stored sightings in [window_start_ns, window_end_ns)
  std::int64_t window_start_ns = 0;
  std::int64_t window_end_ns = 0;
  /// collect mode: the next collect_count reference sightings (NETWORK: common-target sightings
  /// of every tracker)
  std::uint32_t collect_count = 0;
  std::int64_t timeout_ms = 60000;  ///< collect mode: give up after this long
};

/// Largest collect_count accepted.
inline constexpr std::uint32_t kMaxCollectCount = 100000;

/// Parses and checks a request. InvalidArgument naming the field ("kind: ...", "model: ...",
/// "params.loss: ...", "collect_count: ...", "tracker_ids: ..."). timeout_ms 0 becomes
/// default_timeout_ms.
Result<RunSpec> ParseRequest(const ldst_CalibrationRequest& request,
                             std::int64_t default_timeout_ms);

/// A successful estimation.
struct RunOutcome {
  EstimationSummary summary;
  Calibration calibration;  ///< id = report::CalibrationIdFor(tracker, values)
  io::JsonValue report;     ///< report::CalibrationToJson (the reply adds "version")
  std::size_t sightings_offered = 0;
  std::size_t sightings_skipped = 0;  ///< unknown reference_id or unusable geometry
  std::string skipped_reason;         ///< the first reason, "" when none skipped
};

/// Estimates from reference sightings (in time order) and the catalog. Sightings whose
/// reference is not in the catalog are skipped (counted). FailedPrecondition, with the
/// observability report in the message, when fewer than `min_sightings` are usable, the
/// estimator fails, or no direction is determined; InvalidArgument for bad estimator options.
Result<RunOutcome> Estimate(const RunSpec& spec, const std::vector<Observation>& observations,
                            const std::vector<ReferencePoint>& references, int min_sightings);

}  // namespace ldst::calibration
