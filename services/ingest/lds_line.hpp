#pragma once
// The laser distance sensor (LDS) line protocol: plain ASCII, one range per line.
//
//   line     = range_m [ "," [ strength ] [ "," tag ] ]      (CR, LF or CR LF ends a line)
//   range_m  = decimal number, metres, finite and > 0        "123.456", "1.5e2"
//   strength = decimal number, device units, finite          "87"
//   tag      = "ref=" reference_id | "tgt=" target_id        "ref=R1", "tgt=mast-3"
//
// Examples: "123.456", "123.456,87", "123.456,87,ref=R1", "123.456,,ref=R1", "123.456,ref=R1",
// "412.8,90,tgt=mast-3".
// Spaces and tabs around fields are ignored. A reference tag marks the sighting as a sighting
// of the surveyed reference point reference_id (1..63 characters of A-Z a-z 0-9 _ . : -); the
// ingest copies it into Observation.reference_id, which is how an operator marks reference
// sightings for calibration. A common-target tag marks the sighting as one of target_id (same
// character rules), a target that other trackers (or this one from elsewhere) sight too: the
// ingest copies it into Observation.target_id and sets OBS_COMMON_TARGET, and the calibration
// service stores it for network calibration (issue 13). Empty lines and lines starting with '#' are
// ignored (counted). Anything else is malformed: counted, logged with the offending text, and never
// turned into a range (in particular never into a zero range).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "line_framer.hpp"

namespace ldst::ingest {

/// Longest accepted line (bytes, without CR/LF); longer lines are malformed.
inline constexpr std::size_t kMaxLdsLineLength = 256;
/// Longest reference or target id (the bus's Id bound).
inline constexpr std::size_t kMaxReferenceIdLength = 63;

/// One decoded LDS line.
struct LdsReading {
  double range_m = 0.0;                   ///< along the beam, metres, > 0
  std::optional<double> signal_strength;  ///< device units; nullopt = not reported
  std::string reference_id;               ///< from "ref=ID"; empty = not a reference sighting
  std::string target_id;                  ///< from "tgt=ID"; empty = not a common-target sighting
};

enum class LdsLineKind {
  kReading,    ///< a range (reading is set)
  kIgnored,    ///< empty or '#' comment line
  kMalformed,  ///< error names what is wrong
};

struct LdsParseOutcome {
  LdsLineKind kind = LdsLineKind::kMalformed;
  std::optional<LdsReading> reading;
  std::string error;  ///< e.g. "field 1 (range_m): '12,5x' is not a number"
};

/// Parses one line (trailing CR/LF tolerated). Never throws.
LdsParseOutcome ParseLdsLine(std::string_view line);

/// Splits a byte stream (chunks split anywhere) into lines (LineFramer) for ParseLdsLine. A line
/// longer than kMaxLdsLineLength is reported once as malformed (its first bytes as text) and
/// skipped up to its end.
class LdsLineFramer {
 public:
  using LineHandler = std::function<void(std::string_view line, const LdsParseOutcome& outcome)>;

  /// Consumes a chunk. `end_of_message`: the chunk is a whole message (a UDP datagram), so an
  /// unterminated last line ends with it.
  void Feed(std::string_view bytes, bool end_of_message, const LineHandler& on_line);
  /// End of stream: a last line without CR/LF is parsed.
  void Finish(const LineHandler& on_line);

 private:
  LineFramer framer_{kMaxLdsLineLength};
};

/// `text` made safe for a log line: non-printable bytes as \xHH, cut to `max_bytes` with "...".
std::string PrintableExcerpt(std::string_view text, std::size_t max_bytes = 120);

}  // namespace ldst::ingest
