#pragma once
// Prometheus' text exposition format, version 0.0.4 (Content-Type kPrometheusContentType), as a
// pure function: metric families in, text out; no sockets, no clocks, no gateway types.
//
// What Write checks (an error names the family and stops: a page Prometheus would half-parse is
// worse than none):
//   * metric and label names: [a-zA-Z_:][a-zA-Z0-9_:]* and [a-zA-Z_][a-zA-Z0-9_]* (label names
//     starting "__" are reserved), "le" is the histogram's own label;
//   * a counter's name ends in "_total" (the convention; the TYPE line then names it so, as
//     0.0.4 does, unlike OpenMetrics), and its values are >= 0;
//   * a family's name appears once, a label set at most once in a family;
//   * a histogram's bucket bounds rise strictly; its +Inf bucket is written by Write (= count).
// Escaping: label values \ " and newline as \\ \" \n; HELP text \ and newline as \\ \n.
// Values: integers up to 2^53 exactly, others as the shortest decimal that reads back as the
// same double ("0.1", "1e+300"); +Inf, -Inf, NaN.

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "base/result.hpp"

namespace ldst::gateway {

inline constexpr const char* kPrometheusContentType = "text/plain; version=0.0.4; charset=utf-8";

enum class MetricType { kCounter, kGauge, kHistogram };
/// "counter", "gauge", "histogram".
const char* MetricTypeName(MetricType type);

using MetricLabels = std::vector<std::pair<std::string, std::string>>;  ///< name, value

struct MetricSample {
  MetricLabels labels;
  double value = 0.0;
};

/// One histogram series: bucket i counts the observations <= bounds[i] and > bounds[i-1]
/// (not cumulative; Write accumulates), counts.size() == bounds.size() + 1 (the last: above
/// every bound).
struct HistogramSample {
  MetricLabels labels;
  std::vector<double> bounds;
  std::vector<std::uint64_t> counts;
  double sum = 0.0;
};

struct MetricFamily {
  std::string name;  ///< e.g. "ldst_gateway_positions_stored_total"
  std::string help;  ///< one line (a newline is escaped)
  MetricType type = MetricType::kGauge;
  std::vector<MetricSample> samples;        ///< counter and gauge
  std::vector<HistogramSample> histograms;  ///< histogram
};

/// The exposition of `families` in their order; kInvalidArgument naming the family otherwise.
Result<std::string> WritePrometheusText(const std::vector<MetricFamily>& families);

/// `value` with \ " and newline escaped (label values).
std::string EscapeLabelValue(std::string_view value);
/// `text` with \ and newline escaped (HELP).
std::string EscapeHelp(std::string_view text);
/// `raw` as a metric-name part: every character outside [a-zA-Z0-9_] becomes '_' ("" -> "_").
std::string MetricNamePart(std::string_view raw);
/// A sample value as the format writes it.
std::string FormatMetricValue(double value);

}  // namespace ldst::gateway
