#pragma once
// Checks and small readers shared by the ingest's config readers (tracker_config_json.cpp,
// transport_config_json.cpp, ingest_config.cpp, command_line.cpp). Every error is an
// InvalidArgument whose message starts with the member path or flag it is about.

#include <cstdint>
#include <optional>
#include <string>

#include "base/result.hpp"
#include "io/json.hpp"
#include "tracker_config.hpp"

// Ingest-local: returns the Status of `expr` when it is an error.
#define LDST_RETURN_IF_ERROR(expr)      \
  do {                                  \
    if (Status _s = (expr); !_s.ok()) { \
      return _s;                        \
    }                                   \
  } while (false)

namespace ldst::ingest::config {

inline constexpr std::size_t kMaxIdLength = 63;

/// InvalidArgument("<where>: <message>").
Status Bad(const std::string& where, const std::string& message);
/// "<where>.<key>".
std::string Member(const std::string& where, const char* key);
/// An id of at most 63 bytes (empty only when allowed).
Status CheckId(const std::string& where, const std::string& id, bool allow_empty);
/// lo <= value <= hi (NaN fails).
Status CheckRange(const std::string& where, double value, double lo, double hi);
/// A duration in seconds: > 0 and at most kMaxConfigDurationS (one day, base/config_limits.hpp).
Status CheckDurationS(const std::string& where, double value_s);
/// A decimal int64 ("-" allowed), nullopt when the text is not exactly one.
std::optional<std::int64_t> ParseInt64(const std::string& text);
/// A UTC ns stamp: an integer JSON number (exact to 2^53) or a decimal string; null = absent.
Status ReadStampNs(const io::JsonValue* value, const std::string& where, std::int64_t* out);
/// "realtime" | "max" | a factor (number or text); null = absent.
Status ReadPace(const io::JsonValue* value, const std::string& where, Pace* out);

}  // namespace ldst::ingest::config
