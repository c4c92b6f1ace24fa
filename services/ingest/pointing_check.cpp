#include "pointing_check.hpp"

#include <cmath>

#include "geodesy/geodesy.hpp"

namespace ldst::ingest {

PointingCheckResult CheckPointing(const geo::Attitude& attitude, double device_azimuth_deg,
                                  double device_inclination_deg,
                                  const PointingCheckOptions& options) {
  const geo::AzimuthElevation beam = geo::AzimuthElevationOf(geo::BeamDirectionEnu(attitude));
  PointingCheckResult r;
  if (options.check_azimuth) {
    r.azimuth_difference_deg = geo::RadToDeg(geo::WrapPiRad(
        geo::DegToRad(device_azimuth_deg + options.declination_deg) - beam.azimuth_rad));
  }
  r.elevation_difference_deg = device_inclination_deg - geo::RadToDeg(beam.elevation_rad);
  r.mismatch = std::abs(r.azimuth_difference_deg) > options.bound_deg ||
               std::abs(r.elevation_difference_deg) > options.bound_deg;
  return r;
}

}  // namespace ldst::ingest
