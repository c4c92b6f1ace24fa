#pragma once
// `ldst calibrate --network` (issue 13, a fixed contract): network self-calibration of every
// tracker in an observations file from the targets they sight in common (target_id) and any
// surveyed points (reference_id, --references), and `ldst simulate --scenario network:...`.
//
//   ldst calibrate --network --observations FILE [--references FILE] [--model tilt|paper|euler]
//                  [--lds-range-linearity F] [--lds-linearity-threshold-m M]
//                  [--lds-range-noise-sigma-m S] --out DIR
// Every tracker estimates the model's set and its range scale; its LDS's linearity bound and
// noise (defaults 0.0015, 300 m, 0.005 m: the simulator's LDS) go to the estimator
// (NetworkTrackerSpec::lds); a sighting sigma that leaves the bound out is a warning in the
// report.
// writes DIR/calibrations/<tracker_id>.json (cal.json, readable by `ldst position
// --calibration`), DIR/targets.csv (target_id,lat_deg,lon_deg,height_m,ecef_x_m,ecef_y_m,
// ecef_z_m,sigma_e_m,sigma_n_m,sigma_u_m; common targets only, sigmas 1-sigma along the
// target's local East, North, Up) and DIR/report.txt (observability with the gauge named,
// per-tracker summaries, outliers, targets that constrain nothing). Untagged sightings are
// associated first and DIR/associations.csv written (network_untagged.hpp, issue 24).

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "sim/simulator.hpp"

namespace ldst::cli {

/// args: the calibrate arguments with "--network" among them.
int RunCalibrateNetwork(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// "network:T:N[:S][:moving]": T trackers (1-3), N common targets, S surveyed points
/// (sim/network_scenario.hpp), or "network:untagged:SPACING_M" (network_untagged.hpp).
/// InvalidArgument naming the part for anything else.
Result<sim::SimulatedRun> SimulateNetworkScenario(const std::string& name, std::uint64_t seed,
                                                  std::string* description);

}  // namespace ldst::cli
