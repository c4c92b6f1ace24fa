#pragma once
// `ldst reproduce`'s Monte Carlo runs: one simulated run of a paper condition, calibrated by
// every estimator compared (reproduce.hpp), and the position errors its target sightings have
// with or without a calibration applied. reproduce.cpp turns many of them into the figures.

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "base/result.hpp"
#include "estimation/batch_estimator.hpp"
#include "estimation/recursive_estimator.hpp"
#include "estimation/sighting.hpp"
#include "estimation/summary.hpp"
#include "sim/simulator.hpp"

namespace ldst::cli {

/// Median of `values` (NaN when empty).
double Median(std::vector<double> values);
/// Root mean square of `values` (NaN when empty).
double Rms(const std::vector<double>& values);

/// How a run's target sightings are positioned after (or without) calibration: the target's
/// WGS-84 ECEF position (m) from one observation.
using Compensator = std::function<Eigen::Vector3d(const Observation&)>;
/// Exact positioning with `corrections` applied (ParamVector::Zero(): uncalibrated).
Compensator ExactWith(const ParamVector& corrections);
/// The paper's linear compensation (eq. 29) with its unknowns [dphi, dH_gamma, alpha] (rad).
Compensator PaperLinearWith(const Eigen::Vector3d& x);

/// Per target sighting of a run: its true range (m) and the 3D position error (m).
struct RangeErrors {
  std::vector<double> range_m, error_m;
};
RangeErrors TargetErrors(const sim::SimulatedRun& run, const Compensator& compensate);
/// The 3D position error (m) of the run's last target sighting; NaN when it has none.
double ErrorAtLastTarget(const sim::SimulatedRun& run, const Compensator& compensate);

/// Everything one run of a calibration condition yields.
struct CalibratedRun {
  sim::SimulatedRun run;
  std::vector<ReferenceSighting> sightings;
  EstimationSummary paper_pair, paper_all, batch;
  ParamVector filter_final = ParamVector::Zero();
  // Per epoch: time (s), truth [dphi, dH_gamma, alpha] (rad), paper pair estimate, filter estimate.
  std::vector<double> epoch_t;
  std::vector<Eigen::Vector3d> epoch_truth, epoch_paper, epoch_filter;
};

/// Simulates `scenario` with `seed` and calibrates it: the paper's estimator on the first
/// epoch's pair and on all sightings, the batch estimator, the recursive filter epoch by epoch
/// (Gauss-Markov attitude errors from the scenario's stated error model when `time_varying`).
Result<CalibratedRun> RunCalibrated(const sim::Scenario& scenario, std::uint64_t seed,
                                    bool time_varying);

}  // namespace ldst::cli
