#pragma once
// `ldst network-reproduce --out DIR [--runs N] [--nees-runs M] [--seed S]
// [--plant-covariance-factor F] [--plant-calibration-factor F]` (issues 13 and 24,
// docs/model.md 11.7): Monte Carlo runs of the network scenario family
// (sim/network_scenario.hpp), N per case (default 100), M for the NEES (default 1000), and in DIR
//   network_summary.md    tables, the checks PASS/FAIL, the figures referenced
//   network_summary.json  the same numbers and checks (format ldst.network_reproduce.v2)
//   network_*.svg         the figures (network_reproduce_figures.hpp)
// Cases: error at 1 km per tracker, total and calibration-only, before and after network
// calibration (3 trackers, 20 common targets, no surveyed point; paper model, and with each
// tracker's range scale) vs the reference-point calibration (2 surveyed points, the same number
// of sightings) vs the sensor floor (the true parameters); calibration-only error against the
// number of common targets with the 1- and 2-point reference calibrations; the gauge cases;
// NEES of tracker parameters and target positions with run-level bootstrap 95 % intervals.
// The plant factors spoil every network solution (network_reproduce_runs.hpp PlantedFaults) to
// show that the checks fail when they should.
// Exit code: 0 when every check passes, 1 when one fails or a run cannot be made (as `ldst
// reproduce`), 2 for bad flags.

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "network_reproduce_runs.hpp"

namespace ldst::cli {

struct NetworkReproduceOptions {
  std::string out_dir = "out/network-reproduce";
  int runs = 100;  ///< Monte Carlo runs per case, >= 1
  std::uint64_t first_seed = 1000;
  int nees_runs = 1000;  ///< runs of the NEES case, >= 1
  PlantedFaults plant;   ///< none by default; set, the checks must fail
};

struct NetworkCheck {
  std::string name;
  bool pass = false;
  std::string detail;  ///< the numbers it compared
};

struct NetworkReproduceReport {
  std::vector<NetworkCheck> checks;
  std::vector<std::string> files;  ///< written, names relative to out_dir
  bool AllPass() const;
};

/// Runs every case and writes the files. InvalidArgument for runs < 1; a run that cannot be
/// made or a file that cannot be written is its status. Progress lines go to `log`.
Result<NetworkReproduceReport> ReproduceNetwork(const NetworkReproduceOptions& options,
                                                std::ostream& log);

int RunNetworkReproduce(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace ldst::cli
