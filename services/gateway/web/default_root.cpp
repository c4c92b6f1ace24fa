// The installed page's folder, from CMake (services/gateway/CMakeLists.txt): one file depends on
// the install prefix, not every file that includes the options.
#include "gateway/web/options.hpp"

namespace ldst::gateway {

const char* DefaultWebRoot() { return LDST_WEB_DEFAULT_ROOT; }

}  // namespace ldst::gateway
