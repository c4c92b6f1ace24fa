#include "gateway/access_policy.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <sys/stat.h>

namespace ldst::gateway {
namespace {

constexpr std::size_t kMinTokenChars = 16;
constexpr std::size_t kMaxIdentityChars = 63;
constexpr std::string_view kSha256Prefix = "sha256:";

std::array<unsigned char, 32> Sha256(std::string_view text) {
  std::array<unsigned char, 32> digest{};
  unsigned int size = 0;
  EVP_Digest(text.data(), text.size(), digest.data(), &size, EVP_sha256(), nullptr);
  return digest;
}

bool IsIdentity(std::string_view name) {
  if (name.empty() || name.size() > kMaxIdentityChars) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '.' || c == '@' ||
           c == '-';
  });
}

std::optional<std::array<unsigned char, 32>> HexDigest(std::string_view hex) {
  if (hex.size() != 64) return std::nullopt;
  std::array<unsigned char, 32> digest{};
  for (std::size_t i = 0; i < 32; ++i) {
    unsigned value = 0;
    for (char c : hex.substr(2 * i, 2)) {
      const int d = std::isdigit(static_cast<unsigned char>(c)) ? c - '0'
                    : (c >= 'a' && c <= 'f')                    ? c - 'a' + 10
                    : (c >= 'A' && c <= 'F')                    ? c - 'A' + 10
                                                                : -1;
      if (d < 0) return std::nullopt;
      value = value * 16 + static_cast<unsigned>(d);
    }
    digest[i] = static_cast<unsigned char>(value);
  }
  return digest;
}

Role DefaultAnonymousRole(const AccessOptions& options, bool client_ca_configured) {
  const bool any_authentication = !options.tokens_file.empty() || client_ca_configured;
  return any_authentication ? Role::kNone : Role::kAdmin;
}

}  // namespace

const char* RoleName(Role role) {
  switch (role) {
    case Role::kNone:
      return "none";
    case Role::kViewer:
      return "viewer";
    case Role::kOperator:
      return "operator";
    case Role::kAdmin:
      return "admin";
  }
  return "none";
}

std::optional<Role> RoleFromName(std::string_view name) {
  for (Role r : {Role::kNone, Role::kViewer, Role::kOperator, Role::kAdmin})
    if (name == RoleName(r)) return r;
  return std::nullopt;
}

const char* IdentitySourceName(IdentitySource source) {
  switch (source) {
    case IdentitySource::kAnonymous:
      return "anonymous";
    case IdentitySource::kToken:
      return "token";
    case IdentitySource::kCertificate:
      return "certificate";
  }
  return "anonymous";
}

// ---- Tokens ----------------------------------------------------------------------------------

Result<TokenTable> TokenTable::Parse(std::string_view text, std::string_view where) {
  TokenTable table;
  std::istringstream lines{std::string(text)};
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    const auto at = [&](const std::string& message) {
      return InvalidArgument(fmt::format("{}:{}: {}", where, number, message));
    };
    std::istringstream fields(line);
    std::string token, identity, role_name, extra;
    if (!(fields >> token) || token[0] == '#') continue;
    if (!(fields >> identity >> role_name)) return at("expected \"<token> <identity> <role>\"");
    if (fields >> extra) return at("unexpected text after the role: \"" + extra + "\"");
    Entry entry;
    if (token.rfind(kSha256Prefix, 0) == 0) {
      std::optional<std::array<unsigned char, 32>> digest =
          HexDigest(std::string_view(token).substr(kSha256Prefix.size()));
      if (!digest) return at("sha256: expects 64 hex digits");
      entry.sha256 = *digest;
    } else {
      if (token.size() < kMinTokenChars)
        return at(fmt::format("token: shorter than {} characters", kMinTokenChars));
      entry.sha256 = Sha256(token);
    }
    if (!IsIdentity(identity)) return at("identity: expected [A-Za-z0-9_.@-]{1,63}");
    std::optional<Role> role = RoleFromName(role_name);
    if (!role)
      return at("role: expected none, viewer, operator or admin, got \"" + role_name + "\"");
    entry.identity = identity;
    entry.role = *role;
    for (const Entry& e : table.entries_)
      if (e.sha256 == entry.sha256) return at("token: listed twice");
    table.entries_.push_back(std::move(entry));
  }
  return table;
}

std::optional<Identity> TokenTable::Find(std::string_view bearer_token) const {
  const std::array<unsigned char, 32> digest = Sha256(bearer_token);
  const Entry* found = nullptr;
  for (const Entry& e : entries_) {  // every entry, no early exit
    const bool same = CRYPTO_memcmp(e.sha256.data(), digest.data(), digest.size()) == 0;
    if (same) found = &e;
  }
  if (found == nullptr) return std::nullopt;
  return Identity{found->identity, found->role, IdentitySource::kToken};
}

Result<TokenTable> LoadTokenFile(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return IoError(path + ": cannot read the tokens file");
  if ((info.st_mode & (S_IRWXG | S_IRWXO)) != 0)
    return FailedPrecondition(path +
                              ": the tokens file is accessible by group or others (chmod 600)");
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path + ": cannot read the tokens file");
  std::ostringstream text;
  text << in.rdbuf();
  return TokenTable::Parse(text.str(), path);
}

std::optional<std::string_view> BearerToken(std::string_view header) {
  constexpr std::string_view kScheme = "bearer ";
  if (header.size() <= kScheme.size()) return std::nullopt;
  for (std::size_t i = 0; i < kScheme.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(header[i])) != kScheme[i]) return std::nullopt;
  std::string_view token = header.substr(kScheme.size());
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
  if (token.empty()) return std::nullopt;
  return token;
}

// ---- Policy ----------------------------------------------------------------------------------

const std::map<std::string, MethodRule, std::less<>>& DefaultMethodRules() {
  static const std::map<std::string, MethodRule, std::less<>> rules = {
      {"ListTrackers", {Role::kViewer, false}},
      {"GetTracker", {Role::kViewer, false}},
      {"CreateReferencePoint", {Role::kOperator, true}},
      {"GetReferencePoint", {Role::kViewer, false}},
      {"ListReferencePoints", {Role::kViewer, false}},
      {"DeleteReferencePoint", {Role::kAdmin, true}},
      {"CreateCalibrationRun", {Role::kOperator, true}},
      {"GetCalibrationRun", {Role::kViewer, false}},
      {"ListCalibrationRuns", {Role::kViewer, false}},
      {"WatchCalibrationRun", {Role::kViewer, false}},
      {"CreateNetworkCalibrationRun", {Role::kOperator, true}},
      {"GetNetworkCalibrationRun", {Role::kViewer, false}},
      {"ListNetworkCalibrationRuns", {Role::kViewer, false}},
      {"GetCalibration", {Role::kViewer, false}},
      {"ListCalibrations", {Role::kViewer, false}},
      {"ActivateCalibration", {Role::kAdmin, true}},
      {"QueryTargetPositions", {Role::kViewer, false}},
      {"StreamTargetPositions", {Role::kViewer, false}},
      {"ListPositionGaps", {Role::kViewer, false}},
      {"ListAuditRecords", {Role::kAdmin, false}},
  };
  return rules;
}

const std::map<std::string, MethodRule, std::less<>>& WebResourceRules() {
  static const std::map<std::string, MethodRule, std::less<>> rules = {
      {std::string(kMetricsRule), {Role::kViewer, false}},
  };
  return rules;
}

Result<AccessPolicy> AccessPolicy::Create(const AccessOptions& options, bool client_ca_configured) {
  AccessPolicy policy;
  policy.rules_ = DefaultMethodRules();
  policy.rules_.insert(WebResourceRules().begin(), WebResourceRules().end());
  for (const auto& [method, role] : options.method_roles) {
    auto it = policy.rules_.find(method);
    if (it == policy.rules_.end())
      return InvalidArgument("access.methods." + method + ": no such method");
    it->second.role = role;
  }
  if (!options.tokens_file.empty()) {
    Result<TokenTable> tokens = LoadTokenFile(options.tokens_file);
    if (!tokens.ok())
      return Status(tokens.status().code(), "access.tokens_file: " + tokens.status().message());
    policy.tokens_ = std::move(tokens).value();
  }
  for (const auto& [name, role] : options.certificate_roles) {
    if (name.empty()) return InvalidArgument("access.certificates: empty certificate name");
  }
  policy.certificate_roles_ = options.certificate_roles;
  policy.authentication_configured_ = !options.tokens_file.empty() || client_ca_configured;
  policy.anonymous_role_ =
      options.anonymous_role.value_or(DefaultAnonymousRole(options, client_ca_configured));
  return policy;
}

std::optional<MethodRule> AccessPolicy::Rule(std::string_view method) const {
  auto it = rules_.find(method);
  if (it == rules_.end()) return std::nullopt;
  return it->second;
}

Status AccessPolicy::Check(std::string_view method, const std::optional<Identity>& identity) const {
  std::optional<MethodRule> rule = Rule(method);
  if (!rule) {
    return {StatusCode::kPermissionDenied,
            fmt::format("{}: not a method the access policy knows", method)};
  }
  if (!identity) {
    return {StatusCode::kUnauthenticated,
            fmt::format("{} needs role {}: no valid credentials (bearer token or client "
                        "certificate)",
                        method, RoleName(rule->role))};
  }
  if (identity->role < rule->role) {
    return {StatusCode::kPermissionDenied,
            fmt::format("{} needs role {}; {} ({}) has role {}", method, RoleName(rule->role),
                        identity->name, IdentitySourceName(identity->source),
                        RoleName(identity->role))};
  }
  return Status::Ok();
}

AccessDecision AccessPolicy::Authorize(std::string_view method,
                                       std::optional<std::string_view> authorization,
                                       const std::vector<std::string>& certificate_names) const {
  AccessDecision d;
  if (authorization) {
    d.identity = {"unknown-token", Role::kNone, IdentitySource::kToken};
    std::optional<std::string_view> token = BearerToken(*authorization);
    std::optional<Identity> found = token ? tokens_.Find(*token) : std::nullopt;
    if (!found) {
      d.status = {StatusCode::kUnauthenticated,
                  fmt::format("{}: the authorization header is not a known bearer token", method)};
      return d;
    }
    d.identity = std::move(*found);
  } else if (!certificate_names.empty()) {
    d.identity = {certificate_names.front(), Role::kNone, IdentitySource::kCertificate};
    for (const std::string& name : certificate_names) {  // the first listed name wins
      auto it = certificate_roles_.find(name);
      if (it != certificate_roles_.end()) {
        d.identity = {name, it->second, IdentitySource::kCertificate};
        break;
      }
    }
  } else {
    d.identity = {"anonymous", anonymous_role_, IdentitySource::kAnonymous};
    if (anonymous_role_ == Role::kNone) {
      d.status = Check(method, std::nullopt);
      return d;
    }
  }
  d.status = Check(method, d.identity);
  return d;
}

}  // namespace ldst::gateway
