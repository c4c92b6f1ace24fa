#include "bus/security_plugins.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <mutex>

#include <dds/dds.h>

namespace ldst::bus {

std::string DdsSecurityPluginDir() {
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&dds_create_participant), &info) == 0 ||
      info.dli_fname == nullptr) {
    return "";
  }
  const std::string library = info.dli_fname;
  const std::size_t slash = library.rfind('/');
  if (slash == std::string::npos) return "";
  const std::string folder = library.substr(0, slash);
  for (const std::string& candidate : {folder + "/libddsc0debian", folder}) {
    if (::access((candidate + "/libdds_security_auth.so").c_str(), R_OK) == 0) return candidate;
  }
  return "";
}

void SetDdsSecurityPluginDirUnlessSet() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* value = std::getenv("LDST_DDS_PLUGINS");
    if (value != nullptr && *value != '\0') return;
    const std::string dir = DdsSecurityPluginDir();
    if (!dir.empty()) ::setenv("LDST_DDS_PLUGINS", dir.c_str(), 1);
  });
}

}  // namespace ldst::bus
