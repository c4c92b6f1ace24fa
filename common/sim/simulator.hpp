#pragma once
// The tracker simulator: makes the readings a tracker with the scenario's errors and noise would
// produce when sighting the scenario's target and reference points, plus the truth.
//
// For each sighting: the true errors at its time; the true attitude that puts the (installed)
// beam on the point (PointAt); the INS/GPS reading of that attitude with the attitude errors
// (parameters.hpp relation) and noise; the LDS reading (1 + scale) d + bias + linearity + noise;
// the GNSS reading of the observer with white noise per ENU axis.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "model/observation.hpp"
#include "sim/scenario.hpp"

namespace ldst::sim {

/// What really happened at one sighting (parallel to the observation it belongs to).
struct TruthRow {
  double stamp_s = 0.0;
  std::string tracker_id;
  std::string target_id;     ///< empty for reference sightings
  std::string reference_id;  ///< empty for target sightings
  geo::Geodetic point;       ///< the sighted point, true
  Eigen::Vector3d point_ecef_m = Eigen::Vector3d::Zero();
  geo::Geodetic observer;                    ///< the observer's true antenna position
  Attitude attitude;                         ///< true body attitude
  double range_m = 0.0;                      ///< true range from the LDS origin
  ParamVector errors = ParamVector::Zero();  ///< the tracker's true error parameters
};

struct SimulatedRun {
  std::vector<Observation> observations;   ///< time ordered
  std::vector<TruthRow> truth;             ///< truth[i] belongs to observations[i]
  std::vector<ReferencePoint> references;  ///< the catalog (true positions, told sigma)
};

/// The random source of a run: one engine and one normal distribution (it caches a draw, so
/// every sighting of a run takes its noise from the same object).
struct NoiseSource {
  explicit NoiseSource(std::uint64_t seed) : rng(seed) {}
  double Normal() { return normal(rng); }
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
};

/// What one sighting is made from: the true observer, the point's true offset from its
/// antenna (observer ENU, m), the tracker's true errors (parameters.hpp) and its noise.
struct SightingInput {
  double stamp_s = 0.0;
  std::string tracker_id;
  geo::Geodetic observer;  ///< true antenna position
  double roll_rad = 0.0;   ///< platform roll held while sighting
  ParamVector errors = ParamVector::Zero();
  NoiseSpec noise;
  Eigen::Vector3d offset_enu_m = Eigen::Vector3d::Zero();
  /// The range the scenario specifies (m), which decides the LDS linearity threshold; 0: the
  /// pointed range.
  double specified_range_m = 0.0;
};

/// The reading of one sighting (attitude reading with the attitude errors and noise, LDS
/// reading, GNSS reading) and its truth row; target_id / reference_id are left to the caller.
/// FailedPrecondition when the point cannot be pointed at (inside the lever arm).
Status SimulateSighting(const SightingInput& input, NoiseSource& noise, Observation* observation,
                        TruthRow* truth);

/// Runs the scenario. InvalidArgument for an invalid scenario; FailedPrecondition when a point
/// cannot be pointed at (inside the lever arm).
Result<SimulatedRun> Simulate(const Scenario& scenario, std::uint64_t seed);

}  // namespace ldst::sim
