// The gateway store's schema and its migrations (store_schema.hpp).
#include "gateway/store_schema.hpp"

#include <utility>
#include <vector>

#include <google/protobuf/util/json_util.h>

#include "base/status_macros.hpp"
#include "ldst/v1/ldst.pb.h"

namespace ldst::gateway {
namespace {

// Schema version 7 (1; + positions_once and position_gaps = 2; + audit_records = 3;
// + network_calibration_runs = 4; + pending_gaps = 5; the two run tables made one,
// calibration_runs with its kind = 6; a network run's result as protobuf, result_pb = 7). Times:
// UTC ns since the Unix epoch. Doubles in BLOBs: native (little-endian x86-64) IEEE-754, row-major
// (messages/row_major.hpp).
constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS reference_points (
  reference_id TEXT PRIMARY KEY,
  lat_deg REAL NOT NULL,
  lon_deg REAL NOT NULL,
  height_m REAL NOT NULL,
  sigma_m REAL NOT NULL,
  create_ns INTEGER NOT NULL
) WITHOUT ROWID;

CREATE TABLE IF NOT EXISTS trackers (
  tracker_id TEXT PRIMARY KEY,
  last_seen_ns INTEGER NOT NULL DEFAULT 0,
  current_calibration_id TEXT NOT NULL DEFAULT '',
  current_version INTEGER NOT NULL DEFAULT 0
) WITHOUT ROWID;

CREATE TABLE IF NOT EXISTS calibrations (
  seq INTEGER PRIMARY KEY,
  tracker_id TEXT NOT NULL,
  calibration_id TEXT NOT NULL,
  version INTEGER NOT NULL,
  created_ns INTEGER NOT NULL,
  received_ns INTEGER NOT NULL,
  model TEXT NOT NULL,
  values_f64 BLOB NOT NULL,
  covariance_f64 BLOB NOT NULL,
  estimated_mask INTEGER NOT NULL,
  report_json TEXT NOT NULL,
  rank INTEGER NOT NULL,
  condition_number REAL NOT NULL,
  sightings_used INTEGER NOT NULL,
  UNIQUE (tracker_id, version, calibration_id)
);
CREATE INDEX IF NOT EXISTS calibrations_by_id ON calibrations (tracker_id, calibration_id, version);

-- Calibration runs of both kinds (schema 6; before it, network runs had a table of their own,
-- network_calibration_runs). kind: 'single' (trackers/{t}/calibrationRuns/{run}: tracker_id is
-- the tracker, tracker_ids '[]') or 'network' (networkCalibrationRuns/{run}: tracker_ids the
-- JSON array of its trackers, tracker_id ''). state: RunStateName. model: AttitudeModelName.
-- result_json: a single run's CalibrationReply.result as received, '' for a network run.
-- result_pb (schema 7): a network run's result, a serialized ldst.v1.NetworkCalibrationRun
-- holding results, targets, report, undetermined; x'' for a single run or no result.
CREATE TABLE IF NOT EXISTS calibration_runs (
  seq INTEGER PRIMARY KEY,
  run_id TEXT NOT NULL UNIQUE,
  kind TEXT NOT NULL,
  tracker_id TEXT NOT NULL,
  tracker_ids TEXT NOT NULL,
  model TEXT NOT NULL,
  params_json TEXT NOT NULL,
  window_start_ns INTEGER NOT NULL,
  window_end_ns INTEGER NOT NULL,
  collect_count INTEGER NOT NULL,
  timeout_ms INTEGER NOT NULL,
  state TEXT NOT NULL,
  sightings_collected INTEGER NOT NULL,
  sightings_needed INTEGER NOT NULL,
  calibration_id TEXT NOT NULL,
  error_code INTEGER NOT NULL,
  error_message TEXT NOT NULL,
  result_json TEXT NOT NULL,
  create_ns INTEGER NOT NULL,
  update_ns INTEGER NOT NULL,
  result_pb BLOB NOT NULL DEFAULT x''
);
CREATE INDEX IF NOT EXISTS calibration_runs_by_tracker ON calibration_runs (kind, tracker_id, seq);
CREATE INDEX IF NOT EXISTS calibration_runs_by_state ON calibration_runs (state);

CREATE TABLE IF NOT EXISTS target_positions (
  id INTEGER PRIMARY KEY,
  tracker_id TEXT NOT NULL,
  target_id TEXT NOT NULL,
  stamp_ns INTEGER NOT NULL,
  lat_deg REAL NOT NULL,
  lon_deg REAL NOT NULL,
  height_m REAL NOT NULL,
  ecef_x_m REAL NOT NULL,
  ecef_y_m REAL NOT NULL,
  ecef_z_m REAL NOT NULL,
  cov_enu_m2 BLOB NOT NULL,
  calibration_id TEXT NOT NULL,
  calibration_version INTEGER NOT NULL,
  flags INTEGER NOT NULL,
  observation_sequence INTEGER NOT NULL
);
CREATE INDEX IF NOT EXISTS positions_by_tracker_time ON target_positions (tracker_id, stamp_ns);
CREATE INDEX IF NOT EXISTS positions_by_target_time
  ON target_positions (tracker_id, target_id, stamp_ns);
-- Each position once: a replayed TargetPosition (transient-local history after a restart) is
-- the same row again and is ignored (INSERT OR IGNORE).
CREATE UNIQUE INDEX IF NOT EXISTS positions_once
  ON target_positions (tracker_id, observation_sequence, stamp_ns, calibration_id,
                       calibration_version);

-- Positions published but never stored (past the positioning replay window): one row per gap.
CREATE TABLE IF NOT EXISTS position_gaps (
  id INTEGER PRIMARY KEY,
  tracker_id TEXT NOT NULL,
  start_ns INTEGER NOT NULL,
  end_ns INTEGER NOT NULL,
  last_stored_sequence INTEGER NOT NULL,
  next_sequence INTEGER NOT NULL,
  lost_sequence INTEGER NOT NULL,
  detect_ns INTEGER NOT NULL
);
CREATE INDEX IF NOT EXISTS gaps_by_tracker ON position_gaps (tracker_id, id);
-- Schema 5: predecessors gap detection still waits for (gaps.hpp), written before the position
-- that named them is queued, so a gateway killed before it settled them settles them after
-- its restart. A row leaves when its predecessor turns up or its gap is recorded.
CREATE TABLE IF NOT EXISTS pending_gaps (
  tracker_id TEXT NOT NULL,
  lost_sequence INTEGER NOT NULL,
  next_sequence INTEGER NOT NULL,
  next_stamp_ns INTEGER NOT NULL,
  PRIMARY KEY (tracker_id, lost_sequence)
);

-- One row per state-changing API call (store_audit.cpp), append only.
CREATE TABLE IF NOT EXISTS audit_records (
  id INTEGER PRIMARY KEY,
  time_ns INTEGER NOT NULL,
  identity TEXT NOT NULL,
  identity_source TEXT NOT NULL,
  role TEXT NOT NULL,
  method TEXT NOT NULL,
  resource TEXT NOT NULL,
  status_code INTEGER NOT NULL,
  status_message TEXT NOT NULL
);
)sql";

// Version 1 -> 2: duplicates (none should exist) go before the unique index is created.
constexpr const char* kDedupePositions =
    "DELETE FROM target_positions WHERE id NOT IN (SELECT min(id) FROM target_positions GROUP BY "
    "tracker_id, observation_sequence, stamp_ns, calibration_id, calibration_version)";

// The columns a run row of versions 1 to 5 has under the same name in version 6.
constexpr const char* kRunColumnsKept =
    "model, params_json, window_start_ns, window_end_ns, collect_count, timeout_ms, state, "
    "sightings_collected, sightings_needed, calibration_id, error_code, error_message, "
    "result_json, create_ns, update_ns";

// PRAGMA application_id 'LDSG'; files of schemas 1 and 2 (before the id) are known by
// target_positions.
const sqlite::StoreIdentity kIdentity{
    "gateway store", 0x4C445347, {1, 2, 3, 4, 5, 6, kStoreSchemaVersion}, "target_positions"};

Result<std::int64_t> UserVersion(sqlite::Database& db) {
  LDST_ASSIGN_OR_RETURN(sqlite::Statement pragma, db.Prepare("PRAGMA user_version"));
  LDST_ASSIGN_OR_RETURN(const bool row, pragma.Step());
  return row ? pragma.ColumnInt(0) : 0;
}

Result<bool> HasTable(sqlite::Database& db, std::string_view table) {
  LDST_ASSIGN_OR_RETURN(
      sqlite::Statement s,
      db.Prepare("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?1"));
  s.Bind(1, table);
  return s.Step();
}

// Copies the rows of a run table of versions 1 to 5 into calibration_runs as runs of `kind`, in
// their order: `from_columns` (of `from`) go into `into_columns`, then the columns kept.
Status CopyRuns(sqlite::Database& db, const std::string& from, std::string_view kind,
                const std::string& into_columns, const std::string& from_columns) {
  LDST_ASSIGN_OR_RETURN(sqlite::Statement copy,
                        db.Prepare("INSERT INTO calibration_runs (" + into_columns + ", kind, " +
                                   kRunColumnsKept + ") SELECT " + from_columns + ", ?1, " +
                                   kRunColumnsKept + " FROM " + from + " ORDER BY seq"));
  copy.Bind(1, kind);
  return copy.Run();
}

// Versions 1 to 5 -> 6: kSchema creates what is missing (every statement is IF NOT EXISTS)
// after the run tables of before version 6 are set aside; their rows are copied into
// calibration_runs, the single runs with their seq, the network runs after them in their
// order, and the old tables dropped.
Status MergeRunTables(sqlite::Database& db, std::int64_t from) {
  if (from == 1) LDST_RETURN_IF_ERROR(db.Exec(kDedupePositions));
  LDST_RETURN_IF_ERROR(db.Exec("ALTER TABLE calibration_runs RENAME TO calibration_runs_v5"));
  LDST_RETURN_IF_ERROR(db.Exec(kSchema));
  LDST_RETURN_IF_ERROR(CopyRuns(db, "calibration_runs_v5", kSingleRunKind,
                                "seq, run_id, tracker_id, tracker_ids",
                                "seq, run_id, tracker_id, '[]'"));
  LDST_ASSIGN_OR_RETURN(const bool network, HasTable(db, "network_calibration_runs"));
  if (network) {
    LDST_RETURN_IF_ERROR(CopyRuns(db, "network_calibration_runs", kNetworkRunKind,
                                  "run_id, tracker_id, tracker_ids", "run_id, '', tracker_ids"));
    LDST_RETURN_IF_ERROR(db.Exec("DROP TABLE network_calibration_runs"));
  }
  return db.Exec("DROP TABLE calibration_runs_v5");
}

// Versions 1 to 6 -> 7: each network run's result JSON (a ldst.v1.NetworkCalibrationRun in
// protobuf's JSON mapping) becomes result_pb, and its result_json ''. A result that does not
// parse was served as no result before, and is none after.
Status NetworkResultsToProto(sqlite::Database& db) {
  LDST_ASSIGN_OR_RETURN(sqlite::Statement select,
                        db.Prepare("SELECT seq, result_json FROM calibration_runs WHERE kind = ?1 "
                                   "AND result_json <> ''"));
  select.Bind(1, kNetworkRunKind);
  using SeqJson = std::pair<std::int64_t, std::string>;
  LDST_ASSIGN_OR_RETURN(const std::vector<SeqJson> rows,
                        select.Rows([](const sqlite::Statement& s) {
                          return SeqJson(s.ColumnInt(0), s.ColumnText(1));
                        }));
  for (const auto& [seq, json] : rows) {
    v1::NetworkCalibrationRun result;
    std::string bytes;
    if (google::protobuf::util::JsonStringToMessage(json, &result).ok())
      bytes = result.SerializeAsString();
    LDST_ASSIGN_OR_RETURN(sqlite::Statement update,
                          db.Prepare("UPDATE calibration_runs SET result_pb = ?1, result_json = "
                                     "'' WHERE seq = ?2"));
    update.BindBlob(1, bytes.data(), bytes.size()).Bind(2, seq);
    LDST_RETURN_IF_ERROR(update.Run());
  }
  return Status::Ok();
}

// Versions 1 to 6 -> 7, in one transaction.
Status Migrate(sqlite::Database& db, std::int64_t from) {
  LDST_ASSIGN_OR_RETURN(sqlite::Transaction tx, sqlite::Transaction::Begin(db));
  if (from < 6) {
    LDST_RETURN_IF_ERROR(MergeRunTables(db, from));
  } else {
    LDST_RETURN_IF_ERROR(
        db.Exec("ALTER TABLE calibration_runs ADD COLUMN result_pb BLOB NOT NULL DEFAULT x''"));
  }
  LDST_RETURN_IF_ERROR(NetworkResultsToProto(db));
  LDST_RETURN_IF_ERROR(db.Exec("PRAGMA user_version = " + std::to_string(kStoreSchemaVersion)));
  return tx.Commit();
}

}  // namespace

Result<sqlite::Database> OpenStoreFile(const std::string& path, std::int64_t max_pages) {
  LDST_RETURN_IF_ERROR(sqlite::CheckStoreFile(path, kIdentity));
  LDST_ASSIGN_OR_RETURN(sqlite::Database db,
                        sqlite::Database::Open(path, /*durable=*/true, max_pages));
  LDST_ASSIGN_OR_RETURN(const std::int64_t found, UserVersion(db));
  if (found >= 1 && found < kStoreSchemaVersion) LDST_RETURN_IF_ERROR(Migrate(db, found));
  LDST_RETURN_IF_ERROR(db.ApplySchema(kSchema, kStoreSchemaVersion, kIdentity.application_id));
  return db;
}

}  // namespace ldst::gateway
