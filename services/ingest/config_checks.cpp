#include "config_checks.hpp"

#include <charconv>
#include <cmath>

#include <fmt/format.h>

#include "base/config_limits.hpp"
#include "io/number_text.hpp"

namespace ldst::ingest::config {

Status Bad(const std::string& where, const std::string& message) {
  return InvalidArgument(where + ": " + message);
}

std::string Member(const std::string& where, const char* key) { return where + "." + key; }

Status CheckId(const std::string& where, const std::string& id, bool allow_empty) {
  if (id.empty() && !allow_empty) return Bad(where, "must not be empty");
  if (id.size() > kMaxIdLength) {
    return Bad(where, "'" + id + "' is " + std::to_string(id.size()) + " bytes, at most " +
                          std::to_string(kMaxIdLength) + " allowed");
  }
  return Status::Ok();
}

Status CheckRange(const std::string& where, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    return Bad(where, "must be in [" + io::FormatShortest(lo) + ", " + io::FormatShortest(hi) +
                          "], got " + io::FormatShortest(value));
  }
  return Status::Ok();
}

Status CheckDurationS(const std::string& where, double value_s) {
  if (!(value_s > 0.0) || !std::isfinite(value_s)) {
    return Bad(where, "must be > 0, got " + io::FormatShortest(value_s));
  }
  if (value_s > kMaxConfigDurationS) {
    return Bad(where, "must be at most " + io::FormatShortest(kMaxConfigDurationS) +
                          " s (one day), got " + io::FormatShortest(value_s));
  }
  return Status::Ok();
}

std::optional<std::int64_t> ParseInt64(const std::string& text) {
  std::int64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
  return value;
}

Status ReadStampNs(const io::JsonValue* value, const std::string& where, std::int64_t* out) {
  if (value == nullptr) return Status::Ok();
  if (value->is_string()) {
    const auto parsed = ParseInt64(value->AsString());
    if (!parsed || *parsed < 0)
      return Bad(where, "'" + value->AsString() + "' is not an integer >= 0");
    *out = *parsed;
    return Status::Ok();
  }
  if (value->is_number()) {
    const double v = value->AsNumber();
    if (!(v >= 0.0) || v != std::floor(v) || v > 9007199254740992.0) {
      return Bad(where, "expected an integer in [0, 2^53] (write larger stamps as a string)");
    }
    *out = static_cast<std::int64_t>(v);
    return Status::Ok();
  }
  return Bad(where, std::string("expected an integer or a string, found ") +
                        io::JsonValue::TypeName(value->type()));
}

Status ReadPace(const io::JsonValue* value, const std::string& where, Pace* out) {
  if (value == nullptr) return Status::Ok();
  if (value->is_number()) {
    if (!(value->AsNumber() > 0.0) || !std::isfinite(value->AsNumber())) {
      return Bad(where, "a speed factor must be > 0");
    }
    *out = Pace{false, value->AsNumber()};
    return Status::Ok();
  }
  if (!value->is_string()) {
    return Bad(where, std::string("expected \"realtime\", \"max\" or a factor, found ") +
                          io::JsonValue::TypeName(value->type()));
  }
  Result<Pace> pace = ParsePace(value->AsString());
  if (!pace.ok()) return Bad(where, pace.status().message());
  *out = *pace;
  return Status::Ok();
}

}  // namespace ldst::ingest::config
