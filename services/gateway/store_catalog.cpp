// Store: the reference-point catalog, the calibration versions and the trackers.
#include <cstring>

#include "base/status_macros.hpp"
#include "gateway/store.hpp"
#include "gateway/store_db.hpp"
#include "messages/row_major.hpp"

namespace ldst::gateway {
namespace {

constexpr const char* kReferenceColumns =
    "reference_id, lat_deg, lon_deg, height_m, sigma_m, create_ns";

ReferencePointRow ReferencePointFrom(const sqlite::Statement& r) {
  return ReferencePointRow{r.ColumnText(0),   r.ColumnDouble(1), r.ColumnDouble(2),
                           r.ColumnDouble(3), r.ColumnDouble(4), r.ColumnInt(5)};
}

constexpr const char* kCalibrationColumns =
    "seq, tracker_id, calibration_id, version, created_ns, received_ns, model, values_f64, "
    "covariance_f64, estimated_mask, report_json, rank, condition_number, sightings_used";

CalibrationRow CalibrationFrom(const sqlite::Statement& s) {
  CalibrationRow row;
  row.seq = s.ColumnInt(0);
  msg::PublishedCalibration& p = row.published;
  p.calibration.tracker_id = s.ColumnText(1);
  p.calibration.calibration_id = s.ColumnText(2);
  p.version = s.ColumnInt(3);
  p.created_ns = s.ColumnInt(4);
  row.received_ns = s.ColumnInt(5);
  p.calibration.model = AttitudeModelFromName(s.ColumnText(6)).value_or(AttitudeModel::kTilt);
  double values[kParamCount];
  if (!s.ColumnDoubles(7, values, kParamCount)) std::memset(values, 0, sizeof values);
  for (int i = 0; i < kParamCount; ++i) p.calibration.values(i) = values[i];
  ColumnMatrix(s, 8, &p.calibration.covariance);
  p.calibration.estimated = static_cast<ParamMask>(s.ColumnInt(9));
  p.report_json = s.ColumnText(10);
  p.rank = static_cast<int>(s.ColumnInt(11));
  p.condition_number = s.ColumnDouble(12);
  p.sightings_used = static_cast<std::uint32_t>(s.ColumnInt(13));
  return row;
}

// The one calibration row the statement selects, if any.
Result<std::optional<CalibrationRow>> OneCalibration(sqlite::Statement& s) {
  LDST_ASSIGN_OR_RETURN(const bool found, s.Step());
  if (!found) return std::optional<CalibrationRow>();
  return std::optional<CalibrationRow>(CalibrationFrom(s));
}

}  // namespace

// ---- Reference points ------------------------------------------------------------------------

Result<bool> Store::InsertReferencePoint(const ReferencePointRow& row) {
  return db_->Write([&](sqlite::Database& w) -> Result<bool> {
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        w.Prepare(std::string("INSERT INTO reference_points (") + kReferenceColumns +
                  ") VALUES (?1, ?2, ?3, ?4, ?5, ?6) ON CONFLICT (reference_id) DO NOTHING"));
    s.Bind(1, row.reference_id).Bind(2, row.lat_deg).Bind(3, row.lon_deg).Bind(4, row.height_m);
    s.Bind(5, row.sigma_m).Bind(6, row.create_ns);
    LDST_RETURN_IF_ERROR(s.Run());  // autocommit: committed on return
    return w.Changes() == 1;
  });
}

Result<std::optional<ReferencePointRow>> Store::GetReferencePoint(const std::string& id) {
  return db_->Read([&](sqlite::Database& r) -> Result<std::optional<ReferencePointRow>> {
    LDST_ASSIGN_OR_RETURN(sqlite::Statement s,
                          r.Prepare(std::string("SELECT ") + kReferenceColumns +
                                    " FROM reference_points WHERE reference_id = ?1"));
    s.Bind(1, id);
    LDST_ASSIGN_OR_RETURN(const bool found, s.Step());
    if (!found) return std::optional<ReferencePointRow>();
    return std::optional<ReferencePointRow>(ReferencePointFrom(s));
  });
}

Result<std::vector<ReferencePointRow>> Store::ListReferencePoints(const std::string& after_id,
                                                                  int limit) {
  return db_->Read([&](sqlite::Database& r) -> Result<std::vector<ReferencePointRow>> {
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        r.Prepare(std::string("SELECT ") + kReferenceColumns +
                  " FROM reference_points WHERE reference_id > ?1 ORDER BY reference_id LIMIT ?2"));
    s.Bind(1, after_id).Bind(2, static_cast<std::int64_t>(limit));
    return s.Rows(ReferencePointFrom);
  });
}

Result<bool> Store::DeleteReferencePoint(const std::string& id) {
  return db_->Write([&](sqlite::Database& w) -> Result<bool> {
    LDST_ASSIGN_OR_RETURN(sqlite::Statement s,
                          w.Prepare("DELETE FROM reference_points WHERE reference_id = ?1"));
    s.Bind(1, id);
    LDST_RETURN_IF_ERROR(s.Run());
    return w.Changes() == 1;
  });
}

// ---- Calibrations and trackers ---------------------------------------------------------------

Result<bool> Store::RecordCalibration(const msg::PublishedCalibration& p,
                                      std::int64_t received_ns) {
  return db_->Write([&](sqlite::Database& w) -> Result<bool> {
    LDST_ASSIGN_OR_RETURN(sqlite::Transaction tx, sqlite::Transaction::Begin(w));
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        w.Prepare("INSERT INTO calibrations (tracker_id, calibration_id, version, created_ns, "
                  "received_ns, model, values_f64, covariance_f64, estimated_mask, report_json, "
                  "rank, condition_number, sightings_used) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
                  "?8, ?9, ?10, ?11, ?12, ?13) ON CONFLICT (tracker_id, version, calibration_id) "
                  "DO NOTHING"));
    double values[kParamCount];
    double covariance[kParamCount * kParamCount];
    for (int i = 0; i < kParamCount; ++i) values[i] = p.calibration.values(i);
    msg::ToRowMajor(p.calibration.covariance, covariance);
    s.Bind(1, p.calibration.tracker_id).Bind(2, p.calibration.calibration_id).Bind(3, p.version);
    s.Bind(4, p.created_ns).Bind(5, received_ns).Bind(6, AttitudeModelName(p.calibration.model));
    s.BindDoubles(7, values, kParamCount);
    s.BindDoubles(8, covariance, std::size(covariance));
    s.Bind(9, static_cast<std::int64_t>(p.calibration.estimated)).Bind(10, p.report_json);
    s.Bind(11, static_cast<std::int64_t>(p.rank)).Bind(12, p.condition_number);
    s.Bind(13, static_cast<std::int64_t>(p.sightings_used));
    LDST_RETURN_IF_ERROR(s.Run());
    const bool inserted = w.Changes() == 1;
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement t,
        w.Prepare("INSERT INTO trackers (tracker_id, last_seen_ns, current_calibration_id, "
                  "current_version) VALUES (?1, 0, ?2, ?3) ON CONFLICT (tracker_id) DO UPDATE SET "
                  "current_calibration_id = excluded.current_calibration_id, "
                  "current_version = excluded.current_version"));
    t.Bind(1, p.calibration.tracker_id).Bind(2, p.calibration.calibration_id).Bind(3, p.version);
    LDST_RETURN_IF_ERROR(t.Run());
    LDST_RETURN_IF_ERROR(tx.Commit());
    return inserted;
  });
}

Result<std::optional<CalibrationRow>> Store::GetCalibrationVersion(
    const std::string& tracker_id, const std::string& calibration_id, std::int64_t version) {
  return db_->Read([&](sqlite::Database& r) -> Result<std::optional<CalibrationRow>> {
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        r.Prepare(std::string("SELECT ") + kCalibrationColumns +
                  " FROM calibrations WHERE tracker_id = ?1 AND calibration_id = ?2 AND "
                  "version = ?3"));
    s.Bind(1, tracker_id).Bind(2, calibration_id).Bind(3, version);
    return OneCalibration(s);
  });
}

Result<std::optional<CalibrationRow>> Store::GetCalibration(const std::string& tracker_id,
                                                            const std::string& calibration_id) {
  return db_->Read([&](sqlite::Database& r) -> Result<std::optional<CalibrationRow>> {
    LDST_ASSIGN_OR_RETURN(sqlite::Statement s,
                          r.Prepare(std::string("SELECT ") + kCalibrationColumns +
                                    " FROM calibrations WHERE tracker_id = ?1 AND calibration_id "
                                    "= ?2 ORDER BY version DESC, seq DESC LIMIT 1"));
    s.Bind(1, tracker_id).Bind(2, calibration_id);
    return OneCalibration(s);
  });
}

Result<std::vector<CalibrationRow>> Store::ListCalibrations(const std::string& tracker_id,
                                                            bool has_after,
                                                            std::int64_t after_version,
                                                            std::int64_t after_seq, int limit) {
  return db_->Read([&](sqlite::Database& r) -> Result<std::vector<CalibrationRow>> {
    LDST_ASSIGN_OR_RETURN(
        sqlite::Statement s,
        r.Prepare(std::string("SELECT ") + kCalibrationColumns +
                  " FROM calibrations WHERE tracker_id = ?1 AND (?2 = 0 OR version < ?3 OR "
                  "(version = ?3 AND seq < ?4)) ORDER BY version DESC, seq DESC LIMIT ?5"));
    s.Bind(1, tracker_id).Bind(2, static_cast<std::int64_t>(has_after ? 1 : 0));
    s.Bind(3, after_version).Bind(4, after_seq).Bind(5, static_cast<std::int64_t>(limit));
    return s.Rows(CalibrationFrom);
  });
}

Result<std::vector<TrackerRow>> Store::LoadTrackers() {
  return db_->Read([&](sqlite::Database& r) -> Result<std::vector<TrackerRow>> {
    LDST_ASSIGN_OR_RETURN(sqlite::Statement s,
                          r.Prepare("SELECT tracker_id, last_seen_ns, current_calibration_id, "
                                    "current_version FROM trackers ORDER BY tracker_id"));
    return s.Rows([](const sqlite::Statement& t) {
      return TrackerRow{t.ColumnText(0), t.ColumnInt(1), t.ColumnText(2), t.ColumnInt(3)};
    });
  });
}

}  // namespace ldst::gateway
