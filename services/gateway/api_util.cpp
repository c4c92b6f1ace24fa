#include "gateway/api_util.hpp"

#include <charconv>
#include <cstdio>
#include <random>

#include "bus/topics.hpp"
#include "model/param_set.hpp"

namespace ldst::gateway {

// The ids the API checks (CheckId) are the IDL's Id (typedef string<63> Id: char[64] in C).
static_assert(kMaxIdBytes + 1 == sizeof(ldst_Id), "kMaxIdBytes is not idl/ldst.idl's Id bound");

namespace {

constexpr char kBase64Url[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
constexpr char kSeparator = '\x1f';

std::string Base64UrlEncode(std::string_view data) {
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < data.size(); i += 3) {
    const std::uint32_t v = (static_cast<std::uint8_t>(data[i]) << 16) |
                            (static_cast<std::uint8_t>(data[i + 1]) << 8) |
                            static_cast<std::uint8_t>(data[i + 2]);
    out += kBase64Url[(v >> 18) & 63];
    out += kBase64Url[(v >> 12) & 63];
    out += kBase64Url[(v >> 6) & 63];
    out += kBase64Url[v & 63];
  }
  if (i + 1 == data.size()) {
    const std::uint32_t v = static_cast<std::uint8_t>(data[i]) << 16;
    out += kBase64Url[(v >> 18) & 63];
    out += kBase64Url[(v >> 12) & 63];
  } else if (i + 2 == data.size()) {
    const std::uint32_t v =
        (static_cast<std::uint8_t>(data[i]) << 16) | (static_cast<std::uint8_t>(data[i + 1]) << 8);
    out += kBase64Url[(v >> 18) & 63];
    out += kBase64Url[(v >> 12) & 63];
    out += kBase64Url[(v >> 6) & 63];
  }
  return out;
}

bool Base64UrlDecode(std::string_view text, std::string* out) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '-') return 62;
    if (c == '_') return 63;
    return -1;
  };
  if (text.size() % 4 == 1) return false;
  out->clear();
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    const int v = value(c);
    if (v < 0) return false;
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out->push_back(static_cast<char>((acc >> bits) & 0xff));
    }
  }
  return true;
}

// FNV-1a, 64 bit: binds a token to the request's filters (not a security measure).
std::string Digest(std::string_view kind, std::string_view filter) {
  std::uint64_t hash = 1469598103934665603ull;
  for (std::string_view part : {kind, std::string_view("\x1f"), filter}) {
    for (char c : part) hash = (hash ^ static_cast<std::uint8_t>(c)) * 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

Status Bad(std::string_view field, const std::string& what) {
  return InvalidArgument(std::string(field) + ": " + what);
}

std::string Quoted(std::string_view text) {
  std::string out = "\"";
  for (char c : text.substr(0, 80)) out += (static_cast<unsigned char>(c) < 0x20) ? '?' : c;
  if (text.size() > 80) out += "...";
  return out + "\"";
}

}  // namespace

grpc::Status ToGrpc(const Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return {static_cast<grpc::StatusCode>(GrpcCodeOf(static_cast<int>(status.code()))),
          status.message()};
}

int GrpcCodeOf(int ldst_status_code) {
  switch (static_cast<StatusCode>(ldst_status_code)) {
    case StatusCode::kOk:
      return grpc::StatusCode::OK;
    case StatusCode::kInvalidArgument:
      return grpc::StatusCode::INVALID_ARGUMENT;
    case StatusCode::kNotFound:
      return grpc::StatusCode::NOT_FOUND;
    case StatusCode::kFailedPrecondition:
      return grpc::StatusCode::FAILED_PRECONDITION;
    case StatusCode::kUnavailable:
      return grpc::StatusCode::UNAVAILABLE;
    case StatusCode::kAborted:
      return grpc::StatusCode::ABORTED;
    case StatusCode::kIoError:
    case StatusCode::kInternal:
      return grpc::StatusCode::INTERNAL;
    case StatusCode::kUnauthenticated:
      return grpc::StatusCode::UNAUTHENTICATED;
    case StatusCode::kPermissionDenied:
      return grpc::StatusCode::PERMISSION_DENIED;
  }
  return grpc::StatusCode::UNKNOWN;
}

Status CheckId(std::string_view field, std::string_view id) {
  if (id.empty()) return Bad(field, "must not be empty");
  if (id.size() > kMaxIdBytes)
    return Bad(field, "is " + std::to_string(id.size()) + " bytes, at most " +
                          std::to_string(kMaxIdBytes) + " allowed");
  for (char c : id) {
    if (c == '/' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      return Bad(field, "id " + Quoted(id) + " must not contain '/' or control characters");
  }
  return Status::Ok();
}

Status CheckReferencePointId(std::string_view field, std::string_view id) {
  if (id.empty()) return Bad(field, "must not be empty");
  if (id.size() > kMaxIdBytes)
    return Bad(field, "is " + std::to_string(id.size()) + " characters, at most 63 allowed");
  for (char c : id) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return Bad(field, Quoted(id) + " must match [A-Za-z0-9_.-]{1,63}");
  }
  return Status::Ok();
}

Result<std::string> ParseTrackerName(std::string_view field, std::string_view name,
                                     bool allow_all) {
  constexpr std::string_view kPrefix = "trackers/";
  if (name.substr(0, kPrefix.size()) != kPrefix)
    return Bad(field, "expected \"trackers/{tracker}\", got " + Quoted(name));
  const std::string_view id = name.substr(kPrefix.size());
  if (id == "-") {
    if (allow_all) return std::string();
    return Bad(field, "\"trackers/-\" (every tracker) is not supported here; name one tracker");
  }
  if (Status s = CheckId(field, id); !s.ok())
    return Bad(field,
               "expected \"trackers/{tracker}\", got " + Quoted(name) + " (" + s.message() + ")");
  return std::string(id);
}

Result<ChildName> ParseTrackerChild(std::string_view field, std::string_view name,
                                    std::string_view collection) {
  const std::string expected =
      "expected \"trackers/{tracker}/" + std::string(collection) + "/{id}\", got " + Quoted(name);
  constexpr std::string_view kPrefix = "trackers/";
  if (name.substr(0, kPrefix.size()) != kPrefix) return Bad(field, expected);
  const std::string_view rest = name.substr(kPrefix.size());
  const std::size_t slash = rest.find('/');
  if (slash == std::string_view::npos) return Bad(field, expected);
  const std::string_view tracker = rest.substr(0, slash);
  const std::string_view tail = rest.substr(slash + 1);
  if (tail.substr(0, collection.size()) != collection || tail.size() <= collection.size() + 1 ||
      tail[collection.size()] != '/')
    return Bad(field, expected);
  const std::string_view child = tail.substr(collection.size() + 1);
  if (Status s = CheckId(field, tracker); !s.ok())
    return Bad(field, expected + " (tracker: " + s.message() + ")");
  if (Status s = CheckId(field, child); !s.ok())
    return Bad(field, expected + " (id: " + s.message() + ")");
  return ChildName{std::string(tracker), std::string(child)};
}

Result<std::string> ParseReferencePointName(std::string_view field, std::string_view name) {
  constexpr std::string_view kPrefix = "referencePoints/";
  if (name.substr(0, kPrefix.size()) != kPrefix)
    return Bad(field, "expected \"referencePoints/{reference_point}\", got " + Quoted(name));
  const std::string_view id = name.substr(kPrefix.size());
  if (Status s = CheckReferencePointId(field, id); !s.ok()) return s;
  return std::string(id);
}

Result<std::string> ParseNetworkRunName(std::string_view field, std::string_view name) {
  constexpr std::string_view kPrefix = "networkCalibrationRuns/";
  if (name.substr(0, kPrefix.size()) != kPrefix)
    return Bad(field, "expected \"networkCalibrationRuns/{run}\", got " + Quoted(name));
  const std::string_view id = name.substr(kPrefix.size());
  if (Status s = CheckId(field, id); !s.ok()) return s;
  return std::string(id);
}

std::string TrackerName(std::string_view tracker) { return "trackers/" + std::string(tracker); }
std::string CalibrationName(std::string_view tracker, std::string_view calibration_id) {
  return TrackerName(tracker) + "/calibrations/" + std::string(calibration_id);
}
std::string RunName(std::string_view tracker, std::string_view run_id) {
  return TrackerName(tracker) + "/calibrationRuns/" + std::string(run_id);
}
std::string NetworkRunName(std::string_view run_id) {
  return "networkCalibrationRuns/" + std::string(run_id);
}
std::string ReferencePointName(std::string_view id) { return "referencePoints/" + std::string(id); }

Result<int> PageSize(std::int32_t page_size) {
  if (page_size < 0) return Bad("page_size", "must be >= 0, got " + std::to_string(page_size));
  if (page_size == 0) return kDefaultPageSize;
  return std::min(page_size, kMaxPageSize);
}

std::string EncodePageToken(std::string_view kind, std::string_view filter,
                            const std::vector<std::string>& keys) {
  std::string plain = "v1";
  plain += kSeparator;
  plain += kind;
  plain += kSeparator;
  plain += Digest(kind, filter);
  std::string joined;
  for (const std::string& key : keys) {
    joined += kSeparator;
    joined += key;
  }
  plain += kSeparator;
  plain += Digest("keys", joined);
  plain += joined;
  return Base64UrlEncode(plain);
}

Result<std::vector<std::string>> DecodePageToken(std::string_view token, std::string_view kind,
                                                 std::string_view filter, std::size_t key_count) {
  if (token.empty()) return std::vector<std::string>();
  std::string plain;
  if (!Base64UrlDecode(token, &plain))
    return Bad("page_token", "is not a token this server issued");
  // "v1", kind, filter digest, keys digest, then the keys; the last key takes the rest (it may
  // hold anything).
  constexpr std::size_t kHead = 4;
  std::vector<std::string> parts;
  std::size_t start = 0;
  std::size_t keys_at = std::string::npos;  // where the separator before the first key is
  for (;;) {
    const std::size_t sep =
        parts.size() + 1 >= kHead + key_count ? std::string::npos : plain.find(kSeparator, start);
    if (parts.size() == kHead - 1) keys_at = start + 16;  // a digest is 16 hex digits
    parts.push_back(
        plain.substr(start, sep == std::string::npos ? std::string::npos : sep - start));
    if (sep == std::string::npos) break;
    start = sep + 1;
  }
  if (parts.size() != kHead + key_count || parts[0] != "v1" || parts[1] != kind)
    return Bad("page_token", "is not a token this server issued for this list");
  if (parts[2] != Digest(kind, filter))
    return Bad("page_token",
               "was issued for a request with other filters; repeat the same filters");
  // A changed, cut or lengthened token fails the keys digest.
  if (keys_at > plain.size() || parts[3] != Digest("keys", plain.substr(keys_at)))
    return Bad("page_token", "is corrupt");
  return std::vector<std::string>(parts.begin() + kHead, parts.end());
}

Result<std::int64_t> TokenInt(const std::string& key) {
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(key.data(), key.data() + key.size(), value);
  if (ec != std::errc() || end != key.data() + key.size() || key.empty())
    return Bad("page_token", "is corrupt");
  return value;
}

Result<std::vector<std::string>> ParseParamList(std::string_view field,
                                                const std::vector<std::string>& elements,
                                                AttitudeModel model) {
  std::vector<std::string> flat;
  for (const std::string& element : elements)
    for (std::string& item : SplitParamList(element)) flat.push_back(std::move(item));
  if (flat.empty()) return flat;
  if (Result<std::vector<Param>> set = ResolveParamSet(flat, DefaultParams(model), field);
      !set.ok())
    return set.status();
  return flat;
}

std::string RandomId(std::string_view prefix) {
  static thread_local std::mt19937_64 engine{std::random_device{}()};
  char text[32];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(engine()));
  return std::string(prefix) + text;
}

}  // namespace ldst::gateway
