#pragma once
// One seeded untagged session (sim::SimulateUntaggedSession) solved twice on the same
// sightings: tagged (the truth's target ids, clutter left out, the movers as constant-velocity
// targets) and untagged (EstimateUntaggedNetwork). Shared by the association test and
// tests/bench/association_bench.

#include <cstdint>
#include <vector>

#include "base/result.hpp"
#include "estimation/untagged_network.hpp"
#include "sim/association_score.hpp"
#include "sim/network_scenario.hpp"

namespace ldst::testing {

struct SolveFigures {
  bool usable = false;  ///< every tracker has a usable estimate
  /// estimate - truth of every tracker's estimated parameters (rad), the directions the solve
  /// held at the prior projected out (prior-scaled coordinates; those are the prior's, not the
  /// data's): the part of the error the data determine.
  std::vector<double> error_rad;
  /// Per tracker: NEES over its determined directions (projected error and covariance,
  /// pseudo-inverse of rank dof).
  std::vector<double> nees;
  int dof = 0;  ///< determined directions per tracker (the last tracker's)
};

struct UntaggedCase {
  sim::AssociationScore score;  ///< the final association against the truth
  std::vector<AssociationRound> rounds;
  SolveFigures tagged, untagged;
};

/// Runs one case. The trackers' LDS linearity bound is passed to both solves; max_rounds as
/// EstimateUntaggedNetwork's (1: the association with the uncalibrated gates only).
Result<UntaggedCase> RunUntaggedCase(const sim::UntaggedSession& session, std::uint64_t seed,
                                     const AssociationOptions& association = {},
                                     int max_rounds = 4);

}  // namespace ldst::testing
