#pragma once
// Network calibration over untagged sightings (docs/model.md section 12.4): association
// (association.hpp) and the network solve (network_estimator.hpp) in turn. Round 1 associates
// with every tracker at its prior mean and the uncalibrated gates; each later round
// re-associates with the last solve's calibrations (values, and covariances with the held
// directions removed: the gates shrink as the calibration improves) and solves again. It stops
// when an association repeats the previous one (the same targets with the same ids: the ids
// follow from the targets), or after max_rounds solves.

#include <string>
#include <vector>

#include "estimation/association.hpp"
#include "estimation/network_estimator.hpp"

namespace ldst {

struct AssociationRound {
  AssociationStats stats;
  /// Sightings whose fellow sightings (same target) differ from the previous round's (round 1:
  /// 0); target ids alone may be renumbered.
  int changed = 0;
  Status solve;  ///< the network solve's status after this association
};

struct UntaggedNetworkSolution {
  NetworkSolution solution;       ///< the last solve
  NetworkProblem problem;         ///< what it solved: untagged sightings given their target
  AssociationResult association;  ///< the association the last solve used
  std::vector<AssociationRound> rounds;
  /// Per round one line (AssociationStats::ToString and the solve), then the network report.
  std::string Report() const;
};

/// The projector (14 x 14, prior-scaled coordinates theta / prior_sigma) that removes the
/// directions a solution held at the prior for this tracker (summary.observability.undetermined,
/// orthonormalised): I - Q Q^T; the identity when nothing was held.
ParamMatrix HeldDirectionsRemoved(const NetworkTrackerSpec& spec, const EstimationSummary& summary);

/// The association calibration of one tracker of a solution: its estimate, and its covariance
/// with the directions the solution held at the prior projected out.
AssociationCalibration CalibrationForAssociation(const NetworkTrackerSpec& spec,
                                                 const EstimationSummary& summary);

/// Solves `problem` (tagged sightings as they are; untagged ones associated). Without untagged
/// sightings: one EstimateNetwork, no rounds, association.target_of empty. InvalidArgument in
/// solution.status for invalid association options; otherwise as EstimateNetwork.
UntaggedNetworkSolution EstimateUntaggedNetwork(const NetworkProblem& problem,
                                                const NetworkOptions& options = {},
                                                const AssociationOptions& association = {},
                                                int max_rounds = 4);

}  // namespace ldst
