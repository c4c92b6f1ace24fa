#include "service/process.hpp"

#include <malloc.h>
#include <pthread.h>

#include <cerrno>
#include <cstdlib>
#include <ctime>

#include "service/installed_data.hpp"

namespace ldst::service {

StopSignalsHeld::StopSignalsHeld() {
  sigemptyset(&signals_);
  sigaddset(&signals_, SIGINT);
  sigaddset(&signals_, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals_, nullptr);
}

StopSignalsHeld::~StopSignalsHeld() { Release(); }

void StopSignalsHeld::Release() {
  if (!held_) return;
  held_ = false;
  pthread_sigmask(SIG_UNBLOCK, &signals_, nullptr);
}

bool StopSignalsHeld::WaitForStop(std::chrono::milliseconds timeout) {
  const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  timespec wait{};
  wait.tv_sec = static_cast<time_t>(seconds.count());
  wait.tv_nsec = static_cast<long>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(timeout - seconds).count());
  if (!held_) {
    while (::nanosleep(&wait, &wait) != 0 && errno == EINTR) {
    }
    return false;
  }
  for (;;) {
    const int taken = ::sigtimedwait(&signals_, nullptr, &wait);
    if (taken == SIGINT || taken == SIGTERM) return true;
    if (taken < 0 && errno == EINTR) continue;  // another signal: wait again (bounded by it)
    return false;                               // EAGAIN: the timeout passed
  }
}

std::string DefaultCycloneDdsUri() { return "file://" + DataPath(kLoopbackDdsConfig); }

std::string UseLoopbackDdsUnlessConfigured() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri == nullptr || *uri == '\0') {
    ::setenv("CYCLONEDDS_URI", DefaultCycloneDdsUri().c_str(), 1);
    uri = std::getenv("CYCLONEDDS_URI");
  }
  return uri;
}

void TuneAllocatorForStreams() {
  constexpr int kMmapThresholdBytes = 64 << 20;
  constexpr int kTrimThresholdBytes = 128 << 20;
  mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes);
}

std::string PrepareServiceProcess() {
  TuneAllocatorForStreams();
  return UseLoopbackDdsUnlessConfigured();
}

}  // namespace ldst::service
