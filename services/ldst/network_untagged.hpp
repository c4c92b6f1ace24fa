#pragma once
// The untagged path of `ldst calibrate --network` (issue 24, docs/model.md section 12): when the
// observations hold untagged sightings (an empty target_id and no reference_id) the software
// associates them (estimation/untagged_network.hpp) before and between the network solves.
// DIR/associations.csv then says, per observation row (in file order), what became of it:
//   row,stamp_s,tracker_id,target_id,status
// status "associated" (target_id: the associated target, assoc-NNN), "clutter" (no other
// tracker sees its track: left out), "invalid" (not locatable: left out), "tagged" (target_id
// or reference_id given in the file: used as given).
// `ldst simulate --scenario network:untagged:SPACING_M` makes such a session
// (sim::SimulateUntaggedSession with spacing_m = SPACING_M).

#include <cstdint>
#include <ostream>
#include <string>

#include "base/result.hpp"
#include "estimation/network_estimator.hpp"
#include "sim/simulator.hpp"

namespace ldst::cli {

/// EstimateNetwork when every sighting is tagged (nothing printed, nothing written); else
/// EstimateUntaggedNetwork, one line per association round printed to `out`, and
/// out_dir/associations.csv written (an IoError in the solution's status when it cannot be).
NetworkSolution SolveCalibrateNetwork(const NetworkProblem& problem, const std::string& out_dir,
                                      std::ostream& out);

/// "network:untagged:SPACING_M" (SPACING_M 1..500): an untagged session. InvalidArgument
/// naming the part for anything else.
Result<sim::SimulatedRun> SimulateUntaggedScenario(const std::string& name, std::uint64_t seed,
                                                   std::string* description);

}  // namespace ldst::cli
