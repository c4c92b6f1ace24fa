#pragma once
// The cases of `ldst network-reproduce` (network_reproduce.hpp), each a set of Monte Carlo runs
// of the network family (sim/network_scenario.hpp) reduced to the numbers its checks, table and
// figure need. Errors are at 1 km (network_reproduce_runs.hpp ErrorAt1KmM), in metres; a
// "median" is over the runs; where a case averages the trackers it says so.

#include <cstdint>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "reproduce_nees.hpp"

namespace ldst::cli {

/// 3 trackers, 20 common targets x 5 sightings per tracker, no surveyed point.
struct HeadlineCase {
  int runs = 0;
  int sightings_per_tracker = 100;
  /// Per tracker (trk-a, trk-b, trk-c): medians of the error with no calibration, the network
  /// calibration, the reference-point calibration on 2 surveyed points with the same number of
  /// sightings, and the true parameters (the sensor floor).
  std::vector<double> before_m, network_m, reference_m, floor_m;
  /// NEES with one sample per run (run k: tracker k mod 3, target k mod 20), so the samples are
  /// independent and the chi-square band holds: parameters (3 dof) and target positions (3 dof).
  NeesFigure tracker_nees, target_nees;
  /// The running mean of those samples after 1, 2, ... runs (the NEES figure).
  std::vector<double> tracker_nees_running, target_nees_running;
  /// For information: the mean over every tracker and target of every run (samples correlated
  /// within a run through the shared tracker errors, so no band applies).
  double tracker_nees_all = 0.0, target_nees_all = 0.0;
};
Result<HeadlineCase> RunHeadlineCase(int runs, std::uint64_t first_seed);

/// Error after calibration against the number of common targets, 3 trackers, no surveyed
/// point; medians over runs of the mean over the 3 trackers.
struct TargetSweepCase {
  int runs = 0;
  std::vector<int> targets;       ///< 2, 5, 10, 20, 40
  std::vector<double> network_m;  ///< per entry of targets
  double one_point_m = 0.0;       ///< reference-point calibration, 1 surveyed point
  double two_points_m = 0.0;      ///< 2 surveyed points
  double floor_m = 0.0;           ///< the true parameters
  int reference_sightings = 100;  ///< per tracker, in both reference calibrations
  /// The smallest entry of targets whose error is <= one_point_m (two_points_m); 0 if none.
  int worth_one_point = 0, worth_two_points = 0;
};
Result<TargetSweepCase> RunTargetSweepCase(int runs, std::uint64_t first_seed);

/// One gauge case: 15 targets; rank and the held directions named; medians of the error (mean
/// over the trackers) along the trk-a–trk-b baseline and across it.
struct GaugeCase {
  std::string name;
  bool expect_gauge = false;  ///< only two static trackers have one (docs/model.md 11.4)
  int parameters = 0;
  int rank_min = 0, rank_max = 0;  ///< over the runs
  std::string gauge;               ///< the first run's held directions in words; "none"
  int runs = 0;
  int runs_as_expected = 0;  ///< runs whose held set is non-empty exactly when expect_gauge
  double along_m = 0.0, across_m = 0.0;
};
Result<std::vector<GaugeCase>> RunGaugeCases(int runs, std::uint64_t first_seed);

}  // namespace ldst::cli
