#pragma once
// Cursor-on-Target (CoT) 2.0 events: what one event says (CotEvent), made from a TargetPosition
// or from the observer pose of an Observation, and written as the XML text that TAK clients and
// servers read. Pure functions: no I/O, no clock.
//
// The event, as written (one line, attribute values escaped by plot::EscapeXml):
//   <?xml version="1.0" encoding="UTF-8"?>
//   <event version="2.0" uid="..." type="..." time="..." start="..." stale="..." how="...">
//     <point lat="..." lon="..." hae="..." ce="..." le="..."/>
//     <detail>
//       <contact callsign="..."/>
//       <ldst tracker="..." target="..." stamp_ns="..." observation_sequence="..."
//             calibration_id="..." calibration_version="..." calibrated="true|false"/>
//     </detail>
//   </event>
// time = start = the sighting's stamp (UTC, millisecond resolution, "Z"); stale = time +
// stale_s. The exact stamp is in the detail (stamp_ns).
//
// Errors (ce, le): CoT 2.0 documents ce as a circular 1-sigma error and le as a linear 1-sigma
// error, metres, 9999999 = unknown. From the ENU covariance C (m^2, row-major
// [EE EN EU; NE NN NU; UE UN UU]):
//   ce = sqrt(lambda_max(H)), H = [EE EN; NE NN] the horizontal block, lambda_max its larger
//        eigenvalue = (EE + NN) / 2 + sqrt(((EE - NN) / 2)^2 + EN^2): the radius of the smallest
//        circle that contains the 1-sigma error ellipse (its semi-major axis). For a circular
//        error (EE = NN = s^2, EN = 0) ce = s, the 1-sigma per horizontal axis; the circle then
//        holds 39.3 % of the horizontal error distribution, and never less for an elongated one.
//   le = sqrt(UU): the 1-sigma vertical error (68.3 % of the vertical error distribution).
// When the covariance is not valid (TARGET_COVARIANCE_VALID clear) or not finite, or for a
// negative sigma (unknown) of the observer, both are 9999999.

#include <cstdint>
#include <string>

#include "base/result.hpp"
#include "bus/bus.hpp"

namespace ldst::cot {

/// CoT's "unknown" for ce and le.
inline constexpr double kUnknownError = 9999999.0;

struct CotEvent {
  std::string uid;
  std::string type;  ///< hierarchical type, e.g. "a-u-G"
  std::string how;   ///< "m-c" computed, "m-g" GPS-derived
  std::int64_t stamp_ns = 0;
  double stale_s = 0.0;  ///< stale = stamp + stale_s
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double hae_m = 0.0;  ///< height above the WGS-84 ellipsoid
  double ce_m = kUnknownError;
  double le_m = kUnknownError;
  std::string callsign;
  std::string tracker_id;
  std::string target_id;  ///< "" for a tracker's own event (the attribute is left out)
  std::uint64_t observation_sequence = 0;
  std::string calibration_id;  ///< "" = none applied
  std::int64_t calibration_version = 0;
  bool calibrated = false;
};

/// What identifies events and their kind (config: site, target_type, tracker_type, stale_s).
struct EventOptions {
  std::string site;  ///< the uid's site part ("" -> "default")
  std::string target_type = "a-u-G";
  std::string tracker_type = "a-f-G-E-S";
  double stale_s = 60.0;
};

/// The calibration a tracker's own event names (its last TargetPosition's; none yet = empty).
struct CalibrationRef {
  std::string calibration_id;
  std::int64_t calibration_version = 0;
  bool calibrated = false;
};

/// ce and le of the header's formula from a row-major ENU covariance; kUnknownError for both
/// when `valid` is false or an input is not finite or negative on the diagonal.
void ErrorsFromCovariance(const double cov_enu_m2[9], bool valid, double* ce_m, double* le_m);

/// "ldst.<site>.<tracker>" (site "" -> "default").
std::string TrackerUid(const std::string& site, const std::string& tracker_id);
/// "ldst.<site>.<tracker>.<target>" (target "" -> "unknown").
std::string TargetUid(const std::string& site, const std::string& tracker_id,
                      const std::string& target_id);

/// The event of a computed target position (how m-c).
CotEvent TargetEvent(const ldst_TargetPosition& position, const EventOptions& options);
/// The event of a tracker's own position: the observer pose of `observation` (how m-g), ce = le
/// = its sigma_position_m (1 sigma per ENU axis; negative = unknown).
CotEvent TrackerEvent(const ldst_Observation& observation, const CalibrationRef& calibration,
                      const EventOptions& options);

/// Ok when the event can be written as valid CoT: lat in [-90, 90], lon in [-180, 180], hae
/// finite, stamp_ns >= 0 (the message names the field: "lat_deg = nan: ...").
Status CheckEvent(const CotEvent& event);

/// "YYYY-MM-DDThh:mm:ss.mmmZ" (UTC; the nanoseconds truncated to milliseconds, toward the past).
std::string FormatCotTime(std::int64_t stamp_ns);
/// The event as XML text (declaration, one <event> element), ending in "\n".
std::string WriteCotXml(const CotEvent& event);

}  // namespace ldst::cot
