#include "cot_event.hpp"

#include <cmath>
#include <ctime>

#include <fmt/format.h>

#include "plot/svg_text.hpp"

namespace ldst::cot {

void ErrorsFromCovariance(const double cov_enu_m2[9], bool valid, double* ce_m, double* le_m) {
  *ce_m = kUnknownError;
  *le_m = kUnknownError;
  if (!valid) return;
  const double ee = cov_enu_m2[0];
  const double en = cov_enu_m2[1];
  const double ne = cov_enu_m2[3];
  const double nn = cov_enu_m2[4];
  const double uu = cov_enu_m2[8];
  if (!std::isfinite(ee) || !std::isfinite(en) || !std::isfinite(ne) || !std::isfinite(nn) ||
      !std::isfinite(uu) || ee < 0.0 || nn < 0.0 || uu < 0.0)
    return;
  // The larger eigenvalue of the symmetric 2x2 block [EE EN; NE NN] (EN and NE averaged).
  const double off = 0.5 * (en + ne);
  const double half_difference = 0.5 * (ee - nn);
  const double lambda_max =
      0.5 * (ee + nn) + std::sqrt(half_difference * half_difference + off * off);
  *ce_m = std::sqrt(lambda_max);
  *le_m = std::sqrt(uu);
}

std::string TrackerUid(const std::string& site, const std::string& tracker_id) {
  return fmt::format("ldst.{}.{}", site.empty() ? "default" : site, tracker_id);
}

std::string TargetUid(const std::string& site, const std::string& tracker_id,
                      const std::string& target_id) {
  return fmt::format("{}.{}", TrackerUid(site, tracker_id),
                     target_id.empty() ? "unknown" : target_id);
}

CotEvent TargetEvent(const ldst_TargetPosition& position, const EventOptions& options) {
  CotEvent event;
  event.tracker_id = bus::FromFixed(position.tracker_id);
  event.target_id = bus::FromFixed(position.target_id);
  event.uid = TargetUid(options.site, event.tracker_id, event.target_id);
  event.type = options.target_type;
  event.how = "m-c";
  event.stamp_ns = position.stamp_ns;
  event.stale_s = options.stale_s;
  event.lat_deg = position.lat_deg;
  event.lon_deg = position.lon_deg;
  event.hae_m = position.height_m;
  ErrorsFromCovariance(position.cov_enu_m2, (position.flags & ldst_TARGET_COVARIANCE_VALID) != 0,
                       &event.ce_m, &event.le_m);
  event.callsign = event.tracker_id + "/" + (event.target_id.empty() ? "unknown" : event.target_id);
  event.observation_sequence = position.observation_sequence;
  event.calibration_id = bus::FromFixed(position.calibration_id);
  event.calibration_version = position.calibration_version;
  event.calibrated = (position.flags & ldst_TARGET_CALIBRATED) != 0;
  return event;
}

CotEvent TrackerEvent(const ldst_Observation& observation, const CalibrationRef& calibration,
                      const EventOptions& options) {
  CotEvent event;
  event.tracker_id = bus::FromFixed(observation.tracker_id);
  event.uid = TrackerUid(options.site, event.tracker_id);
  event.type = options.tracker_type;
  event.how = "m-g";
  event.stamp_ns = observation.stamp_ns;
  event.stale_s = options.stale_s;
  event.lat_deg = observation.lat_deg;
  event.lon_deg = observation.lon_deg;
  event.hae_m = observation.height_m;
  const double sigma = observation.sigma_position_m;
  if (std::isfinite(sigma) && sigma >= 0.0) event.ce_m = event.le_m = sigma;
  event.callsign = event.tracker_id;
  event.observation_sequence = observation.sequence;
  event.calibration_id = calibration.calibration_id;
  event.calibration_version = calibration.calibration_version;
  event.calibrated = calibration.calibrated;
  return event;
}

Status CheckEvent(const CotEvent& e) {
  if (!(e.lat_deg >= -90.0 && e.lat_deg <= 90.0))
    return InvalidArgument(fmt::format("lat_deg = {}: must be in [-90, 90]", e.lat_deg));
  if (!(e.lon_deg >= -180.0 && e.lon_deg <= 180.0))
    return InvalidArgument(fmt::format("lon_deg = {}: must be in [-180, 180]", e.lon_deg));
  if (!std::isfinite(e.hae_m))
    return InvalidArgument(fmt::format("height_m = {}: must be finite", e.hae_m));
  if (e.stamp_ns < 0)
    return InvalidArgument(fmt::format("stamp_ns = {}: must be >= 0", e.stamp_ns));
  return Status::Ok();
}

std::string FormatCotTime(std::int64_t stamp_ns) {
  std::int64_t seconds = stamp_ns / 1'000'000'000;
  std::int64_t rest_ns = stamp_ns % 1'000'000'000;
  if (rest_ns < 0) {
    rest_ns += 1'000'000'000;
    --seconds;
  }
  const std::time_t t = static_cast<std::time_t>(seconds);
  std::tm utc{};
  gmtime_r(&t, &utc);
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", utc.tm_year + 1900,
                     utc.tm_mon + 1, utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec,
                     rest_ns / 1'000'000);
}

std::string WriteCotXml(const CotEvent& e) {
  using plot::EscapeXml;  // also makes control characters and invalid UTF-8 safe
  const std::int64_t stale_ns =
      e.stamp_ns + static_cast<std::int64_t>(std::llround(e.stale_s * 1e9));
  const std::string time = FormatCotTime(e.stamp_ns);
  std::string target;
  if (!e.target_id.empty()) target = fmt::format(" target=\"{}\"", EscapeXml(e.target_id));
  // lat/lon with 9 decimals (0.1 mm), hae/ce/le with 3 (1 mm): fixed notation, as xs:decimal
  // requires (no exponent).
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>"
      "<event version=\"2.0\" uid=\"{}\" type=\"{}\" time=\"{}\" start=\"{}\" stale=\"{}\" "
      "how=\"{}\">"
      "<point lat=\"{:.9f}\" lon=\"{:.9f}\" hae=\"{:.3f}\" ce=\"{:.3f}\" le=\"{:.3f}\"/>"
      "<detail><contact callsign=\"{}\"/>"
      "<ldst tracker=\"{}\"{} stamp_ns=\"{}\" observation_sequence=\"{}\" calibration_id=\"{}\" "
      "calibration_version=\"{}\" calibrated=\"{}\"/></detail></event>\n",
      EscapeXml(e.uid), EscapeXml(e.type), time, time, FormatCotTime(stale_ns), EscapeXml(e.how),
      e.lat_deg, e.lon_deg, e.hae_m, e.ce_m, e.le_m, EscapeXml(e.callsign), EscapeXml(e.tracker_id),
      target, e.stamp_ns, e.observation_sequence, EscapeXml(e.calibration_id),
      e.calibration_version, e.calibrated ? "true" : "false");
}

}  // namespace ldst::cot
