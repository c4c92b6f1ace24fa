#pragma once
// Network scenarios (issue 13, docs/model.md section 11.6): several trackers a few hundred metres
// apart sighting the same unsurveyed targets, optionally surveyed reference points, one tracker
// optionally on a vehicle track. A run is reproducible from (scenario, seed).
//
// Frames: positions are WGS-84; tracker velocities and target offsets are in the ENU frame at
// the scenario origin (m, m/s). Errors use the parameters.hpp meaning; they are constant.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "base/result.hpp"
#include "geodesy/geodesy.hpp"
#include "model/parameters.hpp"
#include "sim/scenario.hpp"
#include "sim/simulator.hpp"

namespace ldst::sim {

struct NetworkTrackerSim {
  std::string tracker_id;
  geo::Geodetic observer;                                      ///< true antenna position at t = 0
  Eigen::Vector3d velocity_enu_mps = Eigen::Vector3d::Zero();  ///< a vehicle track; 0 = static
  ParamVector errors = ParamVector::Zero();                    ///< true, constant
  NoiseSpec noise;
};

/// A sighted point: a common target (unsurveyed) or a surveyed reference point.
struct NetworkPointSim {
  std::string id;
  geo::Geodetic position;
  bool surveyed = false;  ///< a reference point: in the catalog, sighted with reference_id
  double survey_sigma_m = 0.0;
};

struct NetworkScenario {
  std::string name;
  std::vector<NetworkTrackerSim> trackers;
  std::vector<NetworkPointSim> points;
  int sightings_per_point = 5;       ///< by every tracker, spread over the run
  double sighting_interval_s = 0.5;  ///< between two sightings of one tracker

  bool IsValid(std::string* error) const;
};

/// Every tracker sights every point sightings_per_point times, round-robin over the points, one
/// sighting per interval; the observations are time ordered, truth[i] belongs to observation i.
Result<SimulatedRun> SimulateNetwork(const NetworkScenario& scenario, std::uint64_t seed);

/// The family of issue 13: `trackers` (2 or 3) at (0, 0), (400 m E, 0), (150 m E, 350 m N) from
/// the origin (45 N, 120 E, 50 m), with the paper's error magnitudes different per tracker
/// (0.05-0.1 deg tilt, 0.1-0.2 deg heading, 0.1-0.2 deg installation) and the paper's sensor
/// noise, each tracker's LDS with its own linearity error (0.15 % of the range beyond 300 m, its
/// sign drawn from `seed`: NoiseSpec::range_linearity is then negative); `targets` unsurveyed targets 0.6-1.8 km from the trackers' centroid (0.3-2 km from
/// each), heights 0-40 m, drawn from `seed`; `surveyed` reference points (R1 at 600 m, azimuth
/// 20 deg; R2 at 800 m, azimuth 110 deg; ...) sighted by every tracker; with `moving_tracker`
/// the last tracker drives north at 8 m/s (off the line of the others).
struct NetworkFamily {
  int trackers = 3;
  int targets = 20;
  int surveyed = 0;
  bool moving_tracker = false;
  int sightings_per_point = 5;
};
Result<NetworkScenario> NetworkFamilyScenario(const NetworkFamily& family, std::uint64_t seed);

/// The tracker's true antenna position at time t_s (it moves along velocity_enu_mps).
geo::Geodetic TrackerPositionAt(const NetworkTrackerSim& tracker, double t_s);

}  // namespace ldst::sim
