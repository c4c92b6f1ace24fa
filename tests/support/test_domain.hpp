#pragma once
// The one home for a test's DDS domain id: a random id in [1, 200] that no other process on this
// host holds, so concurrent tests (ctest -j), benchmarks and deploy/run-network.sh never share a
// domain (and never receive each other's samples).
//
// Each id is claimed with flock(2) on "$TMPDIR/ldst-dds-domain-<id>.lock" (the lock files
// deploy/run-network.sh takes too). The lock's descriptor is kept open on purpose: the claim lasts
// as long as this process and ends with it, whatever way it exits. Every call claims a new id, so
// tests that want one domain per test case may call it once per case.

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>

#include <sys/file.h>

namespace ldst::bus::testing {

inline constexpr int kFirstTestDomain = 1;
inline constexpr int kLastTestDomain = 200;

/// A DDS domain id in [kFirstTestDomain, kLastTestDomain] claimed for this process; throws
/// std::runtime_error when every id is held (never in a test run: ids are plenty).
inline int ClaimTestDomain() {
  static std::mt19937 engine{std::random_device{}() ^ static_cast<unsigned>(::getpid())};
  std::uniform_int_distribution<int> pick(kFirstTestDomain, kLastTestDomain);
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir = tmp != nullptr && *tmp != '\0' ? tmp : "/tmp";
  for (int attempt = 0; attempt < 4 * kLastTestDomain; ++attempt) {
    const int candidate = pick(engine);
    const std::string path = dir + "/ldst-dds-domain-" + std::to_string(candidate) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return candidate;  // fd stays open: the claim
    ::close(fd);
  }
  throw std::runtime_error("no free DDS domain id in [1, 200] (every lock file in " + dir +
                           " is held)");
}

}  // namespace ldst::bus::testing
