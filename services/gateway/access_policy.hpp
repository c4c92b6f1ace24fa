#pragma once
// Who may call what on the gateway: identities, roles, the bearer-token table and the per-method
// policy. No gRPC or HTTP types: the gRPC handlers (grpc_access.hpp) and any HTTP front end
// share this check and map its status onto their own codes.
//
// Roles are ordered: none < viewer < operator < admin; a method needs a minimum role.
//   viewer    reads and streams (Get*, List*, Query*, Stream*, Watch*)
//   operator  + reference points and calibration runs (CreateReferencePoint, CreateCalibrationRun)
//   admin     + activation and deletion (ActivateCalibration, DeleteReferencePoint), the audit
//             log (ListAuditRecords)
// DefaultMethodRules() lists every ldst.v1.TrackerApi rpc (a test checks it against the proto's
// descriptor), WebResourceRules() the web view's other resources (/metrics: viewer); the
// gateway config's "access.methods" may change any of their roles.
//
// Identities, in this order:
//   1. a bearer token ("authorization: Bearer <token>"), looked up in the tokens file; a token
//      that is given but unknown is UNAUTHENTICATED (it never falls back to 2. or 3.);
//   2. a verified client certificate (mutual TLS): its subject alternative names and common
//      name, looked up in "access.certificates" (name -> role); a verified certificate whose
//      names are all unlisted is an identity with role none (PERMISSION_DENIED everywhere);
//   3. otherwise anonymous, with "access.anonymous_role". Its default: admin when neither a
//      tokens file nor a client CA is configured (no authentication at all: the gateway's
//      behaviour before access control; the gateway refuses that on a non-loopback address
//      unless --insecure), none otherwise (UNAUTHENTICATED).
//
// Tokens file (never on the command line; path in "access.tokens_file"): one entry a line,
//     <token> <identity> <role>          e.g.  2f0c...e9 alice operator
//     sha256:<64 hex digits> <identity> <role>   the token's SHA-256 instead of the token
// '#' starts a comment line; blank lines are skipped. A plain token has >= 16 characters (no
// spaces); identities are [A-Za-z0-9_.@-]{1,63}; a token listed twice is an error. The file
// must not be readable or writable by group or others (chmod 600). In memory only each
// token's SHA-256 is kept; Find() compares the presented token's digest with every entry in
// constant time (CRYPTO_memcmp, no early exit).

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.hpp"

namespace ldst::gateway {

enum class Role : int { kNone = 0, kViewer = 1, kOperator = 2, kAdmin = 3 };

/// "none", "viewer", "operator", "admin".
const char* RoleName(Role role);
std::optional<Role> RoleFromName(std::string_view name);

enum class IdentitySource { kAnonymous, kToken, kCertificate };
/// "anonymous", "token", "certificate" (as written in audit records and logs).
const char* IdentitySourceName(IdentitySource source);

struct Identity {
  std::string name;  ///< token identity, certificate name, or "anonymous"
  Role role = Role::kNone;
  IdentitySource source = IdentitySource::kAnonymous;
};

/// The bearer tokens: SHA-256 of each token -> identity and role.
class TokenTable {
 public:
  /// Parses the tokens file format above; errors name `where` and the line ("tokens:3: ...").
  static Result<TokenTable> Parse(std::string_view text, std::string_view where);
  /// The identity of `bearer_token` (source kToken), or nullopt when it is not listed.
  /// Constant time in the token's content: every entry is compared.
  std::optional<Identity> Find(std::string_view bearer_token) const;
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    std::array<unsigned char, 32> sha256{};
    std::string identity;
    Role role = Role::kNone;
  };
  std::vector<Entry> entries_;
};

/// Reads and parses a tokens file. kIoError when it cannot be read, kFailedPrecondition when
/// group or others may read or write it, kInvalidArgument naming the line otherwise.
Result<TokenTable> LoadTokenFile(const std::string& path);

/// "Bearer <token>" (scheme case-insensitive) -> <token>; nullopt for any other form.
std::optional<std::string_view> BearerToken(std::string_view authorization_header);

/// What a method needs.
struct MethodRule {
  Role role = Role::kAdmin;    ///< the minimum role
  bool changes_state = false;  ///< writes an audit record (store: AppendAuditRecord)
};

/// Every ldst.v1.TrackerApi method by its short name ("ListTrackers") with its default rule.
const std::map<std::string, MethodRule, std::less<>>& DefaultMethodRules();

/// The web view's resources that are no rpc, checked as method-like rules of their own (the
/// policy holds them beside DefaultMethodRules(); "access.methods" may change their role too):
///   "Metrics"  GET /metrics, the Prometheus exposition (web/server.cpp): viewer
const std::map<std::string, MethodRule, std::less<>>& WebResourceRules();
/// The rule name of GET /metrics.
inline constexpr std::string_view kMetricsRule = "Metrics";

/// The access section of the gateway config.
struct AccessOptions {
  std::string tokens_file;                        ///< "" = no bearer tokens
  std::map<std::string, Role> certificate_roles;  ///< certificate name (SAN or CN) -> role
  std::optional<Role> anonymous_role;             ///< unset: the default described above
  std::map<std::string, Role> method_roles;       ///< overrides of DefaultMethodRules()
};

/// The result of Authorize: who called (for logs and audit records) and whether it may.
struct AccessDecision {
  Identity identity;
  /// Ok, kUnauthenticated (no or bad credentials) or kPermissionDenied (role too low, or an
  /// unknown method); the message names the method, the role needed and the identity.
  Status status;
};

class AccessPolicy {
 public:
  /// Loads the tokens file and applies the method overrides (InvalidArgument naming
  /// "access.methods.<name>" for a method that does not exist). `client_ca_configured`: whether
  /// client certificates are verified (it changes the default anonymous role).
  static Result<AccessPolicy> Create(const AccessOptions& options, bool client_ca_configured);

  /// The rule of `method`, or nullopt for a method the policy does not know.
  std::optional<MethodRule> Rule(std::string_view method) const;
  /// Ok when `identity` (nullopt = not authenticated) may call `method`; else kUnauthenticated
  /// (nullopt) or kPermissionDenied (role below the method's, or unknown method).
  Status Check(std::string_view method, const std::optional<Identity>& identity) const;
  /// Identifies the caller (order above) and checks it. `authorization`: the value of the
  /// "authorization" header when present; `certificate_names`: the verified client
  /// certificate's SANs and CN (empty without a verified certificate).
  AccessDecision Authorize(std::string_view method, std::optional<std::string_view> authorization,
                           const std::vector<std::string>& certificate_names) const;

  /// Whether any authentication is configured (tokens or client certificates).
  bool authentication_configured() const { return authentication_configured_; }
  Role anonymous_role() const { return anonymous_role_; }

 private:
  TokenTable tokens_;
  std::map<std::string, Role> certificate_roles_;
  std::map<std::string, MethodRule, std::less<>> rules_;
  Role anonymous_role_ = Role::kNone;
  bool authentication_configured_ = false;
};

}  // namespace ldst::gateway
