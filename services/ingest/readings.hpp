#pragma once
// The readings the ingest pipeline moves around, before they become bus samples.
//
// Time: stamp_ns is UTC nanoseconds since the Unix epoch (leap seconds not counted).
// Position: WGS-84 latitude/longitude in degrees, height above the WGS-84 ellipsoid in metres.
// Attitude: body frame m (x right, y forward, z up) in local ENU, radians (geodesy/rotation.hpp).
// Sigmas: 1-sigma in the quantity's unit; a negative sigma means "unknown" (as on the bus).

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "geodesy/geodesy.hpp"
#include "geodesy/rotation.hpp"

namespace ldst::ingest {

/// One INS/GPS pose reading.
struct PoseReading {
  std::int64_t stamp_ns = 0;
  geo::Geodetic position;          ///< antenna, WGS-84, ellipsoidal height
  geo::Attitude attitude;          ///< heading/pitch/roll, radians
  double sigma_position_m = -1.0;  ///< per ENU axis
  double sigma_heading_rad = -1.0;
  double sigma_pitch_rad = -1.0;
  double sigma_roll_rad = -1.0;
};

/// A tracker's input channels: the INS/GPS unit's NMEA ("pose"), a separate GNSS receiver's
/// NMEA ("position"), the LDS lines ("range").
enum class Channel { kPose, kPosition, kRange };
inline const char* ChannelName(Channel channel) {
  switch (channel) {
    case Channel::kPose:
      return "pose";
    case Channel::kPosition:
      return "position";
    case Channel::kRange:
      return "range";
  }
  return "?";
}

/// Which sensor a position fix came from: the INS/GPS unit that also gives the attitude, or a
/// separate GNSS receiver on its own transport (each has its own latency offset).
enum class PositionSensor { kPose, kPosition };

/// One attitude sample of the attitude stream (PASHR, HDT, ...), at its own rate.
struct AttitudeSample {
  std::int64_t stamp_ns = 0;
  geo::Attitude attitude;  ///< heading/pitch/roll of body m in ENU, radians
  double sigma_heading_rad = -1.0;
  double sigma_pitch_rad = -1.0;
  double sigma_roll_rad = -1.0;
};

/// One GNSS fix of the position stream, at its own rate.
struct PositionFix {
  std::int64_t stamp_ns = 0;
  geo::Geodetic position;          ///< antenna, WGS-84, ellipsoidal height
  double sigma_position_m = -1.0;  ///< per ENU axis
  /// Horizontal velocity over ground in the fix's local ENU frame (east, north), m/s, when the
  /// receiver reported it for the same epoch (RMC speed/course); nullopt = derive by
  /// differencing the neighbouring fixes.
  std::optional<Eigen::Vector2d> velocity_en_mps;
  PositionSensor sensor = PositionSensor::kPose;
};

/// One range reading (an LDS line or a rangefinder sentence).
struct RangeReading {
  std::int64_t stamp_ns = 0;
  double range_m = 0.0;           ///< along the beam, metres, > 0
  double signal_strength = -1.0;  ///< device units; negative = not reported
  double sigma_range_m = -1.0;
  std::string reference_id;  ///< set for an operator-marked reference sighting
  std::string target_id;     ///< set for a sighting tagged tgt= (a common target)
  /// The rangefinder's own compass azimuth (degrees clockwise from north, as sent) and
  /// inclination (degrees, up positive), range formats "pltit"/"ptnla" (nullopt: LDS lines, or
  /// the device left it out): the pointing check's input.
  std::optional<double> device_azimuth_deg;
  std::optional<double> device_inclination_deg;
};

/// The two streams' parts of a combined pose, and a pose from them (stamp `stamp_ns`).
inline AttitudeSample AttitudeOf(const PoseReading& pose) {
  return {pose.stamp_ns, pose.attitude, pose.sigma_heading_rad, pose.sigma_pitch_rad,
          pose.sigma_roll_rad};
}
inline PositionFix PositionOf(const PoseReading& pose) {
  PositionFix fix;
  fix.stamp_ns = pose.stamp_ns;
  fix.position = pose.position;
  fix.sigma_position_m = pose.sigma_position_m;
  return fix;
}
inline PoseReading PoseOf(const PositionFix& fix, const AttitudeSample& attitude,
                          std::int64_t stamp_ns) {
  return {stamp_ns,
          fix.position,
          attitude.attitude,
          fix.sigma_position_m,
          attitude.sigma_heading_rad,
          attitude.sigma_pitch_rad,
          attitude.sigma_roll_rad};
}

/// A range with the pose interpolated (or, if allowed, extrapolated) to its stamp.
struct AlignedSighting {
  RangeReading range;         ///< stamp_ns corrected for the LDS latency
  PoseReading pose;           ///< pose at range.stamp_ns
  bool extrapolated = false;  ///< pose extrapolated beyond the pose samples
};

}  // namespace ldst::ingest
