#include "gateway/web/metrics_source.hpp"

namespace ldst::gateway {

GatewayMetricsSnapshot TakeMetricsSnapshot(const WebParts& parts, std::size_t feed_clients,
                                           std::size_t feed_clients_max) {
  GatewayMetricsSnapshot s;
  s.processes = parts.trackers->Processes();
  s.gateway_counters = parts.counters->Snapshot();
  const Store& store = *parts.store;
  for (const auto& [id, info] : parts.trackers->Trackers())
    s.trackers.push_back({id, info.last_seen_ns, store.StoredPositions(id), store.Gaps(id)});
  s.store_batch_latency = store.batch_latency();
  s.store_queue_rows = store.queued();
  s.store_queue_capacity_rows = static_cast<std::uint64_t>(store.queue_capacity());
  s.feed_clients = feed_clients;
  s.feed_clients_max = feed_clients_max;
  return s;
}

}  // namespace ldst::gateway
