#include "gateway/web/prometheus_text.hpp"

#include <cmath>
#include <set>

#include <fmt/format.h>

namespace ldst::gateway {
namespace {

/// \ and newline escaped, and " too when `quote` (label values; HELP text keeps its quotes).
std::string Escape(std::string_view text, bool quote) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '\\' || (quote && c == '"'))
      out += {'\\', c};
    else if (c == '\n')
      out += "\\n";
    else
      out += c;
  }
  return out;
}

bool NameChar(char c, bool first, bool colon) {
  const bool alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
  if (alpha || (colon && c == ':')) return true;
  return !first && c >= '0' && c <= '9';
}

bool ValidName(std::string_view name, bool colon) {
  if (name.empty()) return false;
  for (std::size_t i = 0; i < name.size(); ++i)
    if (!NameChar(name[i], i == 0, colon)) return false;
  return true;
}

bool EndsWith(std::string_view s, std::string_view tail) {
  return s.size() >= tail.size() && s.substr(s.size() - tail.size()) == tail;
}

Status CheckLabels(const MetricFamily& f, const MetricLabels& labels) {
  std::set<std::string_view> names;
  for (const auto& [name, value] : labels) {
    if (!ValidName(name, false) || name.rfind("__", 0) == 0)
      return InvalidArgument(fmt::format("metric {}: invalid label name \"{}\"", f.name, name));
    if (f.type == MetricType::kHistogram && name == "le")
      return InvalidArgument(fmt::format("metric {}: label \"le\" is the histogram's", f.name));
    if (!names.insert(name).second)
      return InvalidArgument(fmt::format("metric {}: label \"{}\" twice", f.name, name));
  }
  return Status::Ok();
}

/// `{a="x",b="y"}` with `extra` (le) last; "" without labels.
std::string LabelText(const MetricLabels& labels, const std::string* le = nullptr) {
  if (labels.empty() && le == nullptr) return "";
  std::string out = "{";
  for (const auto& [name, value] : labels) {
    if (out.size() > 1) out += ',';
    out += name + "=\"" + EscapeLabelValue(value) + '"';
  }
  if (le != nullptr) out += std::string(out.size() > 1 ? "," : "") + "le=\"" + *le + '"';
  return out + "}";
}

/// The label set as one key (for duplicate detection): the escaped text.
Status CheckUnique(const MetricFamily& f, std::set<std::string>* seen, const MetricLabels& labels) {
  if (!seen->insert(LabelText(labels)).second)
    return InvalidArgument(
        fmt::format("metric {}: the label set {} appears twice", f.name, LabelText(labels)));
  return Status::Ok();
}

Status WriteFamily(const MetricFamily& f, std::string* out) {
  if (!ValidName(f.name, true))
    return InvalidArgument(fmt::format("metric \"{}\": invalid metric name", f.name));
  if (f.type == MetricType::kCounter && !EndsWith(f.name, "_total"))
    return InvalidArgument(fmt::format("metric {}: a counter's name ends in _total", f.name));
  if (f.type != MetricType::kCounter && EndsWith(f.name, "_total"))
    return InvalidArgument(fmt::format("metric {}: only a counter's name ends in _total", f.name));
  if (f.type == MetricType::kHistogram ? !f.samples.empty() : !f.histograms.empty())
    return InvalidArgument(fmt::format("metric {}: samples of another type", f.name));
  *out += fmt::format("# HELP {} {}\n# TYPE {} {}\n", f.name, EscapeHelp(f.help), f.name,
                      MetricTypeName(f.type));
  std::set<std::string> seen;
  for (const MetricSample& s : f.samples) {
    if (Status st = CheckLabels(f, s.labels); !st.ok()) return st;
    if (Status st = CheckUnique(f, &seen, s.labels); !st.ok()) return st;
    if (f.type == MetricType::kCounter && !(s.value >= 0.0))
      return InvalidArgument(
          fmt::format("metric {}: counter value {} is not >= 0", f.name, s.value));
    *out += f.name + LabelText(s.labels) + ' ' + FormatMetricValue(s.value) + '\n';
  }
  for (const HistogramSample& h : f.histograms) {
    if (Status st = CheckLabels(f, h.labels); !st.ok()) return st;
    if (Status st = CheckUnique(f, &seen, h.labels); !st.ok()) return st;
    if (h.counts.size() != h.bounds.size() + 1)
      return InvalidArgument(fmt::format("metric {}: {} bucket counts for {} bounds", f.name,
                                         h.counts.size(), h.bounds.size()));
    std::uint64_t cumulative = 0;
    for (std::size_t i = 0; i <= h.bounds.size(); ++i) {
      if (i < h.bounds.size() && i > 0 && !(h.bounds[i] > h.bounds[i - 1]))
        return InvalidArgument(fmt::format("metric {}: bucket bounds do not rise", f.name));
      cumulative += h.counts[i];
      const std::string le = i < h.bounds.size() ? FormatMetricValue(h.bounds[i]) : "+Inf";
      *out += f.name + "_bucket" + LabelText(h.labels, &le) + ' ' +
              FormatMetricValue(static_cast<double>(cumulative)) + '\n';
    }
    *out += f.name + "_sum" + LabelText(h.labels) + ' ' + FormatMetricValue(h.sum) + '\n';
    *out += f.name + "_count" + LabelText(h.labels) + ' ' +
            FormatMetricValue(static_cast<double>(cumulative)) + '\n';
  }
  return Status::Ok();
}

}  // namespace

const char* MetricTypeName(MetricType type) {
  switch (type) {
    case MetricType::kCounter:
      return "counter";
    case MetricType::kGauge:
      return "gauge";
    case MetricType::kHistogram:
      return "histogram";
  }
  return "untyped";
}

Result<std::string> WritePrometheusText(const std::vector<MetricFamily>& families) {
  std::string out;
  std::set<std::string_view> names;
  for (const MetricFamily& f : families) {
    if (!names.insert(f.name).second)
      return InvalidArgument(fmt::format("metric {}: the family appears twice", f.name));
    if (Status s = WriteFamily(f, &out); !s.ok()) return s;
  }
  return out;
}

std::string EscapeLabelValue(std::string_view value) { return Escape(value, true); }

std::string EscapeHelp(std::string_view text) { return Escape(text, false); }

std::string MetricNamePart(std::string_view raw) {
  if (raw.empty()) return "_";
  std::string out(raw);
  for (char& c : out)
    if (!NameChar(c, false, false)) c = '_';
  return out;
}

std::string FormatMetricValue(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "+Inf" : "-Inf";
  if (value == std::floor(value) && std::fabs(value) <= 9007199254740992.0)
    return fmt::format("{}", static_cast<std::int64_t>(value));
  return fmt::format("{}", value);  // the shortest text that reads back as the same double
}

}  // namespace ldst::gateway
