#pragma once
// The snapshot GET /metrics turns into text (web/metrics.hpp), taken from the running gateway:
// the processes' latest ProcessStatus, the gateway's counters, its trackers and store.

#include <cstddef>

#include "gateway/web/metrics.hpp"
#include "gateway/web/parts.hpp"

namespace ldst::gateway {

/// `feed_clients` / `feed_clients_max`: the web view's open live feeds and their bound.
GatewayMetricsSnapshot TakeMetricsSnapshot(const WebParts& parts, std::size_t feed_clients,
                                           std::size_t feed_clients_max);

}  // namespace ldst::gateway
