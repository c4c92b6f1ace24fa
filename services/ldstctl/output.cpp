#include "output.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>

#include "exit_codes.hpp"
#include "io/csv.hpp"

namespace ldst::ctl {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// The 14 parameters in the API's documented order.
constexpr std::array<const char*, 14> kParameterNames = {
    "psi_e_rad",      "psi_n_rad", "psi_u_rad",    "delta_heading_rad", "delta_pitch_rad",
    "delta_roll_rad", "alpha_rad", "beta_rad",     "gamma_rad",         "lever_x_m",
    "lever_y_m",      "lever_z_m", "range_bias_m", "range_scale"};

// fmt, not printf: the decimal point does not depend on the locale; nan, inf, -inf as such.
std::string Fixed(double value, int decimals) { return fmt::format("{:.{}f}", value, decimals); }

// The shortest text that reads back as the same double.
std::string Shortest(double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string Join(const google::protobuf::RepeatedPtrField<std::string>& items, const char* sep) {
  std::string text;
  for (const std::string& item : items) {
    if (!text.empty()) text += sep;
    text += item;
  }
  return text;
}

std::string ModelName(v1::AttitudeModel model) {
  switch (model) {
    case v1::ATTITUDE_MODEL_PAPER:
      return "paper";
    case v1::ATTITUDE_MODEL_TILT:
      return "tilt";
    case v1::ATTITUDE_MODEL_EULER:
      return "euler";
    default:
      return "unspecified";
  }
}

std::string Upper(std::string text) {
  for (char& c : text) c = static_cast<char>(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c);
  return text;
}

std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string ObservabilityDetail(const v1::ObservabilityReport& report) {
  std::ostringstream out;
  out << "observability: rank " << report.rank() << " of " << report.parameters() << " (numerical "
      << report.numerical_rank() << "), condition " << Shortest(report.condition_number()) << ", "
      << report.sightings_used() << " sightings used, " << report.outliers() << " outliers\n";
  for (const v1::ParameterCombination& c : report.undetermined())
    out << "  undetermined (held at prior): " << c.text() << " (information "
        << Fixed(c.information(), 3) << ")\n";
  if (!report.text().empty()) {
    out << "report:\n";
    for (const std::string& line : SplitLines(report.text())) out << "  " << line << "\n";
  }
  return out.str();
}

}  // namespace

Result<Format> ParseFormat(std::string_view text) {
  if (text == "table") return Format::kTable;
  if (text == "json") return Format::kJson;
  if (text == "csv") return Format::kCsv;
  if (text == "geojson") return Format::kGeoJson;
  return InvalidArgument("--format: must be table, json, csv or geojson, got '" +
                         std::string(text) + "'");
}

std::string TimeText(const google::protobuf::Timestamp& stamp) {
  if (stamp.seconds() == 0 && stamp.nanos() == 0) return "";
  return google::protobuf::util::TimeUtil::ToString(stamp);
}

std::string LastSegment(std::string_view name) {
  const auto slash = name.rfind('/');
  return std::string(slash == std::string_view::npos ? name : name.substr(slash + 1));
}

std::vector<Cell> TrackerCells(const v1::Tracker& t) {
  return {{"tracker_id", t.tracker_id()},
          {"name", t.name(), false},
          {"last_seen_time", TimeText(t.last_seen_time())},
          {"current_calibration", t.current_calibration()},
          {"current_calibration_version", std::to_string(t.current_calibration_version())},
          {"target_positions_stored", std::to_string(t.target_positions_stored())},
          {"clock_offset_ms", Fixed(static_cast<double>(t.clock_offset_ns()) / 1e6, 3)},
          {"clock_offset_warning", t.clock_offset_warning() ? "true" : "false", false}};
}

std::vector<Cell> AuditRecordCells(const v1::AuditRecord& r) {
  return {{"name", r.name(), false},
          {"time", TimeText(r.time())},
          {"identity", r.identity()},
          {"identity_source", r.identity_source()},
          {"role", r.role()},
          {"method", r.method()},
          {"resource", r.resource()},
          {"status_code", std::to_string(r.status_code())},
          {"status_message", r.status_message()}};
}

std::vector<Cell> PositionGapCells(const v1::PositionGap& g) {
  return {
      {"tracker", g.tracker()},
      {"start_time", TimeText(g.start_time())},
      {"end_time", TimeText(g.end_time())},
      {"last_stored_observation_sequence", std::to_string(g.last_stored_observation_sequence())},
      {"next_observation_sequence", std::to_string(g.next_observation_sequence())},
      {"lost_observation_sequence", std::to_string(g.lost_observation_sequence())},
      {"detect_time", TimeText(g.detect_time()), false}};
}

std::vector<Cell> ReferencePointCells(const v1::ReferencePoint& p) {
  return {{"reference_id", LastSegment(p.name())},   {"lat_deg", Fixed(p.lat_deg(), 9)},
          {"lon_deg", Fixed(p.lon_deg(), 9)},        {"height_m", Fixed(p.height_m(), 4)},
          {"sigma_m", Shortest(p.sigma_m())},        {"name", p.name(), false},
          {"create_time", TimeText(p.create_time())}};
}

std::vector<Cell> CalibrationRunCells(const v1::CalibrationRun& r) {
  return {{"name", r.name()},
          {"state", v1::CalibrationRun::State_Name(r.state())},
          {"model", ModelName(r.model())},
          {"params", Join(r.params(), ","), false},
          {"sightings_collected", std::to_string(r.sightings_collected())},
          {"sightings_needed", std::to_string(r.sightings_needed())},
          {"calibration", r.calibration()},
          {"error_code", r.error_code() == 0 ? "" : GrpcCodeName(r.error_code())},
          {"error_message", r.error_message(), false},
          {"create_time", TimeText(r.create_time()), false},
          {"update_time", TimeText(r.update_time())}};
}

std::vector<Cell> NetworkRunCells(const v1::NetworkCalibrationRun& r) {
  return {{"name", r.name()},
          {"state", v1::CalibrationRun::State_Name(r.state())},
          {"trackers", Join(r.trackers(), ";")},
          {"model", ModelName(r.model())},
          {"params", Join(r.params(), ","), false},
          {"sightings_collected", std::to_string(r.sightings_collected())},
          {"sightings_needed", std::to_string(r.sightings_needed())},
          {"targets", std::to_string(r.targets_size())},
          {"error_code", r.error_code() == 0 ? "" : GrpcCodeName(r.error_code())},
          {"error_message", r.error_message(), false},
          {"create_time", TimeText(r.create_time()), false},
          {"update_time", TimeText(r.update_time())}};
}

std::vector<Cell> CalibrationCells(const v1::Calibration& c) {
  std::vector<Cell> cells = {{"name", c.name()},
                             {"calibration_id", c.calibration_id(), false},
                             {"version", std::to_string(c.version())},
                             {"model", ModelName(c.model())},
                             {"active", c.active() ? "true" : "false"},
                             {"estimated", Join(c.estimated(), ";")},
                             {"create_time", TimeText(c.create_time())}};
  for (const char* name : kParameterNames) {
    const auto found = c.parameters().find(name);
    cells.push_back({name, found == c.parameters().end() ? "" : Shortest(found->second), false});
  }
  return cells;
}

std::vector<Cell> TargetPositionCells(const v1::TargetPosition& p) {
  const long long stamp_ns = google::protobuf::util::TimeUtil::TimestampToNanoseconds(p.time());
  return {{"time", TimeText(p.time())},
          {"stamp_ns", std::to_string(stamp_ns), false},
          {"tracker", p.tracker(), false},
          {"target_id", p.target_id()},
          {"lat_deg", Fixed(p.lat_deg(), 9)},
          {"lon_deg", Fixed(p.lon_deg(), 9)},
          {"height_m", Fixed(p.height_m(), 4)},
          {"ecef_x_m", Fixed(p.ecef_x_m(), 4), false},
          {"ecef_y_m", Fixed(p.ecef_y_m(), 4), false},
          {"ecef_z_m", Fixed(p.ecef_z_m(), 4), false},
          {"sigma_east_m", Fixed(p.sigma_east_m(), 4)},
          {"sigma_north_m", Fixed(p.sigma_north_m(), 4)},
          {"sigma_up_m", Fixed(p.sigma_up_m(), 4)},
          {"calibration", p.calibration()},
          {"calibration_version", std::to_string(p.calibration_version())},
          {"flags", std::to_string(p.flags()), false},
          {"observation_sequence", std::to_string(p.observation_sequence())}};
}

Rows MakeRows(const std::vector<std::vector<Cell>>& records, const std::vector<Cell>& prototype,
              bool table) {
  Rows rows;
  for (const Cell& cell : prototype)
    if (!table || cell.in_table) rows.columns.push_back(cell.column);
  for (const std::vector<Cell>& record : records) {
    std::vector<std::string> line;
    for (const Cell& cell : record)
      if (!table || cell.in_table) line.push_back(cell.value);
    rows.cells.push_back(std::move(line));
  }
  return rows;
}

std::string RenderTableLine(const std::vector<std::string>& cells,
                            const std::vector<std::size_t>& widths) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    line += cells[i];
    if (i + 1 < cells.size()) {
      const std::size_t width = i < widths.size() ? widths[i] : 0;
      line.append(width > cells[i].size() ? width - cells[i].size() + 2 : 2, ' ');
    }
  }
  return line + "\n";
}

std::string RenderTable(const Rows& rows) {
  if (rows.cells.empty()) return "(none)\n";
  std::vector<std::string> header;
  std::vector<std::size_t> widths;
  for (const std::string& column : rows.columns) {
    header.push_back(Upper(column));
    widths.push_back(column.size());
  }
  for (const auto& line : rows.cells)
    for (std::size_t i = 0; i < line.size() && i < widths.size(); ++i)
      widths[i] = std::max(widths[i], line[i].size());
  std::string text = RenderTableLine(header, widths);
  for (const auto& line : rows.cells) text += RenderTableLine(line, widths);
  return text;
}

std::string CsvLine(const std::vector<std::string>& fields) {
  io::CsvWriter writer(fields);  // the header line is exactly one CSV line of these fields
  return writer.text();
}

std::string RenderCsv(const Rows& rows) {
  std::string text = CsvLine(rows.columns);
  for (const auto& line : rows.cells) text += CsvLine(line);
  return text;
}

std::string RenderDetail(const std::vector<Cell>& cells) {
  std::size_t width = 0;
  for (const Cell& cell : cells) width = std::max(width, cell.column.size());
  std::string text;
  for (const Cell& cell : cells)
    text +=
        cell.column + ":" + std::string(width - cell.column.size() + 1, ' ') + cell.value + "\n";
  return text;
}

std::string RenderCalibrationDetail(const v1::Calibration& c) {
  std::vector<Cell> cells = CalibrationCells(c);
  cells.resize(7);  // the header fields; parameters follow as a table
  std::string text = RenderDetail(cells);
  std::map<std::string, double> sigma;
  const int n = c.covariance_order_size();
  if (n > 0 && c.covariance_size() == n * n) {
    for (int i = 0; i < n; ++i)
      sigma[c.covariance_order(i)] = std::sqrt(std::max(0.0, c.covariance(i * n + i)));
  }
  const std::set<std::string> estimated(c.estimated().begin(), c.estimated().end());
  Rows rows;
  rows.columns = {"parameter", "value", "sigma", "value_deg", "sigma_deg", "estimated"};
  std::vector<std::string> names(kParameterNames.begin(), kParameterNames.end());
  for (const auto& [name, value] : c.parameters())
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  for (const std::string& name : names) {
    const auto found = c.parameters().find(name);
    if (found == c.parameters().end()) continue;
    const bool angle = name.size() > 4 && name.compare(name.size() - 4, 4, "_rad") == 0;
    const auto s = sigma.find(name);
    rows.cells.push_back({name, Shortest(found->second),
                          s == sigma.end() ? "" : Fixed(s->second, 9),
                          angle ? Fixed(found->second * kRadToDeg, 6) : "",
                          angle && s != sigma.end() ? Fixed(s->second * kRadToDeg, 6) : "",
                          estimated.contains(name) ? "yes" : "held"});
  }
  text += "\n" + RenderTable(rows);
  if (c.has_observability()) text += "\n" + ObservabilityDetail(c.observability());
  return text;
}

std::string RenderCalibrationRunDetail(const v1::CalibrationRun& run) {
  std::vector<Cell> cells = CalibrationRunCells(run);
  if (run.has_window()) {
    cells.push_back({"window_start", TimeText(run.window().start_time())});
    cells.push_back({"window_end", TimeText(run.window().end_time())});
  } else if (run.has_collect()) {
    cells.push_back({"collect_count", std::to_string(run.collect().count())});
    if (run.collect().has_timeout())
      cells.push_back(
          {"collect_timeout", google::protobuf::util::TimeUtil::ToString(run.collect().timeout())});
  }
  std::string text = RenderDetail(cells);
  if (run.has_observability()) text += ObservabilityDetail(run.observability());
  return text;
}

std::string RenderNetworkRunDetail(const v1::NetworkCalibrationRun& run) {
  std::ostringstream out;
  out << RenderDetail(NetworkRunCells(run));
  for (const v1::NetworkTrackerResult& t : run.results()) {
    const v1::ObservabilityReport& o = t.observability();
    out << "tracker " << t.tracker() << ": " << t.calibration() << " version "
        << t.calibration_version() << ", rank " << o.rank() << " of " << o.parameters() << ", "
        << o.sightings_used() << " sightings, " << o.outliers() << " outliers\n";
  }
  if (run.targets_size() > 0) {
    Rows rows;
    rows.columns = {"target_id",     "lat_deg",    "lon_deg",   "height_m", "sigma_east_m",
                    "sigma_north_m", "sigma_up_m", "sightings", "trackers"};
    for (const v1::NetworkTarget& t : run.targets())
      rows.cells.push_back({t.target_id(), Fixed(t.lat_deg(), 8), Fixed(t.lon_deg(), 8),
                            Fixed(t.height_m(), 3), Fixed(t.sigma_east_m(), 3),
                            Fixed(t.sigma_north_m(), 3), Fixed(t.sigma_up_m(), 3),
                            std::to_string(t.sightings()), std::to_string(t.trackers())});
    out << "targets:\n" << RenderTable(rows);
  }
  for (const std::string& u : run.undetermined())
    out << "undetermined (held at prior): " << u << "\n";
  if (!run.report().empty()) {
    out << "report:\n";
    for (const std::string& line : SplitLines(run.report())) out << "  " << line << "\n";
  }
  return out.str();
}

std::string RenderTrackerDetail(const v1::Tracker& tracker) {
  std::string text = RenderDetail(TrackerCells(tracker));
  if (!tracker.counters().empty()) {
    text += "counters:\n";
    const std::map<std::string, std::uint64_t> sorted(tracker.counters().begin(),
                                                      tracker.counters().end());
    for (const auto& [name, value] : sorted)
      text += "  " + name + " " + std::to_string(value) + "\n";
  }
  return text;
}

std::string MessageJson(const google::protobuf::Message& message, bool pretty) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = pretty;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string text;
  const auto status = google::protobuf::util::MessageToJsonString(message, &text, options);
  if (!status.ok()) return "{\"error\":\"cannot convert to JSON\"}";
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text;
}

io::JsonValue PositionFeature(const v1::TargetPosition& p) {
  io::JsonValue properties;
  properties.Set("tracker", p.tracker());
  properties.Set("target_id", p.target_id());
  properties.Set("time", TimeText(p.time()));
  properties.Set(
      "stamp_ns",
      std::to_string(google::protobuf::util::TimeUtil::TimestampToNanoseconds(p.time())));
  properties.Set("sigma_east_m", p.sigma_east_m());
  properties.Set("sigma_north_m", p.sigma_north_m());
  properties.Set("sigma_up_m", p.sigma_up_m());
  io::JsonValue covariance = io::JsonValue::Array{};
  for (double v : p.covariance_enu_m2()) covariance.Push(v);
  properties.Set("covariance_enu_m2", std::move(covariance));
  properties.Set("ecef_m", io::JsonValue::Array{p.ecef_x_m(), p.ecef_y_m(), p.ecef_z_m()});
  properties.Set("calibration", p.calibration());
  properties.Set("calibration_version", p.calibration_version());
  properties.Set("flags", p.flags());
  properties.Set("observation_sequence", p.observation_sequence());
  io::JsonValue geometry;
  geometry.Set("type", "Point");
  geometry.Set("coordinates", io::JsonValue::Array{p.lon_deg(), p.lat_deg(), p.height_m()});
  io::JsonValue feature;
  feature.Set("type", "Feature");
  feature.Set("geometry", std::move(geometry));
  feature.Set("properties", std::move(properties));
  return feature;
}

std::string PositionsGeoJson(const std::vector<const v1::TargetPosition*>& positions) {
  io::JsonValue features = io::JsonValue::Array{};
  for (const v1::TargetPosition* p : positions) features.Push(PositionFeature(*p));
  io::JsonValue collection;
  collection.Set("type", "FeatureCollection");
  collection.Set("features", std::move(features));
  return io::WriteJson(collection, 2) + "\n";
}

}  // namespace ldst::ctl
