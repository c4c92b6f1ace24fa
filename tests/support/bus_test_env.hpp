#pragma once
// Test support for the bus tests: loopback-only DDS and per-run unique topic names.

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <string>
#include <string_view>

#include "test_paths.hpp"

namespace ldst::bus::testing {

/// Points CYCLONEDDS_URI at the loopback-only configuration (test_paths::kBusLoopbackUri, set by
/// ldst_bus_test_env() in bus_test_env.cmake), overriding whatever the
/// environment had. Runs during static initialisation, i.e. before any test can create a
/// participant (Cyclone reads the variable when a domain is first created).
inline const bool kLoopbackConfigured = [] {
  ::setenv("CYCLONEDDS_URI", test_paths::kBusLoopbackUri, 1);
  return true;
}();

/// "ldst/test/<pid>/<n>/<base>": unique per process and call, so concurrent test runs (and
/// other components' tests on this host) never share a topic.
inline std::string UniqueTopic(std::string_view base) {
  static std::atomic<int> counter{0};
  return "ldst/test/" + std::to_string(::getpid()) + "/" + std::to_string(counter++) + "/" +
         std::string(base);
}

}  // namespace ldst::bus::testing
