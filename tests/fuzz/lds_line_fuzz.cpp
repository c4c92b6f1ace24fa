// libFuzzer target: bytes through the LDS line framer (ingest::LdsLineFramer, which calls
// ParseLdsLine per line), whole and again in chunks whose sizes come from the input.
// Properties: a reading has a finite range > 0 and a bounded reference id; a malformed line says
// why; the split of the bytes into reads does not change the lines or their outcomes.

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_check.hpp"
#include "lds_line.hpp"

namespace {

using namespace ldst::ingest;

void CheckOutcome(std::string_view line, const LdsParseOutcome& outcome) {
  LDST_FUZZ_CHECK(line.size() <= kMaxLdsLineLength || outcome.kind == LdsLineKind::kMalformed,
                  "an over-long line is malformed");
  switch (outcome.kind) {
    case LdsLineKind::kReading:
      LDST_FUZZ_CHECK(outcome.reading.has_value(), "a reading is set");
      LDST_FUZZ_CHECK(std::isfinite(outcome.reading->range_m) && outcome.reading->range_m > 0,
                      "range_m finite and > 0");
      LDST_FUZZ_CHECK(outcome.reading->reference_id.size() <= kMaxReferenceIdLength,
                      "reference id bound");
      if (outcome.reading->signal_strength)
        LDST_FUZZ_CHECK(std::isfinite(*outcome.reading->signal_strength), "signal finite");
      break;
    case LdsLineKind::kMalformed:
      LDST_FUZZ_CHECK(!outcome.error.empty(), "a malformed line says why");
      break;
    case LdsLineKind::kIgnored:
      break;
  }
  LDST_FUZZ_CHECK(PrintableExcerpt(line, 120).size() <= 120 + 3 + 3, "excerpt bounded");
}

std::vector<std::string> Frame(std::string_view bytes, std::string_view chunk_sizes) {
  std::vector<std::string> seen;
  LdsLineFramer framer;
  const auto on_line = [&](std::string_view line, const LdsParseOutcome& outcome) {
    CheckOutcome(line, outcome);
    seen.push_back(std::string(line) + '\0' + std::to_string(static_cast<int>(outcome.kind)));
  };
  ldst::fuzz::FrameInChunks(framer, bytes, chunk_sizes, on_line);
  return seen;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = ldst::fuzz::CheckFramingIgnoresChunks(data, size, Frame);
  CheckOutcome(bytes.substr(0, kMaxLdsLineLength),
               ParseLdsLine(bytes.substr(0, kMaxLdsLineLength)));
  return 0;
}
