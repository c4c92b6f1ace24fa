#pragma once
// The latest ProcessStatus heartbeat the gateway received from one process (TrackerDirectory keeps
// one per process_id; /metrics exposes them, web/metrics.hpp).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace ldst::gateway {

struct ProcessReport {
  std::string process_id;        ///< ProcessStatus.process_id (a new run of a process: a new id)
  std::string process_kind;      ///< "sensor-ingest" | "positioning" | "calibration" | "gateway"
  std::string tracker_id;        ///< "" when the process is not tracker-specific
  std::int32_t state = 0;        ///< service::ProcessState: 0 running, 1 degraded, 2 stopping
  std::int64_t stamp_ns = 0;     ///< ProcessStatus.stamp_ns (the sender's clock), UTC ns
  std::int64_t received_ns = 0;  ///< when the gateway took it (its own clock), UTC ns
  /// ProcessStatus.counters as sent: monotonic within the process's run; names are plain
  /// ("observations_in") or per tracker ("tracker-1/observations_in").
  std::vector<std::pair<std::string, std::uint64_t>> counters;
};

}  // namespace ldst::gateway
