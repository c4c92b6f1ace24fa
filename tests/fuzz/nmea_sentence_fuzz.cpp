// libFuzzer target: one NMEA line through nmea::ParseSentence (the first byte picks whether a
// checksum is required, so that the field validators are reached without a valid '*hh').
// Properties: a parsed sentence has finite fields in their documented ranges; a rejection names
// its reason.

#include <cmath>
#include <string_view>
#include <variant>

#include "fuzz_check.hpp"
#include "nmea/sentences.hpp"

namespace {

using namespace ldst::nmea;

void CheckLatLon(double lat_deg, double lon_deg) {
  LDST_FUZZ_CHECK(std::isfinite(lat_deg) && std::abs(lat_deg) <= 90.0, "latitude");
  LDST_FUZZ_CHECK(std::isfinite(lon_deg) && std::abs(lon_deg) <= 180.0, "longitude");
}

void CheckHeading(double heading_deg) {
  LDST_FUZZ_CHECK(std::isfinite(heading_deg) && heading_deg >= 0.0 && heading_deg < 360.0,
                  "heading in [0, 360)");
}

void CheckTimeOfDay(double time_of_day_s) {
  LDST_FUZZ_CHECK(std::isfinite(time_of_day_s) && time_of_day_s >= 0.0 && time_of_day_s < 86401.0,
                  "time of day");
}

struct SentenceChecks {
  void operator()(const GgaFix& s) const {
    CheckTimeOfDay(s.time_of_day_s);
    CheckLatLon(s.lat_deg, s.lon_deg);
    if (s.height_msl_m) LDST_FUZZ_CHECK(std::isfinite(*s.height_msl_m), "GGA height");
  }
  void operator()(const RmcFix& s) const {
    CheckTimeOfDay(s.time_of_day_s);
    CheckLatLon(s.lat_deg, s.lon_deg);
    if (s.course_over_ground_deg) CheckHeading(*s.course_over_ground_deg);
  }
  void operator()(const GstAccuracy& s) const { CheckTimeOfDay(s.time_of_day_s); }
  void operator()(const HdtHeading& s) const { CheckHeading(s.heading_deg); }
  void operator()(const PashrAttitude& s) const {
    CheckTimeOfDay(s.time_of_day_s);
    CheckHeading(s.heading_deg);
    LDST_FUZZ_CHECK(std::isfinite(s.roll_deg) && std::isfinite(s.pitch_deg), "PASHR angles");
  }
  void operator()(const ZdaTime& s) const {
    CheckTimeOfDay(s.time_of_day_s);
    LDST_FUZZ_CHECK(s.date.month >= 1 && s.date.month <= 12, "ZDA month");
    LDST_FUZZ_CHECK(s.date.day >= 1 && s.date.day <= 31, "ZDA day");
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  ParserOptions options;
  options.require_checksum = (data[0] & 1) == 0;
  const std::string_view line = ldst::fuzz::AsText(data + 1, size - 1);
  const ParseOutcome outcome = ParseSentence(line, options);
  if (outcome.ok()) {
    std::visit(SentenceChecks{}, *outcome.sentence);
    LDST_FUZZ_CHECK(SentenceTypeName(*outcome.sentence) != nullptr, "type name");
  } else {
    LDST_FUZZ_CHECK(!outcome.rejection.reason.empty(), "a rejection says why");
    LDST_FUZZ_CHECK(!outcome.rejection.ToStatus().ok(), "a rejection is an error status");
  }
  return 0;
}
