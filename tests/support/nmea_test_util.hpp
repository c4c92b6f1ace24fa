#pragma once
// Helpers for the NMEA tests: locating the real logs, building sentences with checksums, and a
// tiny reader of gpsd's TPV JSON lines (string scanning, no JSON library).

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "nmea/sentences.hpp"
#include "test_paths.hpp"

namespace ldst::nmea::testing {

/// The lines of `text`, without their "\n" or "\r\n".
inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    while (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    start = end + 1;
  }
  return lines;
}

/// The real logs (tests/data/nmea, gpsd's corpus): $LDST_SOURCE_DIR/tests/data/nmea (set by
/// ctest), else the source tree this test was compiled from.
inline std::string LogDir() {
  if (const char* source = std::getenv("LDST_SOURCE_DIR"); source != nullptr && *source != '\0') {
    return std::string(source) + "/tests/data/nmea";
  }
  return std::string(test_paths::kSourceDir) + "/tests/data/nmea";
}

/// The whole file, or nullopt when it cannot be read.
inline std::optional<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// "$" + body + "*HH" with the correct checksum.
inline std::string WithChecksum(std::string_view body) {
  char hex[4];
  std::snprintf(hex, sizeof hex, "%02X", static_cast<unsigned>(NmeaChecksum(body)));
  return "$" + std::string(body) + "*" + hex;
}

/// One gpsd TPV report (only the members the tests compare).
struct Tpv {
  int mode = 0;
  std::optional<double> lat;
  std::optional<double> lon;
  std::optional<double> alt_hae;
  std::optional<double> alt_msl;
  std::optional<double> geoid_sep;
  std::optional<std::string> time;  ///< "YYYY-MM-DDTHH:MM:SS.sssZ"
};

/// The number after `"key":` in a flat JSON line.
inline std::optional<double> JsonNumber(std::string_view line, std::string_view key) {
  const std::string pattern = "\"" + std::string(key) + "\":";
  const std::size_t at = line.find(pattern);
  if (at == std::string_view::npos) return std::nullopt;
  const std::string rest(line.substr(at + pattern.size()));
  char* end = nullptr;
  const double value = std::strtod(rest.c_str(), &end);
  if (end == rest.c_str()) return std::nullopt;
  return value;
}

/// The string after `"key":"` in a flat JSON line.
inline std::optional<std::string> JsonString(std::string_view line, std::string_view key) {
  const std::string pattern = "\"" + std::string(key) + "\":\"";
  const std::size_t at = line.find(pattern);
  if (at == std::string_view::npos) return std::nullopt;
  const std::size_t start = at + pattern.size();
  const std::size_t end = line.find('"', start);
  if (end == std::string_view::npos) return std::nullopt;
  return std::string(line.substr(start, end - start));
}

inline bool IsTpvLine(std::string_view line) { return line.rfind("{\"class\":\"TPV\"", 0) == 0; }

inline Tpv ParseTpv(std::string_view line) {
  Tpv tpv;
  tpv.mode = static_cast<int>(JsonNumber(line, "mode").value_or(0));
  tpv.lat = JsonNumber(line, "lat");
  tpv.lon = JsonNumber(line, "lon");
  tpv.alt_hae = JsonNumber(line, "altHAE");
  tpv.alt_msl = JsonNumber(line, "altMSL");
  tpv.geoid_sep = JsonNumber(line, "geoidSep");
  tpv.time = JsonString(line, "time");
  return tpv;
}

/// "YYYY-MM-DDTHH:MM:SS.sssZ" -> (date, seconds of day); nullopt if not that shape.
inline std::optional<std::pair<CivilDate, double>> ParseIsoTime(const std::string& iso) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  double s = 0.0;
  if (std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%lfZ", &y, &mo, &d, &h, &mi, &s) != 6) {
    return std::nullopt;
  }
  return std::make_pair(CivilDate{y, mo, d}, h * 3600.0 + mi * 60.0 + s);
}

/// Seconds of day from a raw sentence's field 1 ("hhmmss.ss"), independent of the parser.
inline std::optional<double> RawTimeOfDay(std::string_view sentence) {
  const std::size_t comma = sentence.find(',');
  if (comma == std::string_view::npos || sentence.size() < comma + 7) return std::nullopt;
  const std::string field(
      sentence.substr(comma + 1, sentence.find_first_of(",*", comma + 1) - comma - 1));
  if (field.size() < 6) return std::nullopt;
  return std::stoi(field.substr(0, 2)) * 3600.0 + std::stoi(field.substr(2, 2)) * 60.0 +
         std::stod(field.substr(4));
}

/// Every double member of a sentence is finite.
inline bool AllFinite(const Sentence& sentence) {
  auto ok = [](double v) { return std::isfinite(v); };
  auto opt = [&](const std::optional<double>& v) { return !v || ok(*v); };
  return std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, GgaFix>) {
          return ok(s.time_of_day_s) && ok(s.lat_deg) && ok(s.lon_deg) && opt(s.hdop) &&
                 opt(s.height_msl_m) && opt(s.geoid_separation_m) && opt(s.dgps_age_s);
        } else if constexpr (std::is_same_v<T, RmcFix>) {
          return ok(s.time_of_day_s) && ok(s.lat_deg) && ok(s.lon_deg) &&
                 opt(s.speed_over_ground_knots) && opt(s.course_over_ground_deg) &&
                 opt(s.magnetic_variation_deg);
        } else if constexpr (std::is_same_v<T, GstAccuracy>) {
          return ok(s.time_of_day_s) && opt(s.rms_residual_m) && opt(s.sigma_major_m) &&
                 opt(s.sigma_minor_m) && opt(s.orientation_deg) && opt(s.sigma_lat_m) &&
                 opt(s.sigma_lon_m) && opt(s.sigma_alt_m);
        } else if constexpr (std::is_same_v<T, HdtHeading>) {
          return ok(s.heading_deg);
        } else if constexpr (std::is_same_v<T, PashrAttitude>) {
          return ok(s.time_of_day_s) && ok(s.heading_deg) && ok(s.roll_deg) && ok(s.pitch_deg) &&
                 opt(s.heave_m) && opt(s.sigma_roll_deg) && opt(s.sigma_pitch_deg) &&
                 opt(s.sigma_heading_deg);
        } else {
          return ok(s.time_of_day_s);
        }
      },
      sentence);
}

/// Documented ranges hold (lat/lon, time of day, headings, non-negative sigmas).
inline bool InDocumentedRanges(const Sentence& sentence) {
  auto tod = [](double t) { return t >= 0.0 && t < 86401.0; };
  auto nonneg = [](const std::optional<double>& v) { return !v || *v >= 0.0; };
  auto heading = [](double h) { return h >= 0.0 && h < 360.0; };
  return std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, GgaFix> || std::is_same_v<T, RmcFix>) {
          bool good =
              tod(s.time_of_day_s) && std::abs(s.lat_deg) <= 90.0 && std::abs(s.lon_deg) <= 180.0;
          if constexpr (std::is_same_v<T, GgaFix>) {
            good = good && s.fix_quality >= 1 && s.fix_quality <= 8 && nonneg(s.hdop);
          }
          return good;
        } else if constexpr (std::is_same_v<T, GstAccuracy>) {
          return tod(s.time_of_day_s) && nonneg(s.sigma_lat_m) && nonneg(s.sigma_lon_m) &&
                 nonneg(s.sigma_alt_m) && nonneg(s.rms_residual_m);
        } else if constexpr (std::is_same_v<T, HdtHeading>) {
          return heading(s.heading_deg);
        } else if constexpr (std::is_same_v<T, PashrAttitude>) {
          return tod(s.time_of_day_s) && heading(s.heading_deg) && std::abs(s.roll_deg) <= 180.0 &&
                 std::abs(s.pitch_deg) <= 90.0 && nonneg(s.sigma_roll_deg) &&
                 nonneg(s.sigma_pitch_deg) && nonneg(s.sigma_heading_deg);
        } else {
          return tod(s.time_of_day_s) && s.date.month >= 1 && s.date.month <= 12;
        }
      },
      sentence);
}

}  // namespace ldst::nmea::testing
