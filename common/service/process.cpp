#include "service/process.hpp"

#include <malloc.h>
#include <pthread.h>

#include <cstdlib>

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
