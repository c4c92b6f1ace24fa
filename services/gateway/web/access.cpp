#include "gateway/web/access.hpp"

#include <array>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace ldst::gateway {

const char* RoleName(Role role) {
  switch (role) {
    case Role::kViewer:
      return "viewer";
    case Role::kOperator:
      return "operator";
    case Role::kAdmin:
      return "admin";
  }
  return "viewer";
}

std::optional<Role> RoleFromName(std::string_view name) {
  for (Role r : {Role::kViewer, Role::kOperator, Role::kAdmin})
    if (name == RoleName(r)) return r;
  return std::nullopt;
}

Result<TokenTable> TokenTable::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status{StatusCode::kIoError, "tokens_file: cannot read " + path};
  TokenTable table;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const std::size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string token, role, name, extra;
    if (!(words >> token)) continue;
    const auto where = [&] { return fmt::format("{}:{}", path, number); };
    if (!(words >> role >> name) || (words >> extra))
      return InvalidArgument(where() + ": expected \"TOKEN ROLE NAME\"");
    const std::optional<Role> r = RoleFromName(role);
    if (!r)
      return InvalidArgument(where() + ": role must be viewer, operator or admin, got \"" + role +
                             "\"");
    if (!table.tokens_.emplace(token, Identity{name, *r}).second)
      return InvalidArgument(where() + ": token repeated");
  }
  if (table.tokens_.empty()) return InvalidArgument("tokens_file: " + path + " holds no token");
  return table;
}

std::optional<Identity> TokenTable::Find(std::string_view authorization) const {
  if (open()) return Identity{"local", Role::kOperator};
  constexpr std::string_view kBearer = "Bearer ";
  if (authorization.substr(0, kBearer.size()) != kBearer) return std::nullopt;
  auto it = tokens_.find(authorization.substr(kBearer.size()));
  if (it == tokens_.end()) return std::nullopt;
  return it->second;
}

bool MayCall(Role role, std::string_view method) {
  static constexpr std::array<std::string_view, 4> kChanging = {
      "CreateCalibrationRun", "ActivateCalibration", "CreateReferencePoint",
      "DeleteReferencePoint"};
  for (std::string_view m : kChanging)
    if (m == method) return role >= Role::kOperator;
  return true;
}

}  // namespace ldst::gateway
