#include "gateway/web/metrics.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <set>

#include <fmt/format.h>

namespace ldst::gateway {
namespace {

constexpr const char* kStates[] = {"running", "degraded", "stopping"};  // ProcessState order

/// HELP of the gateway's own counters that alerts and dashboards use; others get a generic one.
const std::map<std::string, std::string, std::less<>>& GatewayCounterHelp() {
  static const std::map<std::string, std::string, std::less<>> help = {
      {"positions_received", "Target positions the gateway received on the bus."},
      {"positions_rejected", "Target positions refused by the gateway's checks."},
      {"positions_stored", "Target positions committed to the gateway's store."},
      {"positions_duplicate", "Target positions ignored by the store as already stored."},
      {"positions_store_dropped", "Target positions dropped because the store queue was full."},
      {"positions_store_failed", "Target positions whose store batch failed."},
      {"position_gaps", "Gap records written: positions published but never stored."},
      {"access_denied", "gRPC calls refused: role too low (PERMISSION_DENIED)."},
      {"access_unauthenticated", "gRPC calls refused: no or unknown credentials."},
      {"web_access_denied", "Web view requests refused: role too low (403)."},
      {"web_access_unauthenticated", "Web view requests refused: no or unknown token (401)."},
      {"store_write_failed", "Store writes of API calls that failed."},
  };
  return help;
}

/// Families under construction by name, in first-use order; a series whose family and labels
/// are already there is skipped (and counted).
class Families {
 public:
  MetricFamily* Get(const std::string& name, MetricType type, const std::string& help) {
    auto [it, fresh] = index_.try_emplace(name, families_.size());
    if (fresh) families_.push_back({name, help, type, {}, {}});
    return &families_[it->second];
  }
  void Add(MetricFamily* f, MetricLabels labels, double value) {
    if (!series_[f->name].insert(Key(labels)).second) {
      ++skipped_;
      return;
    }
    f->samples.push_back({std::move(labels), value});
  }
  std::vector<MetricFamily> Take() && {
    MetricFamily* s =
        Get("ldst_metrics_series_skipped", MetricType::kGauge,
            "Series left out of this page: their counter name, made a metric name, collided "
            "with another's.");
    s->samples.push_back({{}, static_cast<double>(skipped_)});
    return {std::make_move_iterator(families_.begin()), std::make_move_iterator(families_.end())};
  }

 private:
  static std::string Key(const MetricLabels& labels) {
    std::string out;
    for (const auto& [k, v] : labels) out += k + '=' + EscapeLabelValue(v) + '\n';
    return out;
  }
  std::deque<MetricFamily> families_;  // a deque: Get's pointers stay valid
  std::map<std::string, std::size_t> index_;
  std::map<std::string, std::set<std::string>> series_;
  std::uint64_t skipped_ = 0;
};

/// "tracker-1/observations_in" -> {"tracker-1", "observations_in"}; a plain name -> {"", name}.
std::pair<std::string, std::string> SplitCounterName(const std::string& name) {
  const std::size_t slash = name.find('/');
  if (slash == std::string::npos) return {"", name};
  return {name.substr(0, slash), name.substr(slash + 1)};
}

/// "<prefix><name>_total" (no second "_total").
std::string CounterFamilyName(std::string_view prefix, const std::string& counter) {
  std::string part = MetricNamePart(counter);
  constexpr std::string_view kTotal = "_total";
  if (part.size() > kTotal.size() &&
      part.compare(part.size() - kTotal.size(), kTotal.size(), kTotal) == 0)
    part.resize(part.size() - kTotal.size());
  return std::string(prefix) + part + "_total";
}

double Seconds(std::int64_t ns) { return static_cast<double>(ns) / 1e9; }

void AddProcesses(const std::vector<ProcessReport>& processes, Families* out) {
  MetricFamily* state =
      out->Get("ldst_process_state", MetricType::kGauge,
               "State of each process from its latest ProcessStatus: 1 for the state it reports.");
  MetricFamily* heartbeat =
      out->Get("ldst_process_heartbeat_timestamp_seconds", MetricType::kGauge,
               "When the gateway received the process's latest ProcessStatus (gateway clock, "
               "Unix seconds).");
  for (const ProcessReport& p : processes) {
    const MetricLabels id = {
        {"kind", p.process_kind}, {"process_id", p.process_id}, {"tracker", p.tracker_id}};
    const bool known = p.state >= 0 && p.state < 3;
    for (int s = 0; s < 3; ++s) {
      MetricLabels labels = id;
      labels.emplace_back("state", kStates[s]);
      out->Add(state, std::move(labels), known && p.state == s ? 1.0 : 0.0);
    }
    if (!known) {
      MetricLabels labels = id;
      labels.emplace_back("state", "unknown");
      out->Add(state, std::move(labels), 1.0);
    }
    out->Add(heartbeat, id, Seconds(p.received_ns));
    for (const auto& [raw, value] : p.counters) {
      const auto [tracker, name] = SplitCounterName(raw);
      MetricFamily* f = out->Get(
          CounterFamilyName("ldst_process_", name), MetricType::kCounter,
          fmt::format("ProcessStatus counter \"{}\" of the processes on the bus (per process run).",
                      name));
      out->Add(f,
               {{"kind", p.process_kind},
                {"process_id", p.process_id},
                {"tracker", tracker.empty() ? p.tracker_id : tracker},
                {"scope", tracker.empty() ? "process" : "tracker"}},
               static_cast<double>(value));
    }
  }
}

void AddGateway(const GatewayMetricsSnapshot& s, Families* out) {
  // The counters alerts use are on the page from the start: one not counted yet is 0 (a
  // service::Counters entry appears at its first increment).
  std::vector<std::pair<std::string, std::uint64_t>> counters = s.gateway_counters;
  for (const auto& entry : GatewayCounterHelp()) {
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one in a lambda.
    const std::string& name = entry.first;
    const bool present = std::any_of(counters.begin(), counters.end(),
                                     [&name](const auto& c) { return c.first == name; });
    if (!present) counters.emplace_back(name, 0);
  }
  std::sort(counters.begin(), counters.end());
  for (const auto& [raw, value] : counters) {
    const auto [tracker, name] = SplitCounterName(raw);
    auto help = GatewayCounterHelp().find(name);
    MetricFamily* f =
        out->Get(CounterFamilyName("ldst_gateway_", name), MetricType::kCounter,
                 help != GatewayCounterHelp().end()
                     ? help->second
                     : fmt::format("Gateway counter \"{}\" (per gateway run).", name));
    out->Add(f, tracker.empty() ? MetricLabels{} : MetricLabels{{"tracker", tracker}},
             static_cast<double>(value));
  }
  MetricFamily* seen =
      out->Get("ldst_gateway_tracker_last_seen_timestamp_seconds", MetricType::kGauge,
               "When the gateway last heard of the tracker (observation, position, status or "
               "calibration; Unix seconds).");
  MetricFamily* stored = out->Get("ldst_gateway_stored_positions", MetricType::kGauge,
                                  "Target positions of the tracker held in the store.");
  MetricFamily* gaps = out->Get("ldst_gateway_position_gap_records", MetricType::kGauge,
                                "Gap records of the tracker held in the store.");
  for (const TrackerMetrics& t : s.trackers) {
    if (t.last_seen_ns > 0) out->Add(seen, {{"tracker", t.tracker_id}}, Seconds(t.last_seen_ns));
    out->Add(stored, {{"tracker", t.tracker_id}}, static_cast<double>(t.stored_positions));
    out->Add(gaps, {{"tracker", t.tracker_id}}, static_cast<double>(t.gap_records));
  }
  auto gauge = [out](const char* name, const char* help, std::uint64_t value) {
    out->Add(out->Get(name, MetricType::kGauge, help), {}, static_cast<double>(value));
  };
  gauge("ldst_gateway_store_queue_rows", "Target positions queued for the store's writer.",
        s.store_queue_rows);
  gauge("ldst_gateway_store_queue_capacity_rows",
        "Queued positions beyond which the store drops (store.queue_max_rows).",
        s.store_queue_capacity_rows);
  gauge("ldst_gateway_web_feed_clients", "Live feeds open on the web view.", s.feed_clients);
  gauge("ldst_gateway_web_feed_clients_max", "Live feeds the web view admits (http.max_clients).",
        s.feed_clients_max);
  MetricFamily* latency =
      out->Get("ldst_gateway_store_batch_duration_seconds", MetricType::kHistogram,
               "Duration of one target-position batch's store transaction.");
  const LatencySnapshot& l = s.store_batch_latency;
  latency->histograms.push_back(
      {{},
       l.bounds_s,
       l.counts.empty() ? std::vector<std::uint64_t>(l.bounds_s.size() + 1) : l.counts,
       l.sum_s});
}

}  // namespace

std::vector<MetricFamily> GatewayMetricFamilies(const GatewayMetricsSnapshot& snapshot) {
  Families out;
  AddProcesses(snapshot.processes, &out);
  AddGateway(snapshot, &out);
  return std::move(out).Take();
}

Result<std::string> GatewayMetricsText(const GatewayMetricsSnapshot& snapshot) {
  return WritePrometheusText(GatewayMetricFamilies(snapshot));
}

}  // namespace ldst::gateway
