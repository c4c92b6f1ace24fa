#include "sensor_config_json.hpp"

#include <algorithm>
#include <cmath>

#include "config_checks.hpp"
#include "io/config_reader.hpp"
#include "rangefinder_sentence.hpp"
#include "transport_config_json.hpp"

namespace ldst::ingest {

using namespace config;  // Bad, Member, Check*, Read*: the shared config checks
using io::ConfigReader;

Status ReadPose(const io::JsonValue& json, const std::string& where, bool position_only,
                PoseSourceConfig* pose, AlignerOptions* alignment) {
  if (position_only) {
    for (const char* key :
         {"attitude", "heading_deg", "pitch_deg", "roll_deg", "sigma_heading_deg",
          "sigma_pitch_deg", "sigma_roll_deg", "attitude_max_gap_s", "hdt_stamp"}) {
      if (json.is_object() && json.Find(key) != nullptr) {
        return Bad(Member(where, key),
                   "a \"position\" receiver gives fixes only (set it on \"pose\")");
      }
    }
  }
  ConfigReader r(json, where);
  double attitude_max_gap_s = alignment->attitude_max_gap_s;
  std::string attitude = "pashr", hdt_stamp = "next";
  double heading_deg = NAN;
  r.String("format", &pose->format)
      .Require("transport")
      .Number("latency_offset_s", &pose->latency_offset_s)
      .String("attitude", &attitude)
      .Number("heading_deg", &heading_deg)
      .Number("pitch_deg", &pose->nmea.pitch_deg)
      .Number("roll_deg", &pose->nmea.roll_deg)
      .Number("sigma_position_m", &pose->nmea.sigma_position_m)
      .Number("sigma_heading_deg", &pose->nmea.sigma_heading_deg)
      .Number("sigma_pitch_deg", &pose->nmea.sigma_pitch_deg)
      .Number("sigma_roll_deg", &pose->nmea.sigma_roll_deg)
      .Number("attitude_max_gap_s", &attitude_max_gap_s)
      .String("hdt_stamp", &hdt_stamp)
      .String("geoid", &pose->geoid);
  const io::JsonValue* transport = r.Child("transport");
  LDST_RETURN_IF_ERROR(r.Finish());
  if (pose->format != "nmea")
    return Bad(Member(where, "format"), "'" + pose->format + "' is not supported (nmea)");
  LDST_RETURN_IF_ERROR(ReadTransport(*transport, Member(where, "transport"), &pose->transport));
  if (attitude == "pashr")
    pose->nmea.attitude = AttitudeSource::kPashr;
  else if (attitude == "hdt")
    pose->nmea.attitude = AttitudeSource::kHdt;
  else if (attitude == "fixed")
    pose->nmea.attitude = AttitudeSource::kFixed;
  else
    return Bad(Member(where, "attitude"), "'" + attitude + "' is not one of pashr, hdt, fixed");
  if (!std::isnan(heading_deg)) {
    if (pose->nmea.attitude != AttitudeSource::kFixed) {
      return Bad(Member(where, "heading_deg"), "only used with \"attitude\": \"fixed\"");
    }
    pose->nmea.heading_deg = heading_deg;
  }
  if ((json.Find("pitch_deg") != nullptr || json.Find("roll_deg") != nullptr) &&
      pose->nmea.attitude == AttitudeSource::kPashr) {
    return Bad(Member(where, json.Find("pitch_deg") ? "pitch_deg" : "roll_deg"),
               "only used with \"attitude\": \"hdt\" or \"fixed\" (PASHR has its own)");
  }
  if (json.Find("hdt_stamp") != nullptr && pose->nmea.attitude != AttitudeSource::kHdt) {
    return Bad(Member(where, "hdt_stamp"), "only used with \"attitude\": \"hdt\"");
  }
  if (hdt_stamp == "next")
    pose->nmea.hdt_stamp = HdtStamp::kNext;
  else if (hdt_stamp == "previous")
    pose->nmea.hdt_stamp = HdtStamp::kPrevious;
  else
    return Bad(Member(where, "hdt_stamp"), "'" + hdt_stamp + "' is not one of next, previous");
  LDST_RETURN_IF_ERROR(
      CheckRange(Member(where, "latency_offset_s"), pose->latency_offset_s, -60, 60));
  LDST_RETURN_IF_ERROR(CheckRange(Member(where, "pitch_deg"), pose->nmea.pitch_deg, -90, 90));
  LDST_RETURN_IF_ERROR(CheckRange(Member(where, "roll_deg"), pose->nmea.roll_deg, -180, 180));
  LDST_RETURN_IF_ERROR(CheckRange(Member(where, "heading_deg"), pose->nmea.heading_deg, -360, 360));
  LDST_RETURN_IF_ERROR(CheckDurationS(Member(where, "attitude_max_gap_s"), attitude_max_gap_s));
  alignment->attitude_max_gap_s = attitude_max_gap_s;  // the older name of attitude.max_gap_s
  if (pose->geoid.empty())
    return Bad(Member(where, "geoid"), "must be \"auto\", \"none\" or a path");
  return Status::Ok();
}

Status ReadRange(const io::JsonValue& json, const std::string& where, RangeSourceConfig* range) {
  ConfigReader r(json, where);
  r.String("format", &range->format)
      .Require("transport")
      .Number("latency_offset_s", &range->latency_offset_s)
      .Number("sigma_range_m", &range->sigma_range_m)
      .Number("weak_signal_below", &range->weak_signal_below)
      .Number("pointing_check_deg", &range->pointing_check_deg)
      .Number("declination_deg", &range->declination_deg)
      .Bool("check_azimuth", &range->check_azimuth);
  const io::JsonValue* transport = r.Child("transport");
  LDST_RETURN_IF_ERROR(r.Finish());
  if (range->format != "lds" && !RangefinderFormatOf(range->format)) {
    return Bad(Member(where, "format"), "'" + range->format + "' is not one of lds, pltit, ptnla");
  }
  LDST_RETURN_IF_ERROR(ReadTransport(*transport, Member(where, "transport"), &range->transport));
  LDST_RETURN_IF_ERROR(
      CheckRange(Member(where, "latency_offset_s"), range->latency_offset_s, -60, 60));
  if (!std::isnan(range->weak_signal_below) &&
      !(std::isfinite(range->weak_signal_below) && range->weak_signal_below >= 0)) {
    return Bad(Member(where, "weak_signal_below"), "must be a finite number >= 0");
  }
  if (!(range->pointing_check_deg > 0.0 && range->pointing_check_deg <= 180.0)) {
    return Bad(Member(where, "pointing_check_deg"), "must be > 0 and <= 180 degrees");
  }
  LDST_RETURN_IF_ERROR(
      CheckRange(Member(where, "declination_deg"), range->declination_deg, -180, 180));
  return Status::Ok();
}

namespace {

Status ReadInterpolation(const std::string& text, const std::string& where,
                         PositionInterpolation* out) {
  if (text == "hermite")
    *out = PositionInterpolation::kHermite;
  else if (text == "ecef")
    *out = PositionInterpolation::kEcef;
  else if (text == "geodetic")
    *out = PositionInterpolation::kGeodetic;
  else
    return Bad(where, "'" + text + "' is not one of hermite, ecef, geodetic");
  return Status::Ok();
}

Status ReadAttitudeStream(const io::JsonValue& json, const std::string& where, AlignerOptions* a) {
  ConfigReader r(json, where);
  r.Number("max_gap_s", &a->attitude_max_gap_s)
      .Number("sigma_accel_rad_s2", &a->attitude_sigma_accel_rad_s2);
  LDST_RETURN_IF_ERROR(r.Finish());
  LDST_RETURN_IF_ERROR(CheckDurationS(Member(where, "max_gap_s"), a->attitude_max_gap_s));
  return CheckRange(Member(where, "sigma_accel_rad_s2"), a->attitude_sigma_accel_rad_s2, 0, 1e3);
}

Status ReadPositionStream(const io::JsonValue& json, const std::string& where, AlignerOptions* a) {
  ConfigReader r(json, where);
  std::string interpolation;
  r.Number("max_gap_s", &a->position_max_gap_s)
      .String("interpolation", &interpolation)
      .Number("sigma_velocity_mps", &a->sigma_velocity_mps)
      .Number("sigma_velocity_differenced_mps", &a->sigma_velocity_differenced_mps);
  LDST_RETURN_IF_ERROR(r.Finish());
  LDST_RETURN_IF_ERROR(CheckDurationS(Member(where, "max_gap_s"), a->position_max_gap_s));
  if (!interpolation.empty()) {
    LDST_RETURN_IF_ERROR(
        ReadInterpolation(interpolation, Member(where, "interpolation"), &a->position));
  }
  LDST_RETURN_IF_ERROR(
      CheckRange(Member(where, "sigma_velocity_mps"), a->sigma_velocity_mps, 0, 1e3));
  return CheckRange(Member(where, "sigma_velocity_differenced_mps"),
                    a->sigma_velocity_differenced_mps, 0, 1e3);
}

}  // namespace

Status ReadAlignment(const io::JsonValue& json, const std::string& where, AlignerOptions* a) {
  ConfigReader r(json, where);
  std::string interpolation;
  double max_gap_s = NAN;
  r.Number("max_gap_s", &max_gap_s)
      .Bool("extrapolate", &a->extrapolate)
      .Number("max_extrapolation_s", &a->max_extrapolation_s)
      .String("position_interpolation", &interpolation)
      .Number("pose_history_s", &a->pose_history_s);
  const io::JsonValue* attitude = r.Child("attitude");
  const io::JsonValue* position = r.Child("position");
  LDST_RETURN_IF_ERROR(r.Finish());
  if (!std::isnan(max_gap_s)) {  // both streams at once (the single gap of earlier versions)
    LDST_RETURN_IF_ERROR(CheckDurationS(Member(where, "max_gap_s"), max_gap_s));
    a->attitude_max_gap_s = a->position_max_gap_s = max_gap_s;
  }
  if (!interpolation.empty()) {
    LDST_RETURN_IF_ERROR(
        ReadInterpolation(interpolation, Member(where, "position_interpolation"), &a->position));
  }
  if (attitude) LDST_RETURN_IF_ERROR(ReadAttitudeStream(*attitude, Member(where, "attitude"), a));
  if (position) LDST_RETURN_IF_ERROR(ReadPositionStream(*position, Member(where, "position"), a));
  LDST_RETURN_IF_ERROR(
      CheckRange(Member(where, "max_extrapolation_s"), a->max_extrapolation_s, 0, 60));
  LDST_RETURN_IF_ERROR(CheckDurationS(Member(where, "pose_history_s"), a->pose_history_s));
  if (!(a->pose_history_s > std::max(a->attitude_max_gap_s, a->position_max_gap_s)))
    return Bad(Member(where, "pose_history_s"), "must be > both max_gap_s");
  return Status::Ok();
}

Status ReadSigmas(const io::JsonValue& json, const std::string& where, SightingSigmas* s) {
  ConfigReader r(json, where);
  double heading_deg = geo::RadToDeg(s->heading_rad), pitch_deg = geo::RadToDeg(s->pitch_rad),
         roll_deg = geo::RadToDeg(s->roll_rad);
  r.Number("position_m", &s->position_m)
      .Number("heading_deg", &heading_deg)
      .Number("pitch_deg", &pitch_deg)
      .Number("roll_deg", &roll_deg)
      .Number("range_m", &s->range_m);
  LDST_RETURN_IF_ERROR(r.Finish());
  for (auto [key, value] : {std::pair<const char*, double>{"position_m", s->position_m},
                            {"heading_deg", heading_deg},
                            {"pitch_deg", pitch_deg},
                            {"roll_deg", roll_deg},
                            {"range_m", s->range_m}}) {
    if (!(value >= 0.0)) return Bad(Member(where, key), "must be >= 0");
  }
  s->heading_rad = geo::DegToRad(heading_deg);
  s->pitch_rad = geo::DegToRad(pitch_deg);
  s->roll_rad = geo::DegToRad(roll_deg);
  return Status::Ok();
}

}  // namespace ldst::ingest
