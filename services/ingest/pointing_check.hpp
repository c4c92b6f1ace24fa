#pragma once
// The rangefinder's coarse, independent pointing check: the beam direction of the INS/GPS
// attitude interpolated to the range's stamp, with the nominal boresight (beam along the body's
// +y, no installation angles: geo::BeamDirectionEnu), against the device's own compass azimuth
// and inclination. The check only compares; it corrects nothing.

#include "geodesy/rotation.hpp"

namespace ldst::ingest {

struct PointingCheckOptions {
  double bound_deg = 5.0;        ///< a difference above this (either angle) is a mismatch
  double declination_deg = 0.0;  ///< added to the device azimuth (east positive): true azimuth
  /// false: the device has no compass (e.g. a TruPulse 200 sends a dummy azimuth 0.00), so only
  /// the inclination is compared.
  bool check_azimuth = true;
};

struct PointingCheckResult {
  double azimuth_difference_deg =
      0.0;  ///< device (+ declination) - beam, in [-180, 180); 0 unchecked
  double elevation_difference_deg = 0.0;  ///< device inclination - beam elevation
  bool mismatch = false;
};

/// Compares the beam of `attitude` with the device's azimuth (degrees clockwise from north, any
/// turn; compared modulo 360; ignored when !options.check_azimuth) and inclination (degrees, up
/// positive).
PointingCheckResult CheckPointing(const geo::Attitude& attitude, double device_azimuth_deg,
                                  double device_inclination_deg,
                                  const PointingCheckOptions& options);

}  // namespace ldst::ingest
