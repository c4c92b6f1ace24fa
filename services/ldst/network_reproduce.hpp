#pragma once
// `ldst network-reproduce --out DIR [--runs N]` (issue 13): Monte Carlo runs of the network
// scenario family (sim/network_scenario.hpp) and DIR/network_summary.md with pass/fail checks
// computed from the runs: error at 1 km per tracker before and after network calibration (3
// trackers, 20 common targets, no surveyed point) vs the reference-point calibration (2 surveyed
// points, the same number of sightings) vs the sensor floor (the true parameters); error
// against the number of common targets; the gauge cases; NEES of tracker parameters and
// target positions.

#include <ostream>
#include <string>
#include <vector>

namespace ldst::cli {

int RunNetworkReproduce(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace ldst::cli
