#pragma once
// Survey rangefinder sentences on the range channel (format "pltit" or "ptnla"): NMEA-style,
// one per line, the horizontal vector (HV) message of
//
//   Laser Technology TruPulse   $PLTIT,HV,<HD>,<unit>,<AZ>,<unit>,<INC>,<unit>,<SD>,<unit>[*hh]
//   Trimble LaserAce            $PTNLA,HV,<HD>,<unit>,<HA>,<unit>,<VA>,<unit>,<SD>,<unit>[*hh]
//
// HD horizontal distance, AZ/HA azimuth (the device's compass: magnetic, or true when the device
// applies a declination), INC/VA inclination (up positive), SD slope distance. Distance units
// M (metres), F (international feet, 0.3048 m), Y (yards, 0.9144 m); angle unit D (degrees) or
// G (gons, 0.9 deg: some devices can be set to it). An empty or all-space value = not measured
// (its unit may then be empty too). A comma between the last field and '*' is accepted (some
// devices' manuals print the layout that way). The checksum, when present, is
// the XOR of the characters between '$' and '*' as two hex digits (either case) and must match;
// without '*hh' the sentence is taken as it is. The slope distance is the range; azimuth and
// inclination are kept for the pointing check (sensor_pipeline.hpp).
// Other message types of the same device ($PLTIT,HT,... height, $PLTIT,ML,... missing line, ...)
// are recognised and ignored (counted), never read as ranges. Empty lines are ignored; anything
// else (another talker, a bad number or unit, a wrong field count) is malformed.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace ldst::ingest {

/// Longest accepted sentence (bytes, without CR/LF): NMEA's 82 with room to spare.
inline constexpr std::size_t kMaxRangefinderSentenceLength = 128;

/// Exact unit factors (international foot and yard; 400 gons to the circle).
inline constexpr double kMetresPerFoot = 0.3048;
inline constexpr double kMetresPerYard = 0.9144;
inline constexpr double kDegreesPerGon = 0.9;

enum class RangefinderFormat {
  kPltit,  ///< Laser Technology TruPulse, "$PLTIT"
  kPtnla,  ///< Trimble LaserAce, "$PTNLA"
};
/// "pltit" | "ptnla" -> the format; nullopt for anything else ("lds" included).
std::optional<RangefinderFormat> RangefinderFormatOf(std::string_view name);
/// The sentence's address without '$': "PLTIT" or "PTNLA".
const char* RangefinderAddress(RangefinderFormat format);

/// One HV sentence with a slope distance.
struct RangefinderReading {
  double slope_distance_m = 0.0;  ///< the range, metres, finite and > 0
  std::optional<double> horizontal_distance_m;
  std::optional<double> azimuth_deg;      ///< degrees as sent (compass, not wrapped), [-360, 360]
  std::optional<double> inclination_deg;  ///< degrees, [-90, 90], up positive
  bool has_pointing() const { return azimuth_deg.has_value() && inclination_deg.has_value(); }
};

enum class RangefinderKind {
  kReading,       ///< an HV sentence with a slope distance (reading is set)
  kNoRange,       ///< an HV sentence without a slope distance
  kOtherMessage,  ///< the device's sentence of another message type (message names it)
  kIgnored,       ///< an empty line
  kChecksum,      ///< '*hh' present but not two hex digits or not the XOR of the body
  kMalformed,     ///< error says what is wrong
};

struct RangefinderOutcome {
  RangefinderKind kind = RangefinderKind::kMalformed;
  std::optional<RangefinderReading> reading;
  std::string message;  ///< kOtherMessage: the message type ("HT"); else empty
  std::string error;    ///< kNoRange, kChecksum, kMalformed: what is wrong, naming the field
};

/// Parses one line (trailing CR/LF tolerated) as a sentence of `format`. Never throws.
RangefinderOutcome ParseRangefinderSentence(RangefinderFormat format, std::string_view line);

}  // namespace ldst::ingest
