#pragma once
// What GET /metrics says (web/server.cpp serves it; web/metrics_source.hpp takes the snapshot
// from the running gateway): a snapshot of the gateway's numbers in, Prometheus metric families
// (web/prometheus_text.hpp) out. Pure: no sockets, no clocks, no locks.
//
// Families (services/gateway/README.md "The web view", deploy/README.md "Monitoring" list them for
// users):
//   every process on the bus, from its latest ProcessStatus (labels kind, process_id, tracker):
//     ldst_process_state{state}                    gauge, 1 for the state it reports, 0 for the
//                                                  others (running, degraded, stopping; a
//                                                  number outside them: state="unknown")
//     ldst_process_heartbeat_timestamp_seconds     gauge, when the gateway received it (its clock)
//     ldst_process_<counter>_total{scope}          counter, one family per counter name: scope
//                                                  "process" = the process's total (tracker = its
//                                                  ProcessStatus.tracker_id), "tracker" = a
//                                                  "<tracker>/<counter>" breakdown (tracker =
//                                                  that tracker)
//   the gateway itself:
//     ldst_gateway_<counter>_total                 counter, each of its service::Counters
//                                                  (positions_stored, position_gaps,
//                                                  access_denied, web_access_denied, ...);
//                                                  those GatewayCounterHelp names (metrics.cpp)
//                                                  are 0 until they first count
//     ldst_gateway_tracker_last_seen_timestamp_seconds{tracker}  gauge
//     ldst_gateway_stored_positions{tracker}       gauge, positions held in the store
//     ldst_gateway_position_gap_records{tracker}   gauge, gap records in the store
//     ldst_gateway_store_queue_rows / _capacity_rows  gauge, positions waiting for the writer
//     ldst_gateway_web_feed_clients / _max         gauge, open live feeds and the bound
//     ldst_gateway_store_batch_duration_seconds    histogram, one position batch's transaction
//     ldst_metrics_series_skipped                  gauge, series left out of this page because
//                                                  their name, made a metric name (MetricNamePart),
//                                                  collided with another's
// Counter names become metric-name parts by MetricNamePart; a name that already ends in
// "_total" is not suffixed twice.

#include <cstdint>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "gateway/latency_histogram.hpp"
#include "gateway/process_report.hpp"
#include "gateway/web/prometheus_text.hpp"

namespace ldst::gateway {

struct TrackerMetrics {
  std::string tracker_id;
  std::int64_t last_seen_ns = 0;       ///< UTC ns; 0 = never
  std::uint64_t stored_positions = 0;  ///< Store::StoredPositions
  std::uint64_t gap_records = 0;       ///< Store::Gaps
};

struct GatewayMetricsSnapshot {
  std::vector<ProcessReport> processes;                                 ///< ordered by process_id
  std::vector<std::pair<std::string, std::uint64_t>> gateway_counters;  ///< Counters::Snapshot
  std::vector<TrackerMetrics> trackers;
  LatencySnapshot store_batch_latency;
  std::uint64_t store_queue_rows = 0;
  std::uint64_t store_queue_capacity_rows = 0;
  std::uint64_t feed_clients = 0;
  std::uint64_t feed_clients_max = 0;
};

std::vector<MetricFamily> GatewayMetricFamilies(const GatewayMetricsSnapshot& snapshot);
/// WritePrometheusText(GatewayMetricFamilies(snapshot)).
Result<std::string> GatewayMetricsText(const GatewayMetricsSnapshot& snapshot);

}  // namespace ldst::gateway
