// GCC 12 reports std::regex's std::function members as -Wmaybe-uninitialized at -O1 with the
// sanitizers (a false positive inside libstdc++, -Werror in deploy/test.sh's build-asan): off for
// this file, whose grammar check is a regex.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// GET /metrics' text (gateway/web/prometheus_text.hpp, gateway/web/metrics.hpp): the
// exposition format 0.0.4 byte for byte on small cases (HELP/TYPE lines, escaping, histogram
// buckets), the writer's refusals (a counter not named _total, a gauge named _total, bad
// names, duplicate series), and the gateway's families from a snapshot: counters typed counter,
// states as gauges, labels kind/process_id/tracker/scope, names made metric names.
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "gateway/web/metrics.hpp"
#include "gateway/web/prometheus_text.hpp"

namespace ldst::gateway {
namespace {

TEST(PrometheusText, CounterAndGaugeWithEscapedLabelsAndHelp) {
  std::vector<MetricFamily> families = {
      {"ldst_x_total",
       "Things \\ done\nsecond line",
       MetricType::kCounter,
       {{{{"id", "a\"b\\c\nd"}}, 3}, {{}, 0}},
       {}},
      {"ldst_depth_rows", "Depth.", MetricType::kGauge, {{{{"q", "in"}}, 0.25}}, {}},
  };
  Result<std::string> text = WritePrometheusText(families);
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  EXPECT_EQ(*text,
            "# HELP ldst_x_total Things \\\\ done\\nsecond line\n"
            "# TYPE ldst_x_total counter\n"
            "ldst_x_total{id=\"a\\\"b\\\\c\\nd\"} 3\n"
            "ldst_x_total 0\n"
            "# HELP ldst_depth_rows Depth.\n"
            "# TYPE ldst_depth_rows gauge\n"
            "ldst_depth_rows{q=\"in\"} 0.25\n");
}

TEST(PrometheusText, HistogramBucketsAreCumulativeWithInf) {
  MetricFamily h{"ldst_store_seconds", "Latency.", MetricType::kHistogram, {}, {}};
  h.histograms.push_back({{{"db", "main"}}, {0.001, 0.01}, {2, 0, 1}, 0.5});
  Result<std::string> text = WritePrometheusText({h});
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  EXPECT_EQ(*text,
            "# HELP ldst_store_seconds Latency.\n"
            "# TYPE ldst_store_seconds histogram\n"
            "ldst_store_seconds_bucket{db=\"main\",le=\"0.001\"} 2\n"
            "ldst_store_seconds_bucket{db=\"main\",le=\"0.01\"} 2\n"
            "ldst_store_seconds_bucket{db=\"main\",le=\"+Inf\"} 3\n"
            "ldst_store_seconds_sum{db=\"main\"} 0.5\n"
            "ldst_store_seconds_count{db=\"main\"} 3\n");
}

TEST(PrometheusText, ValuesAndNames) {
  EXPECT_EQ(FormatMetricValue(42), "42");
  EXPECT_EQ(FormatMetricValue(-3), "-3");
  EXPECT_EQ(FormatMetricValue(0.1), "0.1");
  EXPECT_EQ(FormatMetricValue(0.0025), "0.0025");
  EXPECT_EQ(FormatMetricValue(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(FormatMetricValue(1.0 / 0.0), "+Inf");
  EXPECT_EQ(FormatMetricValue(-1.0 / 0.0), "-Inf");
  EXPECT_EQ(FormatMetricValue(0.0 / 0.0), "NaN");
  EXPECT_EQ(FormatMetricValue(1e300), "1e+300");
  EXPECT_EQ(MetricNamePart("tracker-1.obs in"), "tracker_1_obs_in");
  EXPECT_EQ(MetricNamePart(""), "_");
}

TEST(PrometheusText, RefusesWhatPrometheusWouldMisread) {
  auto refused = [](MetricFamily f, const std::string& says) {
    Result<std::string> text = WritePrometheusText({std::move(f)});
    ASSERT_FALSE(text.ok()) << says;
    EXPECT_EQ(text.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(text.status().message().find(says), std::string::npos) << text.status().message();
  };
  refused({"ldst_things", "h", MetricType::kCounter, {{{}, 1}}, {}}, "ends in _total");
  refused({"ldst_depth_total", "h", MetricType::kGauge, {{{}, 1}}, {}}, "only a counter");
  refused({"ldst-bad", "h", MetricType::kGauge, {}, {}}, "invalid metric name");
  refused({"ldst_g", "h", MetricType::kGauge, {{{{"bad-label", "v"}}, 1}}, {}},
          "invalid label name");
  refused({"ldst_g", "h", MetricType::kGauge, {{{{"__name", "v"}}, 1}}, {}}, "invalid label");
  refused({"ldst_g", "h", MetricType::kGauge, {{{{"a", "1"}}, 1}, {{{"a", "1"}}, 2}}, {}},
          "appears twice");
  refused({"ldst_c_total", "h", MetricType::kCounter, {{{}, -1}}, {}}, "not >= 0");
  MetricFamily h{"ldst_h_seconds", "h", MetricType::kHistogram, {}, {}};
  h.histograms.push_back({{}, {0.1, 0.05}, {0, 0, 0}, 0});
  refused(h, "do not rise");
  h.histograms[0] = {{{"le", "1"}}, {0.1}, {0, 0}, 0};
  refused(h, "\"le\"");
  MetricFamily g{"ldst_g", "h", MetricType::kGauge, {}, {}};
  Result<std::string> twice = WritePrometheusText({g, g});
  EXPECT_FALSE(twice.ok());
}

GatewayMetricsSnapshot Snapshot() {
  GatewayMetricsSnapshot s;
  ProcessReport ingest{"sensor-ingest@host/1",
                       "sensor-ingest",
                       "",
                       0,
                       1,
                       2'000'000'000,
                       {{"observations_in", 10},
                        {"tracker-1/observations_in", 6},
                        {"tracker-2/observations_in", 4},
                        {"bad-name.x", 1},
                        {"bad_name_x", 2},  // collides with the one above once made a name
                        {"frames_total", 5}}};
  ProcessReport calibration{
      "calibration@host/\"7\"", "calibration", "tracker-1", 1, 1, 3'500'000'000, {{"fits_run", 2}}};
  s.processes = {calibration, ingest};
  s.gateway_counters = {{"positions_stored", 100}, {"position_gaps", 1}, {"web_access_denied", 2}};
  s.trackers = {{"tracker-1", 4'000'000'000, 90, 1}};
  s.store_batch_latency = {{0.001, 0.01}, {3, 1, 0}, 0.006};
  s.store_queue_rows = 7;
  s.store_queue_capacity_rows = 200000;
  s.feed_clients = 1;
  s.feed_clients_max = 8;
  return s;
}

/// Every sample line of `text` by "name{labels}" -> value; the types from its TYPE lines.
struct Parsed {
  std::map<std::string, std::string> samples;
  std::map<std::string, std::string> types;
  std::map<std::string, std::string> help;
};

Parsed Parse(const std::string& text) {
  // The exposition grammar, restated: a sample is name, optional {label="value",...} with
  // escaped values, a space and a value.
  static const std::regex sample(
      R"(([a-zA-Z_:][a-zA-Z0-9_:]*)(\{([a-zA-Z_][a-zA-Z0-9_]*="([^"\\\n]|\\[\\"n])*",?)*\})? ([-+0-9.eE]+|\+Inf|-Inf|NaN))");
  Parsed p;
  std::istringstream in(text);
  std::string line;
  std::string family;
  while (std::getline(in, line)) {
    if (line.rfind("# HELP ", 0) == 0) {
      family = line.substr(7, line.find(' ', 7) - 7);
      p.help[family] = line.substr(8 + family.size());
    } else if (line.rfind("# TYPE ", 0) == 0) {
      const std::string name = line.substr(7, line.find(' ', 7) - 7);
      EXPECT_EQ(name, family) << "TYPE without its HELP before it: " << line;
      p.types[name] = line.substr(8 + name.size());
    } else {
      std::smatch m;
      EXPECT_TRUE(std::regex_match(line, m, sample)) << "not a sample line: " << line;
      EXPECT_EQ(m[1].str().rfind(family, 0), 0u) << line << " outside its family " << family;
      p.samples[line.substr(0, line.rfind(' '))] = m[5].str();
    }
  }
  return p;
}

TEST(GatewayMetrics, FamiliesTypedAndLabelledFromASnapshot) {
  Result<std::string> text = GatewayMetricsText(Snapshot());
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  const Parsed p = Parse(*text);
  for (const auto& [name, type] : p.types) {
    EXPECT_FALSE(p.help.at(name).empty()) << name;
    const bool total = name.size() > 6 && name.substr(name.size() - 6) == "_total";
    EXPECT_EQ(type == "counter", total) << name << " is " << type;
  }
  EXPECT_EQ(p.types.at("ldst_process_observations_in_total"), "counter");
  EXPECT_EQ(p.types.at("ldst_process_state"), "gauge");
  EXPECT_EQ(p.types.at("ldst_gateway_positions_stored_total"), "counter");
  EXPECT_EQ(p.types.at("ldst_gateway_store_batch_duration_seconds"), "histogram");
  EXPECT_EQ(p.types.at("ldst_gateway_store_queue_rows"), "gauge");

  const std::string ingest = R"(kind="sensor-ingest",process_id="sensor-ingest@host/1")";
  EXPECT_EQ(p.samples.at("ldst_process_observations_in_total{" + ingest +
                         R"(,tracker="",scope="process"})"),
            "10");
  EXPECT_EQ(p.samples.at("ldst_process_observations_in_total{" + ingest +
                         R"(,tracker="tracker-2",scope="tracker"})"),
            "4");
  EXPECT_EQ(p.samples.at("ldst_process_frames_total{" + ingest + R"(,tracker="",scope="process"})"),
            "5");  // not frames_total_total
  EXPECT_EQ(
      p.samples.at("ldst_process_bad_name_x_total{" + ingest + R"(,tracker="",scope="process"})"),
      "1");  // the first; the colliding second is skipped and counted
  EXPECT_EQ(p.samples.at("ldst_metrics_series_skipped"), "1");
  const std::string cal =
      R"(kind="calibration",process_id="calibration@host/\"7\"",tracker="tracker-1")";
  EXPECT_EQ(p.samples.at("ldst_process_state{" + cal + R"(,state="degraded"})"), "1");
  EXPECT_EQ(p.samples.at("ldst_process_state{" + cal + R"(,state="running"})"), "0");
  EXPECT_EQ(p.samples.at("ldst_process_state{" + cal + R"(,state="stopping"})"), "0");
  EXPECT_EQ(p.samples.at("ldst_process_heartbeat_timestamp_seconds{" + cal + "}"), "3.5");
  EXPECT_EQ(p.samples.at("ldst_process_state{" + ingest + R"(,tracker="",state="running"})"), "1");
  EXPECT_EQ(p.samples.at("ldst_gateway_positions_stored_total"), "100");
  EXPECT_EQ(p.samples.at("ldst_gateway_position_gaps_total"), "1");
  EXPECT_EQ(p.samples.at("ldst_gateway_web_access_denied_total"), "2");
  EXPECT_EQ(p.samples.at("ldst_gateway_access_unauthenticated_total"), "0");  // not counted yet
  EXPECT_EQ(p.types.at("ldst_gateway_positions_store_dropped_total"), "counter");
  EXPECT_EQ(p.samples.at(R"(ldst_gateway_stored_positions{tracker="tracker-1"})"), "90");
  EXPECT_EQ(p.samples.at(R"(ldst_gateway_position_gap_records{tracker="tracker-1"})"), "1");
  EXPECT_EQ(
      p.samples.at(R"(ldst_gateway_tracker_last_seen_timestamp_seconds{tracker="tracker-1"})"),
      "4");
  EXPECT_EQ(p.samples.at(R"(ldst_gateway_store_batch_duration_seconds_bucket{le="0.01"})"), "4");
  EXPECT_EQ(p.samples.at(R"(ldst_gateway_store_batch_duration_seconds_bucket{le="+Inf"})"), "4");
  EXPECT_EQ(p.samples.at("ldst_gateway_store_batch_duration_seconds_count"), "4");
  EXPECT_EQ(p.samples.at("ldst_gateway_store_queue_rows"), "7");
  EXPECT_EQ(p.samples.at("ldst_gateway_web_feed_clients_max"), "8");
}

TEST(GatewayMetrics, AnUnknownStateIsSaidSo) {
  GatewayMetricsSnapshot s;
  s.processes = {{"p", "positioning", "t", 9, 0, 0, {}}};
  Result<std::string> text = GatewayMetricsText(s);
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  const Parsed p = Parse(*text);
  const std::string id = R"(kind="positioning",process_id="p",tracker="t")";
  EXPECT_EQ(p.samples.at("ldst_process_state{" + id + R"(,state="unknown"})"), "1");
  EXPECT_EQ(p.samples.at("ldst_process_state{" + id + R"(,state="running"})"), "0");
}

}  // namespace
}  // namespace ldst::gateway
