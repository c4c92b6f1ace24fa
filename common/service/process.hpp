#pragma once
// Process start-up shared by the DDS services (ldst-ingest, -positioning, -calibration,
// -gateway): stop signals held back until the service can take them, the loopback-only DDS
// configuration when none is given, and allocator settings for sustained sample streams.

#include <chrono>
#include <csignal>
#include <string>

namespace ldst::service {

/// Holds SIGINT/SIGTERM pending from construction (DDS threads created meanwhile inherit the
/// mask) until Release(), so a stop during start-up reaches the service's ShutdownSignal once it
/// is installed: a clean stop too. The destructor releases.
class StopSignalsHeld {
 public:
  StopSignalsHeld();
  ~StopSignalsHeld();
  StopSignalsHeld(const StopSignalsHeld&) = delete;
  StopSignalsHeld& operator=(const StopSignalsHeld&) = delete;
  void Release();
  /// While held: waits up to `timeout` for SIGINT/SIGTERM and takes it (true: a stop was
  /// asked for; the signal is consumed). Released: sleeps `timeout`, returns false.
  bool WaitForStop(std::chrono::milliseconds timeout);

 private:
  sigset_t signals_{};
  bool held_ = true;
};

/// The loopback-only DDS configuration as a CYCLONEDDS_URI: file://<prefix>/share/ldst/cyclonedds/
/// loopback.xml for an installed program, the source tree's deploy/cyclonedds/loopback.xml for
/// one run from its build tree (service/installed_data.hpp).
std::string DefaultCycloneDdsUri();

/// Network safety: DDS never picks interfaces by itself. When CYCLONEDDS_URI is unset or empty,
/// it becomes DefaultCycloneDdsUri(). Returns the URI in effect.
std::string UseLoopbackDdsUnlessConfigured();

/// glibc malloc settings for processes that pass 10^4..10^5 samples/s through Cyclone: a fixed
/// mmap threshold (64 MiB) and trim threshold (128 MiB) stop the per-packet mmap/munmap and
/// heap-trim churn of Cyclone's receive and serialization buffers. Measured with bus_bench at
/// 50 000 obs/s: ldst-positioning CPU 7.4-8.4 -> 5.4-5.7 us/observation, p99 latency 7-72 ms ->
/// 2-6 ms. Cost: up to 128 MiB of freed heap is kept instead of returned to the system.
void TuneAllocatorForStreams();

/// Both of the above, for a service's main() before its first DDS entity; returns the DDS URI.
std::string PrepareServiceProcess();

}  // namespace ldst::service
