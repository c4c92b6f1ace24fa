#include "rangefinder_sentence.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "io/number_text.hpp"
#include "lds_line.hpp"  // PrintableExcerpt
#include "nmea/sentences.hpp"

namespace ldst::ingest {
namespace {

// Field indexes of an HV sentence (0 = the address).
constexpr std::size_t kMessage = 1, kHd = 2, kAz = 4, kInc = 6, kSd = 8, kHvFields = 10;

RangefinderOutcome Outcome(RangefinderKind kind, std::string error = {}) {
  RangefinderOutcome o;
  o.kind = kind;
  o.error = std::move(error);
  return o;
}

std::string Quoted(std::string_view text) { return "'" + PrintableExcerpt(text, 40) + "'"; }

std::string_view TrimSpaces(std::string_view text) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  return text;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

std::string FieldName(std::size_t index) {
  static const char* const kNames[kHvFields] = {"address",
                                                "message",
                                                "horizontal_distance",
                                                "horizontal_distance unit",
                                                "azimuth",
                                                "azimuth unit",
                                                "inclination",
                                                "inclination unit",
                                                "slope_distance",
                                                "slope_distance unit"};
  return "field " + std::to_string(index) + " (" + kNames[index] + ")";
}

// A unit letter and its factor to the field's base unit (metres or degrees).
struct Unit {
  std::string_view letter;
  double factor;
};
struct Quantity {
  Unit units[3];           ///< an empty letter ends the list
  const char* units_text;  ///< for the error: "M, F or Y"
  double min, max;         ///< bounds in the base unit
  const char* base_unit;   ///< "m", "degrees"
};
const Quantity kDistance = {{{"M", 1.0}, {"F", kMetresPerFoot}, {"Y", kMetresPerYard}},
                            "M, F or Y",
                            0.0,
                            std::numeric_limits<double>::infinity(),
                            "m"};
const Quantity kAzimuth = {{{"D", 1.0}, {"G", kDegreesPerGon}, {"", 0.0}},
                           "D (degrees) or G (gons)",
                           -360.0,
                           360.0,
                           "degrees"};
const Quantity kInclination = {{{"D", 1.0}, {"G", kDegreesPerGon}, {"", 0.0}},
                               "D (degrees) or G (gons)",
                               -90.0,
                               90.0,
                               "degrees"};

// A value/unit pair: nullopt when the value is empty (not measured; an orphan unit is harmless);
// an error when the value is not a finite number, the unit not one of q's or the value (in the
// base unit) outside q's bounds.
struct Measured {
  std::optional<double> value;
  std::string error;
};

Measured Measure(const std::vector<std::string_view>& f, std::size_t i, const Quantity& q) {
  Measured m;
  if (f[i].empty()) return m;
  const io::ParsedNumber parsed = io::ParseDecimal(f[i]);
  if (!parsed.value || !std::isfinite(*parsed.value)) {
    m.error = FieldName(i) + ": " + Quoted(f[i]) + " is not a finite number";
    return m;
  }
  const Unit* unit = nullptr;
  for (const Unit& u : q.units) {
    if (!u.letter.empty() && f[i + 1] == u.letter) unit = &u;
  }
  if (unit == nullptr) {
    m.error = FieldName(i + 1) + ": " + Quoted(f[i + 1]) + " is not " + q.units_text;
    return m;
  }
  const double value = *parsed.value * unit->factor;
  if (value < q.min || value > q.max) {
    m.error = FieldName(i) + ": " + Quoted(f[i]) + (value < q.min ? " is below " : " is above ") +
              io::FormatShortest(value < q.min ? q.min : q.max) + " " + q.base_unit;
    return m;
  }
  m.value = value;
  return m;
}

}  // namespace

std::optional<RangefinderFormat> RangefinderFormatOf(std::string_view name) {
  if (name == "pltit") return RangefinderFormat::kPltit;
  if (name == "ptnla") return RangefinderFormat::kPtnla;
  return std::nullopt;
}

const char* RangefinderAddress(RangefinderFormat format) {
  return format == RangefinderFormat::kPltit ? "PLTIT" : "PTNLA";
}

RangefinderOutcome ParseRangefinderSentence(RangefinderFormat format, std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.remove_suffix(1);
  while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.remove_suffix(1);
  while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
  if (line.empty()) return Outcome(RangefinderKind::kIgnored);
  if (line.size() > kMaxRangefinderSentenceLength) {
    return Outcome(RangefinderKind::kMalformed, "sentence is " + std::to_string(line.size()) +
                                                    " bytes, longer than " +
                                                    std::to_string(kMaxRangefinderSentenceLength));
  }
  const std::string address = RangefinderAddress(format);
  if (line.front() != '$') {
    return Outcome(RangefinderKind::kMalformed, "does not start with '$" + address + ",'");
  }
  std::string_view body = line.substr(1);
  const std::size_t star = body.find('*');
  if (star != std::string_view::npos) {
    const std::string_view sum = body.substr(star + 1);
    body = body.substr(0, star);
    const int hi = sum.size() == 2 ? HexDigit(sum[0]) : -1;
    const int lo = sum.size() == 2 ? HexDigit(sum[1]) : -1;
    if (hi < 0 || lo < 0) {
      return Outcome(RangefinderKind::kChecksum,
                     "checksum " + Quoted(sum) + " is not two hex digits");
    }
    const unsigned expected = nmea::NmeaChecksum(body);
    if (static_cast<unsigned>(hi * 16 + lo) != expected) {
      char text[3];
      static constexpr char kHex[] = "0123456789ABCDEF";
      text[0] = kHex[expected >> 4];
      text[1] = kHex[expected & 0xF];
      text[2] = '\0';
      return Outcome(RangefinderKind::kChecksum,
                     "checksum " + Quoted(sum) + " does not match the sentence's " + text);
    }
  }
  std::vector<std::string_view> f;
  for (std::size_t start = 0;;) {
    const std::size_t comma = body.find(',', start);
    f.push_back(TrimSpaces(body.substr(start, comma - start)));  // " " = an empty field
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (f[0] != address) {
    return Outcome(RangefinderKind::kMalformed,
                   "address " + Quoted(f[0]) + " is not " + address + " (the range format)");
  }
  if (f.size() < 2 || f[kMessage].empty()) {
    return Outcome(RangefinderKind::kMalformed, FieldName(kMessage) + ": missing");
  }
  if (f[kMessage] != "HV") {
    RangefinderOutcome o = Outcome(RangefinderKind::kOtherMessage);
    o.message = PrintableExcerpt(f[kMessage], 16);
    return o;
  }
  // A comma after the last field ("...,<SD>,M,*hh"): an empty 11th field, dropped.
  if (f.size() == kHvFields + 1 && f.back().empty()) f.pop_back();
  if (f.size() != kHvFields) {
    return Outcome(RangefinderKind::kMalformed, "HV sentence has " + std::to_string(f.size()) +
                                                    " fields, expected " +
                                                    std::to_string(kHvFields));
  }
  RangefinderReading reading;
  const Measured hd = Measure(f, kHd, kDistance);
  if (!hd.error.empty()) return Outcome(RangefinderKind::kMalformed, hd.error);
  const Measured az = Measure(f, kAz, kAzimuth);
  if (!az.error.empty()) return Outcome(RangefinderKind::kMalformed, az.error);
  const Measured inc = Measure(f, kInc, kInclination);
  if (!inc.error.empty()) return Outcome(RangefinderKind::kMalformed, inc.error);
  const Measured sd = Measure(f, kSd, kDistance);
  if (!sd.error.empty()) return Outcome(RangefinderKind::kMalformed, sd.error);
  if (!sd.value) return Outcome(RangefinderKind::kNoRange, FieldName(kSd) + ": empty");
  if (!(*sd.value > 0.0)) {
    return Outcome(RangefinderKind::kMalformed,
                   FieldName(kSd) + ": " + Quoted(f[kSd]) + " is not > 0");
  }
  reading.slope_distance_m = *sd.value;
  reading.horizontal_distance_m = hd.value;
  reading.azimuth_deg = az.value;
  reading.inclination_deg = inc.value;
  RangefinderOutcome o = Outcome(RangefinderKind::kReading);
  o.reading = reading;
  return o;
}

}  // namespace ldst::ingest
