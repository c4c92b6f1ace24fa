#pragma once
// The parts of the gateway the web view uses (server.hpp, sources.hpp, metrics_source.hpp).

#include <cstdint>

#include "gateway/call.hpp"
#include "gateway/gateway.hpp"
#include "gateway/store.hpp"
#include "gateway/tracker_directory.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"

namespace ldst::gateway {

struct WebParts {
  /// The gateway's access policy (policy()), and the audit record of a state-changing call the
  /// web view refuses before it reaches the gRPC handler.
  const CallGate* gate;
  TrackerDirectory* trackers;  ///< poses, trackers and processes (/metrics)
  Store* store;
  service::Counters* counters;
  service::Logger* logger;
  const TlsOptions* tls;             ///< HTTPS from the gateway's tls files when set
  std::int64_t activate_timeout_ms;  ///< ActivateCalibration's wait, for the forwarded deadline
};

}  // namespace ldst::gateway
