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
  /// A target on a straight line at constant speed, in the ENU frame at `position` (m/s):
  /// at time t_s it is at `position` + velocity * t_s. 0 = static; never for a surveyed point.
  Eigen::Vector3d velocity_enu_mps = Eigen::Vector3d::Zero();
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
/// sign drawn from `seed`: NoiseSpec::range_linearity is then negative); `targets` unsurveyed
/// targets 0.6-1.8 km from the trackers' centroid (0.3-2 km from each), heights 0-40 m, drawn from
/// `seed`; `surveyed` reference points (R1 at 600 m, azimuth 20 deg; R2 at 800 m, azimuth 110 deg;
/// ...) sighted by every tracker; with `moving_tracker` the last tracker drives north at 8 m/s (off
/// the line of the others).
struct NetworkFamily {
  int trackers = 3;
  int targets = 20;
  int surveyed = 0;
  bool moving_tracker = false;
  int sightings_per_point = 5;
};
Result<NetworkScenario> NetworkFamilyScenario(const NetworkFamily& family, std::uint64_t seed);

/// An untagged session (issue 24, docs/model.md section 12.5): targets of opportunity nobody
/// tagged. `trackers` (2 or 3) at the family's places (NetworkFamilyScenario), each with its own
/// errors (psi_e, psi_u, alpha, gamma, each 0.1-0.3 deg with a random sign) and LDS linearity
/// sign; `groups` groups of `targets_per_group` static targets on a square grid spacing_m apart
/// (one height per group, 0-40 m; group centres 0.6-1.8 km from the trackers' centroid, at
/// least 300 m apart), `moving` targets at 2-8 m/s on straight horizontal lines (kept at least
/// max(spacing_m, 50 m) from every other target over the run), `surveyed` reference points
/// (sighted with reference_id, as the family's). Every `scan_s` each tracker sights every point
/// once, in its own random order; with probability clutter_fraction / (1 - clutter_fraction)
/// per target sighting it also sights clutter: a point no other tracker sees, 5-300 m from a
/// random target, at a random time of the scan. Target and clutter sightings carry no
/// target_id; truth[i].target_id names the target, or "clutter-N".
struct UntaggedSession {
  int trackers = 3;
  int groups = 4;
  int targets_per_group = 4;
  double spacing_m = 20.0;
  int moving = 2;
  int surveyed = 2;
  int scans = 6;
  double scan_s = 4.0;
  double clutter_fraction = 0.05;

  bool IsValid(std::string* error) const;
};

/// The session's scenario (trackers and points; sightings_per_point = scans) and its run.
struct UntaggedRun {
  NetworkScenario scenario;
  SimulatedRun run;  ///< time ordered; truth[i] belongs to observations[i]
};
Result<UntaggedRun> SimulateUntaggedSession(const UntaggedSession& session, std::uint64_t seed);

/// The tracker's true antenna position at time t_s (it moves along velocity_enu_mps).
geo::Geodetic TrackerPositionAt(const NetworkTrackerSim& tracker, double t_s);
/// The point's true position at time t_s (it moves along velocity_enu_mps).
geo::Geodetic PointPositionAt(const NetworkPointSim& point, double t_s);

}  // namespace ldst::sim
