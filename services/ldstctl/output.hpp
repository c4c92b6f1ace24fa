#pragma once
// ldstctl's output: the API's resources as an aligned table (for people), CSV (one header, one
// row per resource; numbers at full useful precision), JSON (the proto3 JSON mapping with the
// proto's snake_case field names and every field present), and GeoJSON for target positions
// (a FeatureCollection of Points [lon_deg, lat_deg, height_m], WGS-84, ellipsoidal height).
//
// CSV columns (stable; scripts may rely on them)
//   trackers:          tracker_id,name,last_seen_time,current_calibration,
//                      current_calibration_version,target_positions_stored
//   reference points:  reference_id,lat_deg,lon_deg,height_m,sigma_m,name,create_time
//                      (readable back as a references CSV: ldst's format)
//   calibration runs:  name,state,model,params,sightings_collected,sightings_needed,calibration,
//                      error_code,error_message,create_time,update_time
//   network runs:      name,state,trackers,model,params,sightings_collected,sightings_needed,
//                      targets,error_code,error_message,create_time,update_time
//   calibrations:      name,calibration_id,version,model,active,estimated,create_time, then the
//                      14 parameters by name (psi_e_rad ... range_scale)
//   target positions:  time,stamp_ns,tracker,target_id,lat_deg,lon_deg,height_m,ecef_x_m,
//                      ecef_y_m,ecef_z_m,sigma_east_m,sigma_north_m,sigma_up_m,calibration,
//                      calibration_version,flags,observation_sequence
//   audit records:     name,time,identity,identity_source,role,method,resource,status_code,
//                      status_message
//   position gaps:     tracker,start_time,end_time,last_stored_observation_sequence,
//                      next_observation_sequence,lost_observation_sequence,detect_time
// Times are RFC 3339 UTC; stamp_ns is the same instant in ns since the Unix epoch.

#include <string>
#include <string_view>
#include <vector>

#include <google/protobuf/message.h>

#include "base/result.hpp"
#include "io/json.hpp"
#include "ldst/v1/ldst.pb.h"

namespace ldst::ctl {

enum class Format { kTable, kJson, kCsv, kGeoJson };
Result<Format> ParseFormat(std::string_view text);

/// One field of a resource as text, and whether the (narrower) table view shows it.
struct Cell {
  std::string column;
  std::string value;
  bool in_table = true;
};

std::vector<Cell> TrackerCells(const v1::Tracker& tracker);
std::vector<Cell> ReferencePointCells(const v1::ReferencePoint& point);
std::vector<Cell> CalibrationRunCells(const v1::CalibrationRun& run);
std::vector<Cell> NetworkRunCells(const v1::NetworkCalibrationRun& run);
std::vector<Cell> CalibrationCells(const v1::Calibration& calibration);
std::vector<Cell> TargetPositionCells(const v1::TargetPosition& position);
std::vector<Cell> AuditRecordCells(const v1::AuditRecord& record);
std::vector<Cell> PositionGapCells(const v1::PositionGap& gap);

/// Rows ready to print: the columns and, per resource, one text per column.
struct Rows {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> cells;
};
/// `records` are the cells of each resource, `prototype` the cells of an empty one (so an empty
/// list still gets its header); `table` keeps only the table view's columns.
Rows MakeRows(const std::vector<std::vector<Cell>>& records, const std::vector<Cell>& prototype,
              bool table);

/// Aligned columns, upper-case header; "(none)" for no rows.
std::string RenderTable(const Rows& rows);
/// One table line with fixed column widths (for streams: no look-ahead).
std::string RenderTableLine(const std::vector<std::string>& cells,
                            const std::vector<std::size_t>& widths);
/// RFC 4180 CSV with a header line.
std::string RenderCsv(const Rows& rows);
/// One CSV line (with "\n").
std::string CsvLine(const std::vector<std::string>& fields);
/// "key: value" lines, keys aligned.
std::string RenderDetail(const std::vector<Cell>& cells);

/// Calibration in detail: its fields, one line per parameter (value, 1-sigma from the
/// covariance, degrees beside radians, estimated or held) and the observability report.
std::string RenderCalibrationDetail(const v1::Calibration& calibration);
/// A run in detail, with its observability report when it has one.
std::string RenderCalibrationRunDetail(const v1::CalibrationRun& run);
/// A network run in detail: its fields, one line per tracker (new calibration and version,
/// rank, sightings), the targets as a table, the held directions and the network report.
std::string RenderNetworkRunDetail(const v1::NetworkCalibrationRun& run);
/// A tracker in detail, with its counters.
std::string RenderTrackerDetail(const v1::Tracker& tracker);

/// The proto3 JSON mapping, proto field names, every field present. `pretty`: indented.
std::string MessageJson(const google::protobuf::Message& message, bool pretty);

/// A GeoJSON Feature: Point [lon_deg, lat_deg, height_m]; properties are the other fields.
io::JsonValue PositionFeature(const v1::TargetPosition& position);
/// A FeatureCollection of PositionFeature()s, pretty printed.
std::string PositionsGeoJson(const std::vector<const v1::TargetPosition*>& positions);

/// RFC 3339 UTC text of a timestamp; "" when it is unset (0).
std::string TimeText(const google::protobuf::Timestamp& stamp);
/// The last path segment of a resource name ("trackers/t/calibrations/c" -> "c").
std::string LastSegment(std::string_view name);

}  // namespace ldst::ctl
