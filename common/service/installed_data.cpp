// LDST_DATA_FROM_BIN (bin/ -> share/ldst, from GNUInstallDirs) and LDST_SOURCE_TREE (the source
// tree of this build) come from common/service/CMakeLists.txt: only this file depends on them.
#include "service/installed_data.hpp"

#include <filesystem>
#include <system_error>

namespace ldst::service {

std::optional<std::string> InstalledDataDir() {
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return std::nullopt;
  const std::filesystem::path data = (exe.parent_path() / LDST_DATA_FROM_BIN).lexically_normal();
  if (!std::filesystem::is_directory(data, error)) return std::nullopt;
  return data.string();
}

std::string DataPath(const DataLocation& location) {
  if (std::optional<std::string> installed = InstalledDataDir()) {
    return (std::filesystem::path(*installed) / location.installed).string();
  }
  return (std::filesystem::path(LDST_SOURCE_TREE) / location.source).string();
}

}  // namespace ldst::service
