#include "gateway/web/metrics_source.hpp"

#include "gateway/core.hpp"

namespace ldst::gateway {

GatewayMetricsSnapshot TakeMetricsSnapshot(Core& core, std::size_t feed_clients,
                                           std::size_t feed_clients_max) {
  GatewayMetricsSnapshot s;
  s.processes = core.Processes();
  s.gateway_counters = core.counters().Snapshot();
  Store& store = core.store();
  for (const auto& [id, info] : core.Trackers())
    s.trackers.push_back({id, info.last_seen_ns, store.StoredPositions(id), store.Gaps(id)});
  s.store_batch_latency = store.batch_latency();
  s.store_queue_rows = store.queued();
  s.store_queue_capacity_rows = static_cast<std::uint64_t>(store.queue_capacity());
  s.feed_clients = feed_clients;
  s.feed_clients_max = feed_clients_max;
  return s;
}

}  // namespace ldst::gateway
