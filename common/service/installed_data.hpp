#pragma once
// Where a program finds the project's data files (the loopback Cyclone DDS config, the gateway's
// web page): the one home of that question.
//   - An installed program (<prefix>/bin/<program>, any prefix: /usr for the Debian package)
//     reads them from <prefix>/share/ldst (cmake/LdstInstall.cmake lays them out there). It is
//     "installed" when that folder exists beside its own bin/ (found through /proc/self/exe).
//   - A program run from its build tree has no such folder and reads them from the source tree it
//     was built from (the tests and deploy/ scripts rely on this).

#include <optional>
#include <string>
#include <string_view>

namespace ldst::service {

/// One data file or folder: its path under <prefix>/share/ldst and under the source tree.
struct DataLocation {
  std::string_view installed;
  std::string_view source;
};

/// deploy/cyclonedds/loopback.xml: the loopback-only DDS configuration.
inline constexpr DataLocation kLoopbackDdsConfig{"cyclonedds/loopback.xml",
                                                 "deploy/cyclonedds/loopback.xml"};
/// services/gateway/web/page: the gateway's web page (index.html, app.js, style.css).
inline constexpr DataLocation kWebPage{"web", "services/gateway/web/page"};

/// <prefix>/share/ldst when this program is installed (the folder exists), else nullopt.
std::optional<std::string> InstalledDataDir();

/// The absolute path of `location` for this program: the installed copy when it is installed,
/// else the source tree's. Whether the file exists is the caller's check.
std::string DataPath(const DataLocation& location);

}  // namespace ldst::service
