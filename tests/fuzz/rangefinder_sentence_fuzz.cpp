// libFuzzer target: bytes through the range channel's line framer (ingest::LineFramer) and each
// line through ParseRangefinderSentence as TruPulse ($PLTIT) and as LaserAce ($PTNLA), whole and
// again in chunks whose sizes come from the input.
// Properties: a reading has a finite slope distance > 0, a finite azimuth in [-360, 360] and an
// inclination in [-90, 90] when set, and comes only from an HV sentence of its own address; a
// rejection says why; the split of the bytes into reads does not change the lines or outcomes.

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_check.hpp"
#include "line_framer.hpp"
#include "rangefinder_sentence.hpp"

namespace {

using namespace ldst::ingest;

void CheckOutcome(RangefinderFormat format, std::string_view line, const RangefinderOutcome& o) {
  switch (o.kind) {
    case RangefinderKind::kReading: {
      LDST_FUZZ_CHECK(o.reading.has_value(), "a reading is set");
      const RangefinderReading& r = *o.reading;
      LDST_FUZZ_CHECK(std::isfinite(r.slope_distance_m) && r.slope_distance_m > 0,
                      "slope distance finite and > 0");
      if (r.horizontal_distance_m) {
        LDST_FUZZ_CHECK(std::isfinite(*r.horizontal_distance_m) && *r.horizontal_distance_m >= 0,
                        "horizontal distance finite and >= 0");
      }
      if (r.azimuth_deg) {
        LDST_FUZZ_CHECK(std::abs(*r.azimuth_deg) <= 360.0, "azimuth bounded");
      }
      if (r.inclination_deg) {
        LDST_FUZZ_CHECK(std::abs(*r.inclination_deg) <= 90.0, "inclination bounded");
      }
      const std::string prefix = std::string("$") + RangefinderAddress(format) + ",HV,";
      LDST_FUZZ_CHECK(line.find(prefix) != std::string_view::npos, "only an HV sentence reads");
      break;
    }
    case RangefinderKind::kChecksum:
    case RangefinderKind::kMalformed:
    case RangefinderKind::kNoRange:
      LDST_FUZZ_CHECK(!o.reading.has_value() && !o.error.empty(), "a rejection says why");
      break;
    case RangefinderKind::kOtherMessage:
      LDST_FUZZ_CHECK(!o.reading.has_value() && !o.message.empty(), "other message named");
      break;
    case RangefinderKind::kIgnored:
      LDST_FUZZ_CHECK(!o.reading.has_value(), "ignored has no reading");
      break;
  }
}

std::vector<std::string> Frame(std::string_view bytes, std::string_view chunk_sizes) {
  std::vector<std::string> seen;
  LineFramer framer(kMaxRangefinderSentenceLength);
  const auto on_line = [&](std::string_view line, bool too_long) {
    LDST_FUZZ_CHECK(too_long || line.size() <= kMaxRangefinderSentenceLength, "line bound");
    std::string record(line);
    for (RangefinderFormat format : {RangefinderFormat::kPltit, RangefinderFormat::kPtnla}) {
      const RangefinderOutcome o = ParseRangefinderSentence(format, line);
      CheckOutcome(format, line, o);
      record += '\0' + std::to_string(static_cast<int>(o.kind));
      if (o.reading) record += '\0' + std::to_string(o.reading->slope_distance_m);
    }
    seen.push_back(std::move(record));
  };
  ldst::fuzz::FrameInChunks(framer, bytes, chunk_sizes, on_line);
  return seen;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = ldst::fuzz::CheckFramingIgnoresChunks(data, size, Frame);
  for (RangefinderFormat format : {RangefinderFormat::kPltit, RangefinderFormat::kPtnla}) {
    CheckOutcome(format, bytes, ParseRangefinderSentence(format, bytes));
  }
  return 0;
}
