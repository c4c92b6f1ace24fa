#pragma once
// /etc/ldst/host.env: the host's deployment settings (CYCLONEDDS_URI, LDST_DOMAIN, LDST_SITE,
// LDST_INTERFACE, LDST_ADDRESS, LDST_CENTRAL, ...) that every ldst-* unit gets through
// EnvironmentFile=. A tool run by hand on an installed host (ldst-probe) reads the same file, so
// it joins the same network as the units without the operator exporting anything.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "base/result.hpp"

namespace ldst::service {

/// Where the package installs it (a conffile: cmake/LdstInstall.cmake, LDST_INSTALL_CONFDIR).
inline constexpr const char* kHostEnvPath = "/etc/ldst/host.env";

using EnvironmentAssignments = std::vector<std::pair<std::string, std::string>>;

/// The assignments of an environment file in systemd's EnvironmentFile= syntax as host.env uses
/// it: one KEY=VALUE a line (KEY: letters, digits, '_', not starting with a digit; spaces around
/// KEY and VALUE dropped; a VALUE in "..." or '...' loses the quotes), blank lines and lines
/// starting with # or ; skipped. InvalidArgument naming `source`:line for any other line.
Result<EnvironmentAssignments> ParseEnvironmentFile(std::string_view text, std::string_view source);

/// What LoadHostEnvironment did.
struct HostEnvironment {
  bool found = false;             ///< the file exists (an installed host)
  std::vector<std::string> set;   ///< variables it set (they were not in the environment)
  std::vector<std::string> kept;  ///< variables it also names, left as the environment had them
};

/// Sets every variable of the file at `path` that is not already in the process's environment
/// (the environment wins; a variable set to "" counts as set). A missing file is not an error
/// (found = false, nothing set); an unreadable or malformed one is (naming the path and line).
Result<HostEnvironment> LoadHostEnvironment(const std::string& path);

}  // namespace ldst::service
