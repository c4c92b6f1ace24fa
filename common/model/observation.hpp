#pragma once
// Sightings, reference points and target positions as the core library sees them.
//
// Frames: geodetic positions are WGS-84 latitude/longitude (degrees) with ellipsoidal height
// (metres). Attitude angles follow docs/model.md section 1.2: heading clockwise from true
// north, pitch positive nose up, roll positive right side down, all in radians here.

#include <optional>
#include <string>

#include <Eigen/Core>

#include "geodesy/geodesy.hpp"
#include "geodesy/rotation.hpp"

namespace ldst {

/// INS/GPS attitude of the body frame m (x right, y forward, z up) in ENU (geodesy/rotation.hpp).
using Attitude = geo::Attitude;

/// 1-sigma measurement noise of one sighting. Zero means "no noise of that kind".
struct SightingSigmas {
  double position_m = 0.2;   ///< GNSS observer position, per ENU axis
  double heading_rad = 0.0;  ///< INS heading noise (white, per sample)
  double pitch_rad = 0.0;    ///< INS pitch noise
  double roll_rad = 0.0;     ///< INS roll noise
  double range_m = 0.005;    ///< LDS range noise
};

/// One LDS sighting with the INS/GPS pose interpolated to its time: a reading, errors included.
struct Observation {
  /// Seconds on the sighting's time base; the core uses only differences of it. From the bus
  /// (common/messages) UTC seconds since the Unix epoch, stamp_ns * 1e-9; from the simulator
  /// and its CSV files seconds since the session's start (ingest publishes those as
  /// session_start_ns + stamp_s * 1e9).
  double stamp_s = 0.0;
  std::string tracker_id;                   ///< which tracker took it
  geo::Geodetic observer;                   ///< INS/GPS antenna position (reading)
  Attitude attitude;                        ///< INS/GPS attitude reading
  double range_m = 0.0;                     ///< LDS range reading
  std::optional<std::string> reference_id;  ///< set when the sighting is of a reference point
  std::optional<std::string> target_id;     ///< set for target sightings, when known
  /// target_id names a common target (LDS tag tgt=, a simulated common target): one that other
  /// trackers, or this one from elsewhere, sight too (network calibration). On the bus it is
  /// the Observation flag OBS_COMMON_TARGET. Set without a target_id: an untagged sighting of
  /// a common target (a target of opportunity), associated by the software (issue 24).
  bool common_target = false;
  SightingSigmas sigma;  ///< its noise
};

/// A surveyed point with known WGS-84 coordinates.
struct ReferencePoint {
  std::string reference_id;
  geo::Geodetic position;
  double sigma_m = 0.0;  ///< survey accuracy, per ENU axis
};

}  // namespace ldst
