#pragma once
// A network calibration run (CalibrationRequest kind NETWORK, issue 13) without DDS or SQLite:
// the listed trackers' common-target and reference sightings into EstimateNetwork
// (common/estimation/network_estimator.hpp), and its result as new calibrations (one per
// tracker) and estimated targets. All or none: the outcome is an error unless every tracker
// has a usable estimate.

#include <string>
#include <vector>

#include "base/result.hpp"
#include "calibration_run.hpp"
#include "estimation/network_estimator.hpp"
#include "estimation/summary.hpp"
#include "estimation/untagged_network.hpp"
#include "io/json.hpp"
#include "model/observation.hpp"
#include "model/parameters.hpp"

namespace ldst::calibration {

/// One tracker's share of a successful network run.
struct NetworkTrackerOutcome {
  EstimationSummary summary;  ///< estimator "network", this tracker's marginal
  Calibration calibration;    ///< id = report::CalibrationIdFor(tracker, values)
  io::JsonValue report;       ///< report::CalibrationToJson (the reply adds "version")
};

/// A successful network run: trackers in RunSpec::network_trackers order.
struct NetworkOutcome {
  std::vector<NetworkTrackerOutcome> trackers;
  std::vector<NetworkTargetEstimate> targets;  ///< common targets (not reference points)
  std::string report;                          ///< NetworkSolution::Report()
  std::vector<std::string> undetermined;       ///< the held directions in words
  std::vector<std::string> warnings;           ///< NetworkSolution::warnings
  std::size_t sightings_used = 0;              ///< sightings handed to the estimator
  /// Untagged sightings among them (issue 24): one entry per association round (see
  /// estimation/untagged_network.hpp); empty when every sighting was tagged.
  std::vector<AssociationRound> association;
};

/// Estimates the network of spec.network_trackers from `sightings` (common-target sightings
/// with target_id, untagged ones without (associated first: EstimateUntaggedNetwork), reference
/// sightings with reference_id, of those trackers) and the catalog.
/// FailedPrecondition naming the tracker when one has no sighting, and with the network report
/// when the estimator fails, determines nothing, or leaves a tracker with no usable estimate.
/// Every tracker's LDS is `lds` (CalibrationConfig::lds); without params in the request
/// (RunSpec::params_given false) each tracker estimates the network default set (the model's
/// and its range scale).
Result<NetworkOutcome> EstimateNetworkRun(const RunSpec& spec,
                                          const std::vector<Observation>& sightings,
                                          const std::vector<ReferencePoint>& references,
                                          const LdsLinearity& lds);

/// The reply's result JSON of a successful run: {"report", "undetermined", "warnings",
/// "trackers": {tracker_id: cal.json "report" plus "version"}}, and with untagged sightings
/// "association": one object per round {untagged, invalid, tracks, candidate_pairs,
/// pairs_gated, targets, moving_targets, associated, clutter, changed}; versions[i] belongs to
/// outcome.trackers[i].
io::JsonValue NetworkResultJson(const NetworkOutcome& outcome,
                                const std::vector<std::int64_t>& versions);

}  // namespace ldst::calibration
