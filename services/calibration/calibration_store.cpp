#include "calibration_store.hpp"

#include <cstring>

namespace ldst::calibration {
namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS reference_sightings (
  id                INTEGER PRIMARY KEY,
  tracker_id        TEXT    NOT NULL,
  stamp_ns          INTEGER NOT NULL,  -- UTC ns since the Unix epoch (Observation.stamp_ns)
  sequence          INTEGER NOT NULL,  -- Observation.sequence
  reference_id      TEXT    NOT NULL,
  target_id         TEXT    NOT NULL,
  lat_deg           REAL    NOT NULL,  -- observer, WGS-84
  lon_deg           REAL    NOT NULL,
  height_m          REAL    NOT NULL,  -- above the ellipsoid
  heading_rad       REAL    NOT NULL,  -- INS readings
  pitch_rad         REAL    NOT NULL,
  roll_rad          REAL    NOT NULL,
  range_m           REAL    NOT NULL,  -- LDS reading
  sigma_position_m  REAL    NOT NULL,
  sigma_heading_rad REAL    NOT NULL,
  sigma_pitch_rad   REAL    NOT NULL,
  sigma_roll_rad    REAL    NOT NULL,
  sigma_range_m     REAL    NOT NULL,
  received_ns       INTEGER NOT NULL,  -- when the service stored it, UTC ns
  UNIQUE (tracker_id, stamp_ns, reference_id, sequence)
);
CREATE INDEX IF NOT EXISTS reference_sightings_by_time
  ON reference_sightings (tracker_id, stamp_ns);
CREATE TABLE IF NOT EXISTS common_target_sightings (
  id                INTEGER PRIMARY KEY,
  tracker_id        TEXT    NOT NULL,
  stamp_ns          INTEGER NOT NULL,  -- UTC ns since the Unix epoch (Observation.stamp_ns)
  sequence          INTEGER NOT NULL,  -- Observation.sequence
  reference_id      TEXT    NOT NULL,  -- always '' (kept for one row layout with the above)
  target_id         TEXT    NOT NULL,  -- the common target (OBS_COMMON_TARGET)
  lat_deg           REAL    NOT NULL,
  lon_deg           REAL    NOT NULL,
  height_m          REAL    NOT NULL,
  heading_rad       REAL    NOT NULL,
  pitch_rad         REAL    NOT NULL,
  roll_rad          REAL    NOT NULL,
  range_m           REAL    NOT NULL,
  sigma_position_m  REAL    NOT NULL,
  sigma_heading_rad REAL    NOT NULL,
  sigma_pitch_rad   REAL    NOT NULL,
  sigma_roll_rad    REAL    NOT NULL,
  sigma_range_m     REAL    NOT NULL,
  received_ns       INTEGER NOT NULL,
  UNIQUE (tracker_id, stamp_ns, target_id, sequence)
);
CREATE INDEX IF NOT EXISTS common_target_sightings_by_time
  ON common_target_sightings (tracker_id, stamp_ns);
CREATE TABLE IF NOT EXISTS reference_points (
  reference_id TEXT PRIMARY KEY,
  lat_deg      REAL    NOT NULL,
  lon_deg      REAL    NOT NULL,
  height_m     REAL    NOT NULL,
  sigma_m      REAL    NOT NULL,
  deleted      INTEGER NOT NULL,       -- 1 = removed from the catalog
  updated_ns   INTEGER NOT NULL
);
CREATE TABLE IF NOT EXISTS calibrations (
  tracker_id         TEXT    NOT NULL,
  version            INTEGER NOT NULL,
  calibration_id     TEXT    NOT NULL,
  model              TEXT    NOT NULL,
  created_ns         INTEGER NOT NULL,
  values_f64         BLOB    NOT NULL,  -- 14 little-endian doubles, CAL_* order
  covariance_f64     BLOB    NOT NULL,  -- 196 doubles, the symmetric 14x14 matrix
  estimated_mask     INTEGER NOT NULL,
  rank               INTEGER NOT NULL,
  condition_number   REAL    NOT NULL,
  sightings_used     INTEGER NOT NULL,
  observability_json TEXT    NOT NULL,  -- CalibrationParameters.observability_report
  report_json        TEXT    NOT NULL,  -- the reply's result (cal.json plus "version")
  source             TEXT    NOT NULL,  -- request | activate | continuous
  request_id         TEXT    NOT NULL,
  stored_ns          INTEGER NOT NULL,
  PRIMARY KEY (tracker_id, version)
);
CREATE INDEX IF NOT EXISTS calibrations_by_id ON calibrations (tracker_id, calibration_id);
CREATE TABLE IF NOT EXISTS current_calibrations (
  tracker_id TEXT PRIMARY KEY,
  version    INTEGER NOT NULL,
  updated_ns INTEGER NOT NULL,
  FOREIGN KEY (tracker_id, version) REFERENCES calibrations (tracker_id, version)
);
)sql";

// Version 1 still: the common-target table was added with CREATE TABLE IF NOT EXISTS, which a
// version-1 file gets on its next open.
constexpr int kSchemaVersion = 1;

std::string TableOf(SightingKind kind) {
  return kind == SightingKind::kCommonTarget ? "common_target_sightings" : "reference_sightings";
}

}  // namespace

const char* CalibrationStore::Schema() { return kSchema; }

Result<CalibrationStore> CalibrationStore::Open(const std::string& path) {
  // PRAGMA application_id 'LDSC'; files from before the id are known by reference_sightings.
  const sqlite::StoreIdentity identity{
      "calibration store", 0x4C445343, {kSchemaVersion}, "reference_sightings"};
  if (Status s = sqlite::CheckStoreFile(path, identity); !s.ok()) return s;
  Result<sqlite::Database> db = sqlite::Database::Open(path, /*durable=*/true);
  if (!db.ok()) return db.status();
  if (Status s = db->ApplySchema(kSchema, kSchemaVersion, identity.application_id); !s.ok())
    return s;
  return CalibrationStore(std::move(db).value());
}

Result<std::int64_t> CalibrationStore::AddSightings(const std::vector<StoredSighting>& sightings,
                                                    std::int64_t received_ns, SightingKind kind) {
  if (sightings.empty()) return std::int64_t{0};
  Result<sqlite::Transaction> tx = sqlite::Transaction::Begin(db_);
  if (!tx.ok()) return tx.status();
  Result<sqlite::Statement> insert = db_.Prepare(
      "INSERT OR IGNORE INTO " + TableOf(kind) +
      " (tracker_id, stamp_ns, sequence, reference_id, "
      "target_id, lat_deg, lon_deg, height_m, heading_rad, pitch_rad, roll_rad, range_m, "
      "sigma_position_m, sigma_heading_rad, sigma_pitch_rad, sigma_roll_rad, sigma_range_m, "
      "received_ns) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  if (!insert.ok()) return insert.status();
  std::int64_t added = 0;
  for (const StoredSighting& s : sightings) {
    const Observation& o = s.observation;
    insert->Bind(1, o.tracker_id)
        .Bind(2, s.stamp_ns)
        .Bind(3, static_cast<std::int64_t>(s.sequence))
        .Bind(4, o.reference_id.value_or(""))
        .Bind(5, o.target_id.value_or(""))
        .Bind(6, o.observer.lat_deg)
        .Bind(7, o.observer.lon_deg)
        .Bind(8, o.observer.height_m)
        .Bind(9, o.attitude.heading_rad)
        .Bind(10, o.attitude.pitch_rad)
        .Bind(11, o.attitude.roll_rad)
        .Bind(12, o.range_m)
        .Bind(13, o.sigma.position_m)
        .Bind(14, o.sigma.heading_rad)
        .Bind(15, o.sigma.pitch_rad)
        .Bind(16, o.sigma.roll_rad)
        .Bind(17, o.sigma.range_m)
        .Bind(18, received_ns);
    if (Status st = insert->Run(); !st.ok()) return st;
    added += db_.Changes();
  }
  if (Status st = tx->Commit(); !st.ok()) return st;
  return added;
}

Result<std::vector<StoredSighting>> CalibrationStore::Sightings(const std::string& tracker_id,
                                                                std::int64_t start_ns,
                                                                std::int64_t end_ns,
                                                                std::int64_t limit,
                                                                SightingKind kind) {
  Result<sqlite::Statement> query = db_.Prepare(
      "SELECT stamp_ns, sequence, reference_id, target_id, lat_deg, lon_deg, height_m, "
      "heading_rad, "
      "pitch_rad, roll_rad, range_m, sigma_position_m, sigma_heading_rad, sigma_pitch_rad, "
      "sigma_roll_rad, sigma_range_m FROM " +
      TableOf(kind) +
      " WHERE tracker_id = ? AND stamp_ns >= ? AND stamp_ns < ? ORDER BY stamp_ns, sequence LIMIT "
      "?");
  if (!query.ok()) return query.status();
  query->Bind(1, tracker_id).Bind(2, start_ns).Bind(3, end_ns).Bind(4, limit);
  std::vector<StoredSighting> out;
  if (Status st = query->ForEachRow([&](const sqlite::Statement& r) -> Status {
        StoredSighting s;
        s.stamp_ns = r.ColumnInt(0);
        s.sequence = static_cast<std::uint64_t>(r.ColumnInt(1));
        Observation& o = s.observation;
        o.stamp_s = static_cast<double>(s.stamp_ns) * 1e-9;
        o.tracker_id = tracker_id;
        if (std::string ref = r.ColumnText(2); !ref.empty()) o.reference_id = std::move(ref);
        o.common_target = kind == SightingKind::kCommonTarget;
        if (std::string target = r.ColumnText(3); !target.empty()) o.target_id = std::move(target);
        o.observer = {r.ColumnDouble(4), r.ColumnDouble(5), r.ColumnDouble(6)};
        o.attitude = {r.ColumnDouble(7), r.ColumnDouble(8), r.ColumnDouble(9)};
        o.range_m = r.ColumnDouble(10);
        o.sigma = {r.ColumnDouble(11), r.ColumnDouble(12), r.ColumnDouble(13), r.ColumnDouble(14),
                   r.ColumnDouble(15)};
        out.push_back(std::move(s));
        return Status::Ok();
      });
      !st.ok())
    return st;
  return out;
}

Result<std::int64_t> CalibrationStore::CountSightings(const std::string& tracker_id,
                                                      SightingKind kind) {
  const std::string count = "SELECT count(*) FROM " + TableOf(kind);
  Result<sqlite::Statement> query =
      tracker_id.empty() ? db_.Prepare(count) : db_.Prepare(count + " WHERE tracker_id = ?");
  if (!query.ok()) return query.status();
  if (!tracker_id.empty()) query->Bind(1, tracker_id);
  Result<bool> row = query->Step();
  if (!row.ok()) return row.status();
  return *row ? query->ColumnInt(0) : std::int64_t{0};
}

Status CalibrationStore::PutReference(const ReferencePoint& point, bool deleted,
                                      std::int64_t updated_ns) {
  Result<sqlite::Statement> upsert = db_.Prepare(
      "INSERT INTO reference_points (reference_id, lat_deg, lon_deg, height_m, sigma_m, deleted, "
      "updated_ns) VALUES (?,?,?,?,?,?,?) ON CONFLICT (reference_id) DO UPDATE SET "
      "lat_deg = excluded.lat_deg, lon_deg = excluded.lon_deg, height_m = excluded.height_m, "
      "sigma_m = excluded.sigma_m, deleted = excluded.deleted, updated_ns = excluded.updated_ns");
  if (!upsert.ok()) return upsert.status();
  upsert->Bind(1, point.reference_id)
      .Bind(2, point.position.lat_deg)
      .Bind(3, point.position.lon_deg)
      .Bind(4, point.position.height_m)
      .Bind(5, point.sigma_m)
      .Bind(6, static_cast<std::int64_t>(deleted ? 1 : 0))
      .Bind(7, updated_ns);
  return upsert->Run();
}

Result<std::vector<ReferencePoint>> CalibrationStore::References() {
  Result<sqlite::Statement> query = db_.Prepare(
      "SELECT reference_id, lat_deg, lon_deg, height_m, sigma_m FROM reference_points "
      "WHERE deleted = 0 ORDER BY reference_id");
  if (!query.ok()) return query.status();
  std::vector<ReferencePoint> out;
  if (Status st = query->ForEachRow([&](const sqlite::Statement& r) -> Status {
        out.push_back({r.ColumnText(0),
                       {r.ColumnDouble(1), r.ColumnDouble(2), r.ColumnDouble(3)},
                       r.ColumnDouble(4)});
        return Status::Ok();
      });
      !st.ok())
    return st;
  return out;
}

Result<std::int64_t> CalibrationStore::NextVersion(const std::string& tracker_id) {
  Result<sqlite::Statement> query =
      db_.Prepare("SELECT coalesce(max(version), 0) + 1 FROM calibrations WHERE tracker_id = ?");
  if (!query.ok()) return query.status();
  query->Bind(1, tracker_id);
  Result<bool> row = query->Step();
  if (!row.ok()) return row.status();
  return *row ? query->ColumnInt(0) : std::int64_t{1};
}

Status CalibrationStore::AddCurrentCalibration(const StoredCalibration& c) {
  return AddCurrentCalibrations({c});
}

Status CalibrationStore::AddCurrentCalibrations(const std::vector<StoredCalibration>& all) {
  Result<sqlite::Transaction> tx = sqlite::Transaction::Begin(db_);
  if (!tx.ok()) return tx.status();
  for (const StoredCalibration& c : all) {
    if (Status s = InsertCurrent(c); !s.ok()) return s;  // the transaction rolls back
  }
  return tx->Commit();
}

Status CalibrationStore::InsertCurrent(const StoredCalibration& c) {
  const msg::PublishedCalibration& p = c.published;
  Result<sqlite::Statement> insert = db_.Prepare(
      "INSERT INTO calibrations (tracker_id, version, calibration_id, model, created_ns, "
      "values_f64, "
      "covariance_f64, estimated_mask, rank, condition_number, sightings_used, observability_json, "
      "report_json, source, request_id, stored_ns) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  if (!insert.ok()) return insert.status();
  insert->Bind(1, p.calibration.tracker_id)
      .Bind(2, p.version)
      .Bind(3, p.calibration.calibration_id)
      .Bind(4, AttitudeModelName(p.calibration.model))
      .Bind(5, p.created_ns)
      .BindDoubles(6, p.calibration.values.data(), kParamCount)
      .BindDoubles(7, p.calibration.covariance.data(), std::size_t{kParamCount} * kParamCount)
      .Bind(8, static_cast<std::int64_t>(p.calibration.estimated))
      .Bind(9, static_cast<std::int64_t>(p.rank))
      .Bind(10, p.condition_number)
      .Bind(11, static_cast<std::int64_t>(p.sightings_used))
      .Bind(12, p.report_json)
      .Bind(13, c.report_json)
      .Bind(14, c.source)
      .Bind(15, c.request_id)
      .Bind(16, msg::NowNs());
  if (Status s = insert->Run(); !s.ok()) return s;
  Result<sqlite::Statement> current = db_.Prepare(
      "INSERT INTO current_calibrations (tracker_id, version, updated_ns) VALUES (?,?,?) "
      "ON CONFLICT (tracker_id) DO UPDATE SET version = excluded.version, updated_ns = "
      "excluded.updated_ns");
  if (!current.ok()) return current.status();
  current->Bind(1, p.calibration.tracker_id).Bind(2, p.version).Bind(3, msg::NowNs());
  return current->Run();
}

Result<std::vector<StoredCalibration>> CalibrationStore::QueryCalibrations(
    const std::string& where, const std::vector<std::string>& args) {
  Result<sqlite::Statement> query = db_.Prepare(
      "SELECT c.tracker_id, c.version, c.calibration_id, c.model, c.created_ns, c.values_f64, "
      "c.covariance_f64, c.estimated_mask, c.rank, c.condition_number, c.sightings_used, "
      "c.observability_json, c.report_json, c.source, c.request_id FROM calibrations c " +
      where);
  if (!query.ok()) return query.status();
  for (std::size_t i = 0; i < args.size(); ++i) query->Bind(static_cast<int>(i + 1), args[i]);
  std::vector<StoredCalibration> out;
  if (Status st = query->ForEachRow([&](const sqlite::Statement& r) -> Status {
        StoredCalibration c;
        msg::PublishedCalibration& p = c.published;
        p.calibration.tracker_id = r.ColumnText(0);
        p.version = r.ColumnInt(1);
        p.calibration.calibration_id = r.ColumnText(2);
        const std::string model = r.ColumnText(3);
        const auto parsed = AttitudeModelFromName(model);
        if (!parsed)
          return FailedPrecondition("calibrations: unknown model \"" + model + "\" in the store");
        p.calibration.model = *parsed;
        p.created_ns = r.ColumnInt(4);
        if (!r.ColumnDoubles(5, p.calibration.values.data(), kParamCount) ||
            !r.ColumnDoubles(6, p.calibration.covariance.data(),
                             std::size_t{kParamCount} * kParamCount)) {
          return FailedPrecondition(
              "calibrations: a stored value or covariance blob has the wrong size");
        }
        p.calibration.estimated = static_cast<ParamMask>(r.ColumnInt(7));
        p.rank = static_cast<int>(r.ColumnInt(8));
        p.condition_number = r.ColumnDouble(9);
        p.sightings_used = static_cast<std::uint32_t>(r.ColumnInt(10));
        p.report_json = r.ColumnText(11);
        c.report_json = r.ColumnText(12);
        c.source = r.ColumnText(13);
        c.request_id = r.ColumnText(14);
        out.push_back(std::move(c));
        return Status::Ok();
      });
      !st.ok())
    return st;
  return out;
}

Result<std::vector<StoredCalibration>> CalibrationStore::CurrentCalibrations() {
  return QueryCalibrations(
      "JOIN current_calibrations k ON k.tracker_id = c.tracker_id AND k.version = c.version "
      "ORDER BY c.tracker_id",
      {});
}

Result<std::optional<StoredCalibration>> CalibrationStore::FindCalibration(
    const std::string& tracker_id, const std::string& calibration_id) {
  Result<std::vector<StoredCalibration>> found = QueryCalibrations(
      "WHERE c.tracker_id = ? AND c.calibration_id = ? ORDER BY c.version DESC LIMIT 1",
      {tracker_id, calibration_id});
  if (!found.ok()) return found.status();
  if (found->empty()) return std::optional<StoredCalibration>();
  return std::optional<StoredCalibration>(std::move(found->front()));
}

Result<std::vector<StoredCalibration>> CalibrationStore::Calibrations(
    const std::string& tracker_id) {
  return QueryCalibrations("WHERE c.tracker_id = ? ORDER BY c.version", {tracker_id});
}

}  // namespace ldst::calibration
