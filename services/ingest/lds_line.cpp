#include "lds_line.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

#include "io/number_text.hpp"

namespace ldst::ingest {
namespace {

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

bool IsIdChar(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.' || c == ':' || c == '-';
}

LdsParseOutcome Malformed(std::string error) {
  LdsParseOutcome outcome;
  outcome.kind = LdsLineKind::kMalformed;
  outcome.error = std::move(error);
  return outcome;
}

std::string Quoted(std::string_view text) { return "'" + PrintableExcerpt(text, 40) + "'"; }

// A finite number or an error text naming the field.
std::optional<double> Number(std::string_view field, const char* name, int index,
                             std::string* error) {
  const io::ParsedNumber parsed = io::ParseDecimal(field);
  const std::string where = "field " + std::to_string(index) + " (" + name + "): ";
  if (!parsed.value) {
    *error = where + (field.empty() ? std::string("is empty") : Quoted(field) + " is not a number");
    return std::nullopt;
  }
  if (!std::isfinite(*parsed.value)) {
    *error = where + Quoted(field) + " is not a finite number";
    return std::nullopt;
  }
  return parsed.value;
}

// A line's tag field.
struct LdsTag {
  enum Kind { kReference, kCommonTarget } kind = kReference;
  std::string id;
};

// "ref=ID" or "tgt=ID" -> the tag, or an error.
std::optional<LdsTag> Tag(std::string_view field, int index, std::string* error) {
  const std::string where = "field " + std::to_string(index) + " (tag): ";
  constexpr std::string_view kRef = "ref=", kTgt = "tgt=";
  LdsTag tag;
  std::string_view id;
  if (field.substr(0, kRef.size()) == kRef) {
    tag.kind = LdsTag::kReference;
    id = field.substr(kRef.size());
  } else if (field.substr(0, kTgt.size()) == kTgt) {
    tag.kind = LdsTag::kCommonTarget;
    id = field.substr(kTgt.size());
  } else {
    *error =
        where + Quoted(field) + " is neither a number nor ref=<reference_id> or tgt=<target_id>";
    return std::nullopt;
  }
  const std::string name = tag.kind == LdsTag::kReference ? "reference_id" : "target_id";
  if (id.empty()) {
    *error = where + std::string(field.substr(0, 4)) + " has an empty " + name;
    return std::nullopt;
  }
  if (id.size() > kMaxReferenceIdLength) {
    *error = where + name + " is " + std::to_string(id.size()) + " characters, at most " +
             std::to_string(kMaxReferenceIdLength) + " allowed";
    return std::nullopt;
  }
  for (char c : id) {
    if (!IsIdChar(c)) {
      *error = where + name + " " + Quoted(id) + " has a character outside A-Z a-z 0-9 _ . : -";
      return std::nullopt;
    }
  }
  tag.id = std::string(id);
  return tag;
}

void ApplyTag(LdsTag tag, LdsReading* reading) {
  (tag.kind == LdsTag::kReference ? reading->reference_id : reading->target_id) = std::move(tag.id);
}

bool LooksLikeTag(std::string_view field) { return field.find('=') != std::string_view::npos; }

}  // namespace

LdsParseOutcome ParseLdsLine(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.remove_suffix(1);
  if (line.size() > kMaxLdsLineLength) {
    return Malformed("line is " + std::to_string(line.size()) + " bytes, longer than " +
                     std::to_string(kMaxLdsLineLength));
  }
  const std::string_view trimmed = Trim(line);
  if (trimmed.empty() || trimmed.front() == '#') {
    LdsParseOutcome outcome;
    outcome.kind = LdsLineKind::kIgnored;
    return outcome;
  }
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = trimmed.find(',', start);
    fields.push_back(Trim(trimmed.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (fields.size() > 3) {
    return Malformed(
        std::to_string(fields.size()) +
        " fields; expected range_m[,signal_strength[,ref=<reference_id> | tgt=<target_id>]]");
  }
  std::string error;
  LdsReading reading;
  const std::optional<double> range = Number(fields[0], "range_m", 1, &error);
  if (!range) return Malformed(error);
  if (!(*range > 0.0)) {
    return Malformed("field 1 (range_m): " + Quoted(fields[0]) + " is not > 0 metres");
  }
  reading.range_m = *range;
  bool tag_seen = false;
  if (fields.size() >= 2) {
    const std::string_view second = fields[1];
    if (LooksLikeTag(second)) {
      if (fields.size() == 3) {
        return Malformed("field 2: the tag must be the last field");
      }
      std::optional<LdsTag> tag = Tag(second, 2, &error);
      if (!tag) return Malformed(error);
      ApplyTag(std::move(*tag), &reading);
      tag_seen = true;
    } else if (!second.empty()) {
      const std::optional<double> strength = Number(second, "signal_strength", 2, &error);
      if (!strength) return Malformed(error);
      reading.signal_strength = *strength;
    } else if (fields.size() == 2) {
      return Malformed("field 2 (signal_strength): is empty (drop the trailing comma)");
    }
  }
  if (fields.size() == 3 && !tag_seen) {
    std::optional<LdsTag> tag = Tag(fields[2], 3, &error);
    if (!tag) return Malformed(error);
    ApplyTag(std::move(*tag), &reading);
  }
  LdsParseOutcome outcome;
  outcome.kind = LdsLineKind::kReading;
  outcome.reading = std::move(reading);
  return outcome;
}

namespace {

// A framed line's outcome: the parsed line, or malformed when it was too long.
LineFramer::LineHandler Parsing(const LdsLineFramer::LineHandler& on_line) {
  return [&on_line](std::string_view line, bool too_long) {
    if (too_long) {
      on_line(line, Malformed("line longer than " + std::to_string(kMaxLdsLineLength) +
                              " bytes (skipped to its end)"));
      return;
    }
    on_line(line, ParseLdsLine(line));
  };
}

}  // namespace

void LdsLineFramer::Feed(std::string_view bytes, bool end_of_message, const LineHandler& on_line) {
  framer_.Feed(bytes, end_of_message, Parsing(on_line));
}

void LdsLineFramer::Finish(const LineHandler& on_line) { framer_.Finish(Parsing(on_line)); }

std::string PrintableExcerpt(std::string_view text, std::size_t max_bytes) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (out.size() >= max_bytes) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out.push_back(static_cast<char>(c));
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", static_cast<unsigned>(c));
      out += hex;
    }
  }
  return out;
}

}  // namespace ldst::ingest
