#pragma once
// Conversions between the core library's types and the DDS topic types of idl/ldst.idl.
//
// Stamps: topics carry stamp_ns (UTC ns since the Unix epoch); an Observation read from the bus
// carries stamp_s = stamp_ns * 1e-9 (UTC seconds since the Unix epoch, ~0.2 us resolution
// today; Observation::stamp_s says what other sources put there). Services that must keep the
// exact stamp pass stamp_ns alongside. Strings longer than a topic's bounded field are an error
// (InvalidArgument naming the field), never truncated.

#include <cstdint>
#include <string>
#include <string_view>

#include "base/result.hpp"
#include "bus/topics.hpp"
#include "model/observation.hpp"
#include "model/parameters.hpp"
#include "model/positioning.hpp"

namespace ldst::msg {

// ---- Observations --------------------------------------------------------------------------
Observation ObservationFromIdl(const ldst_Observation& idl);
/// An incoming Observation checked, then converted into `parsed`: tracker_id not empty,
/// stamp_ns > 0, the reading itself (model/positioning.hpp ValidateObservation: finite
/// values, latitude in [-90, 90] deg, pitch in [-pi/2, pi/2] rad, height within 1000 km, range in
/// (0, 1e6] m, sigmas >= 0), and the domains of a reading on the bus: longitude in [-180, 180]
/// deg, heading in [-2 pi, 2 pi] rad, roll in [-pi, pi] rad. InvalidArgument naming the field
/// ("stamp_ns = -5: must be > 0 ..."); `parsed` is filled only when stamp and id pass. Stateless:
/// ObservationScreen (observation_screen.hpp) adds the allow-list, clock and order checks.
Status ValidateIncomingObservation(const ldst_Observation& idl, Observation* parsed);
/// Fills `idl` (stamp_ns from the observation's stamp_s unless stamp_ns >= 0 is given); flags
/// gets OBS_COMMON_TARGET when the observation is a common-target sighting (the only flag the
/// core Observation carries; ObservationFromIdl reads it back).
Status ObservationToIdl(const Observation& observation, std::uint64_t sequence,
                        ldst_Observation* idl, std::int64_t stamp_ns = -1);

// ---- Reference points ----------------------------------------------------------------------
ReferencePoint ReferencePointFromIdl(const ldst_ReferencePoint& idl);
Status ReferencePointToIdl(const ReferencePoint& point, bool deleted, ldst_ReferencePoint* idl);

// ---- Calibrations --------------------------------------------------------------------------
/// A calibration as the bus carries it: the parameters plus version, time and report.
struct PublishedCalibration {
  Calibration calibration;
  std::int64_t version = 0;     ///< increases per tracker
  std::int64_t created_ns = 0;  ///< UTC ns
  std::string report_json;      ///< observability report, JSON text
  int rank = 0;
  double condition_number = 0.0;
  std::uint32_t sightings_used = 0;
};
PublishedCalibration CalibrationFromIdl(const ldst_CalibrationParameters& idl);

/// CalibrationRequest.model (the IDL enum AttitudeModel) and the core's AttitudeModel: the one
/// place they are converted. A value outside the IDL enum is INVALID_ARGUMENT naming `field`.
ldst_AttitudeModel ModelToIdl(AttitudeModel model);
Result<AttitudeModel> ModelFromIdl(ldst_AttitudeModel model, std::string_view field);
/// `idl` must be an Owned<ldst_CalibrationParameters> (its string is DDS-allocated).
Status CalibrationToIdl(const PublishedCalibration& published, ldst_CalibrationParameters* idl);

// ---- Target positions ----------------------------------------------------------------------
/// The TARGET_* bits that an Observation's OBS_* bits stand for.
std::uint32_t TargetFlagsOf(std::uint32_t observation_flags);
/// Fills a TargetPosition from a fix of `observation` (tracker/target ids, stamp, sequence, its
/// flags through TargetFlagsOf) and the calibration applied (null: none).
Status TargetPositionToIdl(const TargetFix& fix, const ldst_Observation& observation,
                           const PublishedCalibration* applied, std::uint32_t extra_flags,
                           ldst_TargetPosition* idl);
/// The ENU covariance (m^2) of a TargetPosition.
Eigen::Matrix3d CovarianceOf(const ldst_TargetPosition& idl);

/// UTC now, ns since the Unix epoch.
std::int64_t NowNs();

}  // namespace ldst::msg
