#pragma once
// The cases of `ldst network-reproduce` (network_reproduce.hpp), each a set of Monte Carlo runs
// of the network family (sim/network_scenario.hpp) reduced to the numbers its checks, table and
// figure need. Errors are at 1 km (network_reproduce_runs.hpp ErrorsAt1KmM), in metres, each
// as a total (against the true point) and calibration-only (against the same reading positioned
// with the true values of what the calibration estimates); a "median" is over the runs; where a
// case averages the trackers it says so.

#include <cstdint>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "estimation/nees_bootstrap.hpp"
#include "network_reproduce_runs.hpp"
#include "reproduce_nees.hpp"

namespace ldst::cli {

/// Medians over the runs, per tracker (trk-a, trk-b, trk-c).
struct PerTrackerErrors {
  std::vector<double> total_m, calibration_m;
};

/// 3 trackers, 20 common targets x 5 sightings per tracker, no surveyed point.
struct HeadlineCase {
  int runs = 0;
  int sightings_per_tracker = 100;
  /// Per tracker: no calibration; the network with the paper model (psi_e, psi_u, alpha: the
  /// reference calibration's set); the network with each tracker's range scale as well (the
  /// network default); the reference-point calibration on 2 surveyed points with the same
  /// number of sightings; the true parameters (the sensor floor: GNSS noise and linearity).
  PerTrackerErrors before, network, network_scale, reference, floor;
  /// Median over runs and trackers of the network+scale solve's range scale error and its
  /// stated sigma, and of its target position errors (m).
  double scale_error = 0.0, scale_sigma = 0.0, target_error_m = 0.0, target_error_paper_m = 0.0;
};
Result<HeadlineCase> RunHeadlineCase(int runs, std::uint64_t first_seed,
                                     const PlantedFaults& plant);

/// Calibration-only error against the number of common targets, 3 trackers, no surveyed point,
/// the network with the reference calibrations' parameter set (paper model); medians over runs
/// of the mean over the 3 trackers. A run without a usable network estimate counts at its
/// error before calibration.
struct TargetSweepCase {
  int runs = 0;
  std::vector<int> targets;       ///< 2, 3, 4, 5, 6, 8, 10, 15, 20, 30, 40
  std::vector<double> network_m;  ///< calibration-only, per entry of targets
  std::vector<double> total_m;    ///< total, per entry of targets
  std::vector<int> unusable;      ///< runs without a usable estimate, per entry
  double before_m = 0.0;          ///< calibration-only error with no calibration
  double one_point_m = 0.0;       ///< reference-point calibration, 1 surveyed point
  double two_points_m = 0.0;      ///< 2 surveyed points
  double one_point_total_m = 0.0, two_points_total_m = 0.0, floor_m = 0.0;  ///< totals
  int reference_sightings = 100;  ///< per tracker, in both reference calibrations
  /// The smallest entry of targets from which on every entry's calibration-only error is <=
  /// one_point_m (two_points_m); 0 if none.
  int worth_one_point = 0, worth_two_points = 0;
};
Result<TargetSweepCase> RunTargetSweepCase(int runs, std::uint64_t first_seed,
                                           const PlantedFaults& plant);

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

/// NEES of the network default (paper model + range scale), 3 trackers + 20 targets.
struct NeesCase {
  int runs = 0;
  BootstrapNees trackers, targets;
  std::vector<double> tracker_running, target_running;  ///< running means of the run means
};
Result<NeesCase> RunNeesCase(int runs, std::uint64_t first_seed, const PlantedFaults& plant);

}  // namespace ldst::cli
