#pragma once
// Who calls the web view and what they may do: bearer tokens from a token file, three roles.
// Reads (the gRPC read methods, the live feed) need any role; the state-changing methods
// (CreateCalibrationRun, ActivateCalibration, CreateReferencePoint, DeleteReferencePoint) need
// operator or admin.

#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "base/result.hpp"

namespace ldst::gateway {

enum class Role { kViewer = 1, kOperator = 2, kAdmin = 3 };
const char* RoleName(Role role);
std::optional<Role> RoleFromName(std::string_view name);

struct Identity {
  std::string name;
  Role role = Role::kViewer;
};

class TokenTable {
 public:
  /// No tokens: every caller is Identity{"local", kOperator}.
  TokenTable() = default;
  /// Reads "TOKEN ROLE NAME" lines ('#' comments, blank lines skipped). InvalidArgument naming
  /// the file and line for a malformed line, an unknown role or a repeated token; kIoError when
  /// the file cannot be read.
  static Result<TokenTable> Load(const std::string& path);

  bool open() const { return tokens_.empty(); }
  /// The identity of an "Authorization" header value ("Bearer TOKEN"); nullopt = unknown or no
  /// token (when the table is not open).
  std::optional<Identity> Find(std::string_view authorization) const;

 private:
  std::map<std::string, Identity, std::less<>> tokens_;
};

/// Whether `role` may call the ldst.v1.TrackerApi method `method` ("CreateCalibrationRun").
bool MayCall(Role role, std::string_view method);

}  // namespace ldst::gateway
