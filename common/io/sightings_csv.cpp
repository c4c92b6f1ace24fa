#include "io/sightings_csv.hpp"

#include <cmath>
#include <initializer_list>
#include <memory>
#include <optional>
#include <unordered_map>
#include <utility>

#include "io/csv.hpp"
#include "io/file_io.hpp"
#include "io/number_text.hpp"

namespace ldst::io {
namespace {

constexpr int kLatLonDecimals = 9;  // 1e-9 deg ~ 0.1 mm
constexpr int kAngleDecimals = 9;
constexpr int kMetreDecimals = 4;
constexpr int kStampDecimals = 6;

// Observation columns.
constexpr std::string_view kStamp = "stamp_s";
constexpr std::string_view kTrackerId = "tracker_id";
constexpr std::string_view kLat = "lat_deg";
constexpr std::string_view kLon = "lon_deg";
constexpr std::string_view kHeight = "height_m";
constexpr std::string_view kHeading = "heading_deg";
constexpr std::string_view kPitch = "pitch_deg";
constexpr std::string_view kRoll = "roll_deg";
constexpr std::string_view kRange = "range_m";
constexpr std::string_view kReferenceId = "reference_id";
constexpr std::string_view kTargetId = "target_id";
constexpr std::string_view kSigmaPosition = "sigma_position_m";
constexpr std::string_view kSigmaHeading = "sigma_heading_deg";
constexpr std::string_view kSigmaPitch = "sigma_pitch_deg";
constexpr std::string_view kSigmaRoll = "sigma_roll_deg";
constexpr std::string_view kSigmaRange = "sigma_range_m";
// Reference columns (besides reference_id, lat/lon/height).
constexpr std::string_view kSigma = "sigma_m";
// Position columns (besides the shared ones).
constexpr std::string_view kEcefX = "ecef_x_m";
constexpr std::string_view kEcefY = "ecef_y_m";
constexpr std::string_view kEcefZ = "ecef_z_m";
constexpr std::string_view kSigmaE = "sigma_e_m";
constexpr std::string_view kSigmaN = "sigma_n_m";
constexpr std::string_view kSigmaU = "sigma_u_m";
constexpr std::string_view kCalibrationId = "calibration_id";

/// Reads the fields of one record, collecting every problem as a RowIssue.
class RowChecker {
 public:
  explicit RowChecker(const CsvRecord& record) : record_(record) {
    const Status shape = record.status();
    if (!shape.ok()) issues_.push_back({record.line(), "", shape.message()});
  }

  bool ok() const { return issues_.empty(); }
  size_t line() const { return record_.line(); }
  std::vector<RowIssue>& issues() { return issues_; }

  /// A finite number; nullopt (and an issue) otherwise.
  std::optional<double> Number(std::string_view column) {
    return Take(column, record_.GetDouble(column));
  }
  /// A sigma: a finite number >= 0 from the file times `to_internal` (unit conversion), or
  /// `fallback` (already in internal units) when the column is absent or the field empty.
  std::optional<double> SigmaOr(std::string_view column, double fallback, double to_internal) {
    std::optional<std::optional<double>> value = Take(column, record_.GetOptionalDouble(column));
    if (!value) return std::nullopt;
    if (!value->has_value()) return fallback;
    CheckNonNegative(column, **value);
    return **value * to_internal;
  }
  std::string Text(std::string_view column) {
    return Take(column, record_.GetString(column)).value_or(std::string());
  }
  std::string NonEmptyText(std::string_view column) {
    std::optional<std::string> text = Take(column, record_.GetString(column));
    if (text && text->empty()) Issue(column, "must not be empty");
    return text.value_or(std::string());
  }
  /// nullopt when the column is absent or the field empty.
  std::optional<std::string> OptionalText(std::string_view column) {
    return Take(column, record_.GetOptionalString(column)).value_or(std::nullopt);
  }

  void CheckLatitude(std::string_view column, std::optional<double> lat_deg) {
    if (lat_deg && (*lat_deg < -90.0 || *lat_deg > 90.0)) {
      Issue(column, "latitude " + FormatShortest(*lat_deg) + " is outside [-90, 90]");
    }
  }
  void CheckPositive(std::string_view column, std::optional<double> value) {
    if (value && !(*value > 0.0)) Issue(column, "must be > 0, got " + FormatShortest(*value));
  }
  void CheckNonNegative(std::string_view column, std::optional<double> value) {
    if (value && *value < 0.0) Issue(column, "must be >= 0, got " + FormatShortest(*value));
  }

  void Issue(std::string_view column, std::string_view reason) {
    issues_.push_back(
        {record_.line(), std::string(column), record_.FieldError(column, reason).message()});
  }

 private:
  template <typename T>
  std::optional<T> Take(std::string_view column, Result<T> result) {
    if (result.ok()) return std::move(result).value();
    issues_.push_back({record_.line(), std::string(column), result.status().message()});
    return std::nullopt;
  }

  const CsvRecord& record_;
  std::vector<RowIssue> issues_;
};

/// Reads the rows of `reader` with `parse_row(RowChecker&) -> std::optional<Row>`; rows with
/// issues are skipped and reported.
template <typename Row, typename ParseRow>
Result<std::vector<Row>> ReadRows(Result<CsvReader> reader,
                                  std::initializer_list<std::string_view> required_columns,
                                  ParseRow parse_row, ReadReport* report) {
  ReadReport local_report;
  ReadReport& out = report != nullptr ? *report : local_report;
  out = ReadReport();
  if (!reader.ok()) return reader.status();
  if (Status columns = reader->RequireColumns(required_columns); !columns.ok()) return columns;
  std::vector<Row> rows;
  rows.reserve(reader->rows().size());
  for (const CsvRecord& record : reader->rows()) {
    RowChecker checker(record);
    std::optional<Row> row;
    if (checker.ok()) row = parse_row(checker);
    if (checker.ok() && row) {
      rows.push_back(std::move(*row));
      ++out.rows_read;
    } else {
      ++out.rows_skipped;
      for (RowIssue& issue : checker.issues()) out.issues.push_back(std::move(issue));
    }
  }
  return rows;
}

/// The geodetic triple; nullopt when any part is missing (issues recorded).
std::optional<geo::Geodetic> ReadGeodetic(RowChecker& row) {
  const std::optional<double> lat_deg = row.Number(kLat);
  const std::optional<double> lon_deg = row.Number(kLon);
  const std::optional<double> height_m = row.Number(kHeight);
  row.CheckLatitude(kLat, lat_deg);
  if (!lat_deg || !lon_deg || !height_m) return std::nullopt;
  return geo::Geodetic{*lat_deg, *lon_deg, *height_m};
}

std::vector<std::string> Columns(std::initializer_list<std::string_view> names) {
  return std::vector<std::string>(names.begin(), names.end());
}

void AddGeodetic(CsvWriter& writer, const geo::Geodetic& point) {
  writer.AddFixed(point.lat_deg, kLatLonDecimals)
      .AddFixed(point.lon_deg, kLatLonDecimals)
      .AddFixed(point.height_m, kMetreDecimals);
}

// ---- Observations ------------------------------------------------------------------------------

std::optional<Observation> ParseObservationRow(RowChecker& row, const SightingSigmas& defaults) {
  Observation obs;
  const std::optional<double> stamp_s = row.Number(kStamp);
  obs.tracker_id = row.NonEmptyText(kTrackerId);
  const std::optional<geo::Geodetic> observer = ReadGeodetic(row);
  const std::optional<double> heading_deg = row.Number(kHeading);
  const std::optional<double> pitch_deg = row.Number(kPitch);
  const std::optional<double> roll_deg = row.Number(kRoll);
  const std::optional<double> range_m = row.Number(kRange);
  row.CheckPositive(kRange, range_m);
  // Below 1 mm a range is no LDS reading, and the file's resolution (kMetreDecimals) would
  // write it back as 0: refused, so every row read can be written and read again.
  constexpr double kMinRangeM = 1e-3;
  if (range_m && *range_m > 0.0 && *range_m < kMinRangeM)
    row.Issue(kRange, "must be >= 0.001 m (a range below 1 mm is no reading), got " +
                          FormatShortest(*range_m));
  obs.reference_id = row.OptionalText(kReferenceId);
  obs.target_id = row.OptionalText(kTargetId);

  constexpr double kMetre = 1.0;
  constexpr double kDegree = geo::DegToRad(1.0);
  const std::optional<double> sigma_position_m =
      row.SigmaOr(kSigmaPosition, defaults.position_m, kMetre);
  const std::optional<double> sigma_heading_rad =
      row.SigmaOr(kSigmaHeading, defaults.heading_rad, kDegree);
  const std::optional<double> sigma_pitch_rad =
      row.SigmaOr(kSigmaPitch, defaults.pitch_rad, kDegree);
  const std::optional<double> sigma_roll_rad = row.SigmaOr(kSigmaRoll, defaults.roll_rad, kDegree);
  const std::optional<double> sigma_range_m = row.SigmaOr(kSigmaRange, defaults.range_m, kMetre);
  if (!row.ok()) return std::nullopt;

  obs.stamp_s = *stamp_s;
  obs.observer = *observer;
  obs.attitude = {geo::DegToRad(*heading_deg), geo::DegToRad(*pitch_deg), geo::DegToRad(*roll_deg)};
  obs.range_m = *range_m;
  obs.sigma = {*sigma_position_m, *sigma_heading_rad, *sigma_pitch_rad, *sigma_roll_rad,
               *sigma_range_m};
  return obs;
}

void AddObservation(CsvWriter& writer, const Observation& obs) {
  writer.AddFixed(obs.stamp_s, kStampDecimals).Add(obs.tracker_id);
  AddGeodetic(writer, obs.observer);
  writer.AddFixed(geo::RadToDeg(obs.attitude.heading_rad), kAngleDecimals)
      .AddFixed(geo::RadToDeg(obs.attitude.pitch_rad), kAngleDecimals)
      .AddFixed(geo::RadToDeg(obs.attitude.roll_rad), kAngleDecimals)
      .AddFixed(obs.range_m, kMetreDecimals)
      .Add(obs.reference_id.value_or(""))
      .Add(obs.target_id.value_or(""))
      .Add(obs.sigma.position_m)
      .Add(geo::RadToDeg(obs.sigma.heading_rad))
      .Add(geo::RadToDeg(obs.sigma.pitch_rad))
      .Add(geo::RadToDeg(obs.sigma.roll_rad))
      .Add(obs.sigma.range_m);
}

// ---- Reference points --------------------------------------------------------------------------

/// Parses reference rows, rejecting a reference_id already seen on an earlier line.
class ReferenceRowParser {
 public:
  std::optional<ReferencePoint> operator()(RowChecker& row) {
    ReferencePoint point;
    point.reference_id = row.NonEmptyText(kReferenceId);
    const std::optional<geo::Geodetic> position = ReadGeodetic(row);
    const std::optional<double> sigma_m = row.SigmaOr(kSigma, 0.0, 1.0);
    if (!point.reference_id.empty()) {
      const auto [it, inserted] = first_line_->emplace(point.reference_id, row.line());
      if (!inserted) {
        row.Issue(kReferenceId, "duplicate reference_id \"" + point.reference_id +
                                    "\" (first on line " + std::to_string(it->second) + ")");
      }
    }
    if (!row.ok()) return std::nullopt;
    point.position = *position;
    point.sigma_m = *sigma_m;
    return point;
  }

 private:
  // Shared so that copies of the parser (ReadRows takes it by value) see the same ids.
  std::shared_ptr<std::unordered_map<std::string, size_t>> first_line_ =
      std::make_shared<std::unordered_map<std::string, size_t>>();
};

// ---- Positions ---------------------------------------------------------------------------------

std::optional<PositionRow> ParsePositionRow(RowChecker& row) {
  PositionRow out;
  const std::optional<double> stamp_s = row.Number(kStamp);
  out.tracker_id = row.NonEmptyText(kTrackerId);
  out.target_id = row.Text(kTargetId);
  const std::optional<geo::Geodetic> position = ReadGeodetic(row);
  const std::optional<double> ecef_x_m = row.Number(kEcefX);
  const std::optional<double> ecef_y_m = row.Number(kEcefY);
  const std::optional<double> ecef_z_m = row.Number(kEcefZ);
  const std::optional<double> sigma_e_m = row.Number(kSigmaE);
  const std::optional<double> sigma_n_m = row.Number(kSigmaN);
  const std::optional<double> sigma_u_m = row.Number(kSigmaU);
  row.CheckNonNegative(kSigmaE, sigma_e_m);
  row.CheckNonNegative(kSigmaN, sigma_n_m);
  row.CheckNonNegative(kSigmaU, sigma_u_m);
  out.calibration_id = row.Text(kCalibrationId);
  if (!row.ok()) return std::nullopt;
  out.stamp_s = *stamp_s;
  out.position = *position;
  out.ecef_m = {*ecef_x_m, *ecef_y_m, *ecef_z_m};
  out.sigma_enu_m = {*sigma_e_m, *sigma_n_m, *sigma_u_m};
  return out;
}

}  // namespace

// ---- Observations ------------------------------------------------------------------------------

Result<std::vector<Observation>> ParseObservationsCsv(std::string_view text,
                                                      const SightingSigmas& default_sigmas,
                                                      ReadReport* report,
                                                      const std::string& source) {
  return ReadRows<Observation>(
      CsvReader::Parse(text, source),
      {kStamp, kTrackerId, kLat, kLon, kHeight, kHeading, kPitch, kRoll, kRange, kReferenceId},
      [&default_sigmas](RowChecker& row) { return ParseObservationRow(row, default_sigmas); },
      report);
}

Result<std::vector<Observation>> ReadObservationsCsv(const std::string& path,
                                                     const SightingSigmas& default_sigmas,
                                                     ReadReport* report) {
  if (report != nullptr) *report = ReadReport();
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseObservationsCsv(*text, default_sigmas, report, path);
}

std::string FormatObservationsCsv(const std::vector<Observation>& rows) {
  CsvWriter writer(Columns({kStamp, kTrackerId, kLat, kLon, kHeight, kHeading, kPitch, kRoll,
                            kRange, kReferenceId, kTargetId, kSigmaPosition, kSigmaHeading,
                            kSigmaPitch, kSigmaRoll, kSigmaRange}));
  for (const Observation& obs : rows) {
    AddObservation(writer, obs);
    writer.EndRow();  // cannot fail: AddObservation() adds every column
  }
  return writer.text();
}

Status WriteObservationsCsv(const std::string& path, const std::vector<Observation>& rows) {
  return WriteTextFileAtomic(path, FormatObservationsCsv(rows));
}

// ---- Reference points --------------------------------------------------------------------------

Result<std::vector<ReferencePoint>> ParseReferencesCsv(std::string_view text, ReadReport* report,
                                                       const std::string& source) {
  return ReadRows<ReferencePoint>(CsvReader::Parse(text, source),
                                  {kReferenceId, kLat, kLon, kHeight}, ReferenceRowParser(),
                                  report);
}

Result<std::vector<ReferencePoint>> ReadReferencesCsv(const std::string& path, ReadReport* report) {
  if (report != nullptr) *report = ReadReport();
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseReferencesCsv(*text, report, path);
}

std::string FormatReferencesCsv(const std::vector<ReferencePoint>& rows) {
  CsvWriter writer(Columns({kReferenceId, kLat, kLon, kHeight, kSigma}));
  for (const ReferencePoint& point : rows) {
    writer.Add(point.reference_id);
    AddGeodetic(writer, point.position);
    writer.Add(point.sigma_m);
    writer.EndRow();  // cannot fail: every column added
  }
  return writer.text();
}

Status WriteReferencesCsv(const std::string& path, const std::vector<ReferencePoint>& rows) {
  return WriteTextFileAtomic(path, FormatReferencesCsv(rows));
}

// ---- Positions ---------------------------------------------------------------------------------

Result<std::vector<PositionRow>> ParsePositionsCsv(std::string_view text, ReadReport* report,
                                                   const std::string& source) {
  return ReadRows<PositionRow>(CsvReader::Parse(text, source),
                               {kStamp, kTrackerId, kTargetId, kLat, kLon, kHeight, kEcefX, kEcefY,
                                kEcefZ, kSigmaE, kSigmaN, kSigmaU, kCalibrationId},
                               ParsePositionRow, report);
}

Result<std::vector<PositionRow>> ReadPositionsCsv(const std::string& path, ReadReport* report) {
  if (report != nullptr) *report = ReadReport();
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParsePositionsCsv(*text, report, path);
}

std::string FormatPositionsCsv(const std::vector<PositionRow>& rows) {
  CsvWriter writer(Columns({kStamp, kTrackerId, kTargetId, kLat, kLon, kHeight, kEcefX, kEcefY,
                            kEcefZ, kSigmaE, kSigmaN, kSigmaU, kCalibrationId}));
  for (const PositionRow& row : rows) {
    writer.AddFixed(row.stamp_s, kStampDecimals).Add(row.tracker_id).Add(row.target_id);
    AddGeodetic(writer, row.position);
    for (int i = 0; i < 3; ++i) writer.AddFixed(row.ecef_m[i], kMetreDecimals);
    for (int i = 0; i < 3; ++i) writer.AddFixed(row.sigma_enu_m[i], kMetreDecimals);
    writer.Add(row.calibration_id);
    writer.EndRow();  // cannot fail: every column added
  }
  return writer.text();
}

Status WritePositionsCsv(const std::string& path, const std::vector<PositionRow>& rows) {
  return WriteTextFileAtomic(path, FormatPositionsCsv(rows));
}

}  // namespace ldst::io
