#pragma once
// ldst-probe's work: read the ldst/ProcessStatus heartbeats on the bus (QoS kStatus:
// transient-local, so a probe started late still gets each live process's last report) and say
// whether the process asked for is alive. Used by container healthchecks, the three-host test
// and operators ("is the tracker on mast 3 on the bus?").

#include <chrono>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "base/result.hpp"

namespace ldst::probe {

struct ProbeOptions {
  int domain = 0;                           ///< DDS domain id [0, service::kMaxDomainId]
  std::string process_id;                   ///< match this process_id exactly ("" = any)
  std::string kind;                         ///< match this process_kind ("" = any)
  std::string tracker;                      ///< match this tracker_id ("" = any)
  std::chrono::milliseconds timeout{5000};  ///< how long to wait for a matching heartbeat
  bool list = false;                        ///< print every process seen during the whole timeout
};

/// One process's last heartbeat as the probe received it.
struct ProcessSeen {
  std::string process_id, process_kind, tracker_id;
  int32_t state = 0;        ///< ProcessStatus.state: 0 running, 1 degraded, 2 stopping
  int64_t stamp_ns = 0;     ///< ProcessStatus.stamp_ns (the sender's clock), UTC ns
  int64_t source_ns = 0;    ///< DDS source timestamp (the sender's clock), UTC ns
  int64_t received_ns = 0;  ///< reception time on this host's clock, UTC ns
  bool alive = false;       ///< the instance is ALIVE (its writer's liveliness holds)
};

/// Ok when `options` is usable; InvalidArgument naming the option otherwise.
Status ValidateProbeOptions(const ProbeOptions& options);

/// Joins the domain (site from LDST_SITE, like every service), collects heartbeats until one
/// matches and is alive and running or degraded (or, with options.list, until the timeout) and
/// returns every matching process seen. kUnavailable when none matched before the timeout.
Result<std::vector<ProcessSeen>> Probe(const ProbeOptions& options);

/// One line per process: id, kind, tracker, state, and received - source timestamp in ms (the
/// sender's clock offset plus the one-way latency, as seen by this host).
void PrintProcesses(const std::vector<ProcessSeen>& seen, std::ostream& out);

}  // namespace ldst::probe
