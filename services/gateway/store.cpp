// One class, the gateway's SQL: the schema, its migration and every statement are kept
// together in this file (and store_gaps.cpp, the gap records), hence its length.
#include "gateway/store.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <functional>

#include <fmt/format.h>

#include "base/config_limits.hpp"
#include "bus/strings.hpp"
#include "io/json.hpp"
#include "messages/row_major.hpp"

namespace ldst::gateway {
namespace {

// Schema version 5 (1 + positions_once and position_gaps = 2, + audit_records = 3,
// + network_calibration_runs = 4, + pending_gaps = 5; an older file is migrated at open). Times:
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

CREATE TABLE IF NOT EXISTS calibration_runs (
  seq INTEGER PRIMARY KEY,
  run_id TEXT NOT NULL UNIQUE,
  tracker_id TEXT NOT NULL,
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
  update_ns INTEGER NOT NULL
);
CREATE INDEX IF NOT EXISTS runs_by_tracker ON calibration_runs (tracker_id, seq);
CREATE INDEX IF NOT EXISTS runs_by_state ON calibration_runs (state);

-- Network calibration runs (networkCalibrationRuns/{run}), schema 4: as calibration_runs, with
-- tracker_ids (a JSON array of the trackers) for tracker_id, and result_json the run's result as
-- the JSON of a ldst.v1.NetworkCalibrationRun holding results, targets, report, undetermined.
CREATE TABLE IF NOT EXISTS network_calibration_runs (
  seq INTEGER PRIMARY KEY,
  run_id TEXT NOT NULL UNIQUE,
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
  update_ns INTEGER NOT NULL
);
CREATE INDEX IF NOT EXISTS network_runs_by_state ON network_calibration_runs (state);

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

constexpr int kSchemaVersion = 5;
// Version 1 -> 2: duplicates (none should exist) go before the unique index is created.
constexpr const char* kMigrateFrom1 =
    "DELETE FROM target_positions WHERE id NOT IN (SELECT min(id) FROM target_positions GROUP BY "
    "tracker_id, observation_sequence, stamp_ns, calibration_id, calibration_version)";
constexpr std::int64_t kPruneChunk = 20000;     // rows per DELETE
constexpr std::int64_t kPrunePassMax = 200000;  // rows per pass, so batches keep flowing

std::int64_t NowNs() { return msg::NowNs(); }

/// A stored square matrix (row-major blob); zeros when the blob has another size.
template <typename Matrix>
void MatrixFrom(const sqlite::Statement& s, int column, Matrix* m) {
  double flat[Matrix::SizeAtCompileTime];
  if (s.ColumnDoubles(column, flat, Matrix::SizeAtCompileTime))
    msg::FromRowMajor(flat, m);
  else
    m->setZero();
}

const char* kPositionColumns =
    "id, tracker_id, target_id, stamp_ns, lat_deg, lon_deg, height_m, ecef_x_m, ecef_y_m, "
    "ecef_z_m, cov_enu_m2, calibration_id, calibration_version, flags, observation_sequence";

PositionRow PositionFrom(const sqlite::Statement& s) {
  PositionRow row;
  row.id = s.ColumnInt(0);
  PositionRecord& p = row.position;
  p.tracker_id = s.ColumnText(1);
  p.target_id = s.ColumnText(2);
  p.stamp_ns = s.ColumnInt(3);
  p.lat_deg = s.ColumnDouble(4);
  p.lon_deg = s.ColumnDouble(5);
  p.height_m = s.ColumnDouble(6);
  p.ecef_m = {s.ColumnDouble(7), s.ColumnDouble(8), s.ColumnDouble(9)};
  MatrixFrom(s, 10, &p.cov_enu_m2);
  p.calibration_id = s.ColumnText(11);
  p.calibration_version = s.ColumnInt(12);
  p.flags = static_cast<std::uint32_t>(s.ColumnInt(13));
  p.observation_sequence = static_cast<std::uint64_t>(s.ColumnInt(14));
  return row;
}

const char* kCalibrationColumns =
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
  MatrixFrom(s, 8, &p.calibration.covariance);
  p.calibration.estimated = static_cast<ParamMask>(s.ColumnInt(9));
  p.report_json = s.ColumnText(10);
  p.rank = static_cast<int>(s.ColumnInt(11));
  p.condition_number = s.ColumnDouble(12);
  p.sightings_used = static_cast<std::uint32_t>(s.ColumnInt(13));
  return row;
}

// The two run tables: calibration_runs (one tracker) and network_calibration_runs.
struct RunTable {
  const char* name;
  const char* trackers;  ///< the tracker column: tracker_id, or tracker_ids (a JSON array)
};
constexpr RunTable kSingleRuns{"calibration_runs", "tracker_id"};
constexpr RunTable kNetworkRuns{"network_calibration_runs", "tracker_ids"};
const RunTable& TableOf(const RunRow& row) {
  return row.trackers.empty() ? kSingleRuns : kNetworkRuns;
}

std::string RunColumns(const RunTable& table) {
  return fmt::format(
      "seq, run_id, {}, model, params_json, window_start_ns, window_end_ns, collect_count, "
      "timeout_ms, state, sightings_collected, sightings_needed, calibration_id, error_code, "
      "error_message, result_json, create_ns, update_ns",
      table.trackers);
}

std::vector<std::string> StringList(const std::string& json) {
  std::vector<std::string> out;
  if (Result<io::JsonValue> list = io::ParseJson(json); list.ok() && list->is_array()) {
    for (const io::JsonValue& p : list->AsArray())
      if (p.is_string()) out.push_back(p.AsString());
  }
  return out;
}

RunRow RunFrom(const sqlite::Statement& s, const RunTable& table) {
  RunRow row;
  row.seq = s.ColumnInt(0);
  row.run_id = s.ColumnText(1);
  if (&table == &kNetworkRuns)
    row.trackers = StringList(s.ColumnText(2));
  else
    row.tracker_id = s.ColumnText(2);
  row.model = s.ColumnText(3);
  row.params = StringList(s.ColumnText(4));
  row.window_start_ns = s.ColumnInt(5);
  row.window_end_ns = s.ColumnInt(6);
  row.collect_count = static_cast<std::uint32_t>(s.ColumnInt(7));
  row.timeout_ms = static_cast<std::uint32_t>(s.ColumnInt(8));
  row.state = RunStateFromName(s.ColumnText(9)).value_or(RunState::kFailed);
  row.sightings_collected = static_cast<std::uint32_t>(s.ColumnInt(10));
  row.sightings_needed = static_cast<std::uint32_t>(s.ColumnInt(11));
  row.calibration_id = s.ColumnText(12);
  row.error_code = static_cast<std::int32_t>(s.ColumnInt(13));
  row.error_message = s.ColumnText(14);
  row.result_json = s.ColumnText(15);
  row.create_ns = s.ColumnInt(16);
  row.update_ns = s.ColumnInt(17);
  return row;
}

// PRAGMA application_id 'LDSG'; files of schemas 1 and 2 (before the id) are known by
// target_positions.
const sqlite::StoreIdentity kIdentity{
    "gateway store", 0x4C445347, {1, 2, 3, 4, kSchemaVersion}, "target_positions"};

// Version 1, 2, 3 or 4 -> 5: kSchema creates what is missing (every statement is IF NOT EXISTS).
Status MigrateOlderVersions(sqlite::Database& db) {
  Result<sqlite::Statement> pragma = db.Prepare("PRAGMA user_version");
  if (!pragma.ok()) return pragma.status();
  Result<bool> row = pragma->Step();
  if (!row.ok()) return row.status();
  const std::int64_t found = *row ? pragma->ColumnInt(0) : 0;
  if (found < 1 || found >= kSchemaVersion) return Status::Ok();
  const std::string from1 = found == 1 ? std::string(kMigrateFrom1) + ";" : std::string();
  return db.Exec("BEGIN IMMEDIATE;" + from1 + kSchema +
                 ";PRAGMA user_version = " + std::to_string(kSchemaVersion) + "; COMMIT;");
}

std::string ParamsJson(const std::vector<std::string>& params) {
  io::JsonValue array = io::JsonValue::Array{};
  for (const std::string& p : params) array.Push(p);
  return io::WriteJson(array, 0);
}

}  // namespace

const char* RunStateName(RunState s) {
  switch (s) {
    case RunState::kPending:
      return "PENDING";
    case RunState::kCollecting:
      return "COLLECTING";
    case RunState::kRunning:
      return "RUNNING";
    case RunState::kSucceeded:
      return "SUCCEEDED";
    case RunState::kFailed:
      return "FAILED";
  }
  return "FAILED";
}

std::optional<RunState> RunStateFromName(std::string_view name) {
  for (RunState s : {RunState::kPending, RunState::kCollecting, RunState::kRunning,
                     RunState::kSucceeded, RunState::kFailed}) {
    if (name == RunStateName(s)) return s;
  }
  return std::nullopt;
}

Store::Store(StoreOptions options, sqlite::Database writer, sqlite::Database reader,
             service::Counters* counters, service::Logger* logger)
    : options_(std::move(options)),
      counters_(counters),
      logger_(logger),
      writer_(std::move(writer)),
      reader_(std::move(reader)) {}

Status ValidateStoreOptions(const StoreOptions& o) {
  if (o.flush_interval_ms <= 0 || o.flush_interval_ms > kMaxConfigDurationMs)
    return InvalidArgument("store.flush_interval_ms: must be in [1, 86400000]");
  if (o.flush_rows <= 0) return InvalidArgument("store.flush_rows: must be > 0");
  if (o.queue_max_rows < o.flush_rows)
    return InvalidArgument("store.queue_max_rows: must be >= store.flush_rows");
  if (o.retention.max_age_s < 0 || o.retention.max_age_s > kMaxConfigAgeS)
    return InvalidArgument("retention.max_age_s: must be in [0, 3153600000] (100 years)");
  if (o.retention.max_rows < 0) return InvalidArgument("retention.max_rows: must be >= 0");
  if (o.retention.prune_interval_ms <= 0 || o.retention.prune_interval_ms > kMaxConfigDurationMs)
    return InvalidArgument("retention.prune_interval_ms: must be in [1, 86400000]");
  return Status::Ok();
}

Result<std::unique_ptr<Store>> Store::Open(const StoreOptions& options, service::Counters* counters,
                                           service::Logger* logger) {
  if (Status s = ValidateStoreOptions(options); !s.ok()) return s;

  if (Status s = sqlite::CheckStoreFile(options.path, kIdentity); !s.ok()) return s;
  Result<sqlite::Database> writer = sqlite::Database::Open(options.path, /*durable=*/true);
  if (!writer.ok()) return writer.status();
  if (Status s = MigrateOlderVersions(*writer); !s.ok()) return s;
  if (Status s = writer->ApplySchema(kSchema, kSchemaVersion, kIdentity.application_id); !s.ok())
    return s;
  Result<sqlite::Database> reader = sqlite::Database::Open(options.path, /*durable=*/true);
  if (!reader.ok()) return reader.status();

  std::unique_ptr<Store> store(
      new Store(options, std::move(writer).value(), std::move(reader).value(), counters, logger));
  if (Status s = store->Prepare(); !s.ok()) return s;
  if (Status s = store->LoadCounts(); !s.ok()) return s;
  store->writer_thread_ = std::thread([raw = store.get()] { raw->WriterLoop(); });
  return store;
}

Status Store::Prepare() {
  Result<sqlite::Statement> insert = writer_.Prepare(
      "INSERT OR IGNORE INTO target_positions (tracker_id, target_id, stamp_ns, lat_deg, lon_deg, "
      "height_m, "
      "ecef_x_m, ecef_y_m, ecef_z_m, cov_enu_m2, calibration_id, calibration_version, flags, "
      "observation_sequence) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)");
  if (!insert.ok()) return insert.status();
  insert_position_ = std::move(insert).value();
  Result<sqlite::Statement> seen = writer_.Prepare(
      "INSERT INTO trackers (tracker_id, last_seen_ns) VALUES (?1, ?2) ON CONFLICT (tracker_id) "
      "DO UPDATE SET last_seen_ns = max(last_seen_ns, excluded.last_seen_ns)");
  if (!seen.ok()) return seen.status();
  upsert_seen_ = std::move(seen).value();
  return Status::Ok();
}

Status Store::LoadCounts() {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s =
      reader_.Prepare("SELECT tracker_id, count(*) FROM target_positions GROUP BY tracker_id");
  if (!s.ok()) return s.status();
  std::int64_t total = 0;
  std::lock_guard<std::mutex> counts(counts_mutex_);
  if (Status st = s->ForEachRow([&](const sqlite::Statement& r) {
        per_tracker_[r.ColumnText(0)] = static_cast<std::uint64_t>(r.ColumnInt(1));
        total += r.ColumnInt(1);
      });
      !st.ok())
    return st;
  total_positions_ = total;
  Result<sqlite::Statement> gaps =
      reader_.Prepare("SELECT tracker_id, count(*) FROM position_gaps GROUP BY tracker_id");
  if (!gaps.ok()) return gaps.status();
  return gaps->ForEachRow([&](const sqlite::Statement& r) {
    gaps_[r.ColumnText(0)] = static_cast<std::uint64_t>(r.ColumnInt(1));
  });
}

Store::~Store() { Close(); }

void Store::Close() {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    if (closed_) return;
    closed_ = true;
    stopping_ = true;
  }
  queue_cv_.notify_all();
  if (writer_thread_.joinable()) writer_thread_.join();
}

// ---- Reference points ------------------------------------------------------------------------

Status Store::NoteWrite(Status status) {
  disk_full_.store(!status.ok() && writer_.LastErrorWasFull());
  return status;
}

Result<bool> Store::InsertReferencePoint(const ReferencePointRow& row) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  Result<sqlite::Statement> s = writer_.Prepare(
      "INSERT INTO reference_points (reference_id, lat_deg, lon_deg, height_m, sigma_m, create_ns) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6) ON CONFLICT (reference_id) DO NOTHING");
  if (!s.ok()) return s.status();
  s->Bind(1, row.reference_id).Bind(2, row.lat_deg).Bind(3, row.lon_deg).Bind(4, row.height_m);
  s->Bind(5, row.sigma_m).Bind(6, row.create_ns);
  if (Status st = NoteWrite(s->Run()); !st.ok()) return st;  // autocommit: committed on return
  return writer_.Changes() == 1;
}

Result<std::optional<ReferencePointRow>> Store::GetReferencePoint(const std::string& id) {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s = reader_.Prepare(
      "SELECT reference_id, lat_deg, lon_deg, height_m, sigma_m, create_ns FROM reference_points "
      "WHERE reference_id = ?1");
  if (!s.ok()) return s.status();
  s->Bind(1, id);
  Result<bool> row = s->Step();
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<ReferencePointRow>();
  return std::optional<ReferencePointRow>(ReferencePointRow{s->ColumnText(0), s->ColumnDouble(1),
                                                            s->ColumnDouble(2), s->ColumnDouble(3),
                                                            s->ColumnDouble(4), s->ColumnInt(5)});
}

Result<std::vector<ReferencePointRow>> Store::ListReferencePoints(const std::string& after_id,
                                                                  int limit) {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s = reader_.Prepare(
      "SELECT reference_id, lat_deg, lon_deg, height_m, sigma_m, create_ns FROM reference_points "
      "WHERE reference_id > ?1 ORDER BY reference_id LIMIT ?2");
  if (!s.ok()) return s.status();
  s->Bind(1, after_id).Bind(2, static_cast<std::int64_t>(limit));
  return s->Rows([](const sqlite::Statement& r) {
    return ReferencePointRow{r.ColumnText(0),   r.ColumnDouble(1), r.ColumnDouble(2),
                             r.ColumnDouble(3), r.ColumnDouble(4), r.ColumnInt(5)};
  });
}

Result<bool> Store::DeleteReferencePoint(const std::string& id) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  Result<sqlite::Statement> s =
      writer_.Prepare("DELETE FROM reference_points WHERE reference_id = ?1");
  if (!s.ok()) return s.status();
  s->Bind(1, id);
  if (Status st = NoteWrite(s->Run()); !st.ok()) return st;
  return writer_.Changes() == 1;
}

// ---- Calibrations and trackers ---------------------------------------------------------------

Result<bool> Store::RecordCalibration(const msg::PublishedCalibration& p,
                                      std::int64_t received_ns) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  Result<sqlite::Transaction> tx = sqlite::Transaction::Begin(writer_);
  if (!tx.ok()) return tx.status();
  Result<sqlite::Statement> s = writer_.Prepare(
      "INSERT INTO calibrations (tracker_id, calibration_id, version, created_ns, received_ns, "
      "model, "
      "values_f64, covariance_f64, estimated_mask, report_json, rank, condition_number, "
      "sightings_used) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13) "
      "ON CONFLICT (tracker_id, version, calibration_id) DO NOTHING");
  if (!s.ok()) return s.status();
  double values[kParamCount];
  double covariance[kParamCount * kParamCount];
  for (int i = 0; i < kParamCount; ++i) values[i] = p.calibration.values(i);
  msg::ToRowMajor(p.calibration.covariance, covariance);
  s->Bind(1, p.calibration.tracker_id).Bind(2, p.calibration.calibration_id).Bind(3, p.version);
  s->Bind(4, p.created_ns).Bind(5, received_ns).Bind(6, AttitudeModelName(p.calibration.model));
  s->BindDoubles(7, values, kParamCount);
  s->BindDoubles(8, covariance, std::size_t{kParamCount} * kParamCount);
  s->Bind(9, static_cast<std::int64_t>(p.calibration.estimated)).Bind(10, p.report_json);
  s->Bind(11, static_cast<std::int64_t>(p.rank)).Bind(12, p.condition_number);
  s->Bind(13, static_cast<std::int64_t>(p.sightings_used));
  if (Status st = s->Run(); !st.ok()) return st;
  const bool inserted = writer_.Changes() == 1;
  Result<sqlite::Statement> t = writer_.Prepare(
      "INSERT INTO trackers (tracker_id, last_seen_ns, current_calibration_id, current_version) "
      "VALUES (?1, 0, ?2, ?3) ON CONFLICT (tracker_id) DO UPDATE SET "
      "current_calibration_id = excluded.current_calibration_id, "
      "current_version = excluded.current_version");
  if (!t.ok()) return t.status();
  t->Bind(1, p.calibration.tracker_id).Bind(2, p.calibration.calibration_id).Bind(3, p.version);
  if (Status st = t->Run(); !st.ok()) return st;
  if (Status st = tx->Commit(); !st.ok()) return st;
  return inserted;
}

Result<std::optional<CalibrationRow>> Store::GetCalibrationVersion(
    const std::string& tracker_id, const std::string& calibration_id, std::int64_t version) {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s = reader_.Prepare(
      std::string("SELECT ") + kCalibrationColumns +
      " FROM calibrations WHERE tracker_id = ?1 AND calibration_id = ?2 AND version = ?3");
  if (!s.ok()) return s.status();
  s->Bind(1, tracker_id).Bind(2, calibration_id).Bind(3, version);
  Result<bool> row = s->Step();
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<CalibrationRow>();
  return std::optional<CalibrationRow>(CalibrationFrom(*s));
}

Result<std::optional<CalibrationRow>> Store::GetCalibration(const std::string& tracker_id,
                                                            const std::string& calibration_id) {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s =
      reader_.Prepare(std::string("SELECT ") + kCalibrationColumns +
                      " FROM calibrations WHERE tracker_id = ?1 AND calibration_id = ?2 "
                      "ORDER BY version DESC, seq DESC LIMIT 1");
  if (!s.ok()) return s.status();
  s->Bind(1, tracker_id).Bind(2, calibration_id);
  Result<bool> row = s->Step();
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<CalibrationRow>();
  return std::optional<CalibrationRow>(CalibrationFrom(*s));
}

Result<std::vector<CalibrationRow>> Store::ListCalibrations(const std::string& tracker_id,
                                                            bool has_after,
                                                            std::int64_t after_version,
                                                            std::int64_t after_seq, int limit) {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s =
      reader_.Prepare(std::string("SELECT ") + kCalibrationColumns +
                      " FROM calibrations WHERE tracker_id = ?1 AND (?2 = 0 OR version < ?3 OR "
                      "(version = ?3 AND seq < ?4)) ORDER BY version DESC, seq DESC LIMIT ?5");
  if (!s.ok()) return s.status();
  s->Bind(1, tracker_id)
      .Bind(2, static_cast<std::int64_t>(has_after ? 1 : 0))
      .Bind(3, after_version);
  s->Bind(4, after_seq).Bind(5, static_cast<std::int64_t>(limit));
  return s->Rows(CalibrationFrom);
}

Result<std::vector<TrackerRow>> Store::LoadTrackers() {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s = reader_.Prepare(
      "SELECT tracker_id, last_seen_ns, current_calibration_id, current_version FROM trackers "
      "ORDER BY tracker_id");
  if (!s.ok()) return s.status();
  return s->Rows([](const sqlite::Statement& r) {
    return TrackerRow{r.ColumnText(0), r.ColumnInt(1), r.ColumnText(2), r.ColumnInt(3)};
  });
}

void Store::NoteTrackerSeen(const std::string& tracker_id, std::int64_t seen_ns) {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  std::int64_t& last = seen_[tracker_id];
  last = std::max(last, seen_ns);
}

std::uint64_t Store::StoredPositions(const std::string& tracker_id) const {
  std::lock_guard<std::mutex> lock(counts_mutex_);
  auto it = per_tracker_.find(tracker_id);
  return it == per_tracker_.end() ? 0 : it->second;
}

// ---- Calibration runs ------------------------------------------------------------------------

Status Store::InsertRun(RunRow* row) {
  const RunTable& table = TableOf(*row);
  std::lock_guard<std::mutex> lock(write_mutex_);
  Result<sqlite::Statement> s = writer_.Prepare(fmt::format(
      "INSERT INTO {} (run_id, {}, model, params_json, window_start_ns, "
      "window_end_ns, collect_count, timeout_ms, state, sightings_collected, sightings_needed, "
      "calibration_id, error_code, error_message, result_json, create_ns, update_ns) VALUES "
      "(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17)",
      table.name, table.trackers));
  if (!s.ok()) return s.status();
  s->Bind(1, row->run_id)
      .Bind(2, row->trackers.empty() ? row->tracker_id : ParamsJson(row->trackers))
      .Bind(3, row->model)
      .Bind(4, ParamsJson(row->params));
  s->Bind(5, row->window_start_ns).Bind(6, row->window_end_ns);
  s->Bind(7, static_cast<std::int64_t>(row->collect_count))
      .Bind(8, static_cast<std::int64_t>(row->timeout_ms));
  s->Bind(9, std::string_view(RunStateName(row->state)));
  s->Bind(10, static_cast<std::int64_t>(row->sightings_collected));
  s->Bind(11, static_cast<std::int64_t>(row->sightings_needed)).Bind(12, row->calibration_id);
  s->Bind(13, static_cast<std::int64_t>(row->error_code)).Bind(14, row->error_message);
  s->Bind(15, row->result_json).Bind(16, row->create_ns).Bind(17, row->update_ns);
  if (Status st = NoteWrite(s->Run()); !st.ok()) return st;
  row->seq = writer_.LastInsertRowId();
  return Status::Ok();
}

Status Store::UpdateRun(const RunRow& row) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  Result<sqlite::Statement> s = writer_.Prepare(fmt::format(
      "UPDATE {} SET state = ?2, sightings_collected = ?3, sightings_needed = ?4, "
      "calibration_id = ?5, error_code = ?6, error_message = ?7, result_json = ?8, update_ns = ?9 "
      "WHERE run_id = ?1",
      TableOf(row).name));
  if (!s.ok()) return s.status();
  s->Bind(1, row.run_id).Bind(2, std::string_view(RunStateName(row.state)));
  s->Bind(3, static_cast<std::int64_t>(row.sightings_collected));
  s->Bind(4, static_cast<std::int64_t>(row.sightings_needed)).Bind(5, row.calibration_id);
  s->Bind(6, static_cast<std::int64_t>(row.error_code)).Bind(7, row.error_message);
  s->Bind(8, row.result_json).Bind(9, row.update_ns);
  if (Status st = s->Run(); !st.ok()) return st;
  if (writer_.Changes() != 1) return NotFound("calibration run " + row.run_id + " is not stored");
  return Status::Ok();
}

Result<std::optional<RunRow>> Store::GetRun(const std::string& run_id, bool network) {
  const RunTable& table = network ? kNetworkRuns : kSingleRuns;
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s = reader_.Prepare(
      fmt::format("SELECT {} FROM {} WHERE run_id = ?1", RunColumns(table), table.name));
  if (!s.ok()) return s.status();
  s->Bind(1, run_id);
  Result<bool> row = s->Step();
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<RunRow>();
  return std::optional<RunRow>(RunFrom(*s, table));
}

Result<std::vector<RunRow>> Store::ListRuns(const std::string& tracker_id, std::int64_t before_seq,
                                            int limit) {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s = reader_.Prepare(
      "SELECT " + RunColumns(kSingleRuns) +
      " FROM calibration_runs WHERE (?1 = '' OR tracker_id = ?1) AND (?2 <= 0 OR seq < ?2) "
      "ORDER BY seq DESC LIMIT ?3");
  if (!s.ok()) return s.status();
  s->Bind(1, tracker_id).Bind(2, before_seq).Bind(3, static_cast<std::int64_t>(limit));
  return s->Rows([](const sqlite::Statement& st) { return RunFrom(st, kSingleRuns); });
}

Result<std::vector<RunRow>> Store::ListNetworkRuns(std::int64_t before_seq, int limit) {
  std::lock_guard<std::mutex> lock(read_mutex_);
  Result<sqlite::Statement> s =
      reader_.Prepare("SELECT " + RunColumns(kNetworkRuns) +
                      " FROM network_calibration_runs WHERE (?1 <= 0 OR seq < ?1) "
                      "ORDER BY seq DESC LIMIT ?2");
  if (!s.ok()) return s.status();
  s->Bind(1, before_seq).Bind(2, static_cast<std::int64_t>(limit));
  return s->Rows([](const sqlite::Statement& st) { return RunFrom(st, kNetworkRuns); });
}

Result<std::vector<RunRow>> Store::ActiveRuns() {
  std::vector<RunRow> active;
  std::lock_guard<std::mutex> lock(read_mutex_);
  for (const RunTable* table : {&kSingleRuns, &kNetworkRuns}) {
    Result<sqlite::Statement> s = reader_.Prepare(
        fmt::format("SELECT {} FROM {} WHERE state NOT IN ('SUCCEEDED', 'FAILED') ORDER BY seq",
                    RunColumns(*table), table->name));
    if (!s.ok()) return s.status();
    Result<std::vector<RunRow>> rows =
        s->Rows([table](const sqlite::Statement& st) { return RunFrom(st, *table); });
    if (!rows.ok()) return rows.status();
    active.insert(active.end(), rows->begin(), rows->end());
  }
  return active;
}

// ---- Target positions ------------------------------------------------------------------------

bool Store::EnqueuePosition(PositionRecord position) {
  bool wake = false;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    if (stopping_ || static_cast<std::int64_t>(queue_.size()) >= options_.queue_max_rows) {
      if (counters_ != nullptr) counters_->Increment("positions_store_dropped");
      return false;
    }
    queue_.push_back(std::move(position));
    ++enqueued_;
    wake = static_cast<std::int64_t>(queue_.size()) >= options_.flush_rows;
  }
  if (wake) queue_cv_.notify_one();
  return true;
}

std::size_t Store::EnqueuePositions(std::vector<PositionRecord>* samples) {
  std::size_t accepted = 0;
  bool wake = false;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    if (!stopping_) {
      const std::size_t room = static_cast<std::size_t>(std::max<std::int64_t>(
          0, options_.queue_max_rows - static_cast<std::int64_t>(queue_.size())));
      accepted = std::min(room, samples->size());
      const auto end = samples->begin() + static_cast<std::ptrdiff_t>(accepted);
      queue_.insert(queue_.end(), std::make_move_iterator(samples->begin()),
                    std::make_move_iterator(end));
      samples->erase(samples->begin(), end);
      enqueued_ += accepted;
    }
    wake = static_cast<std::int64_t>(queue_.size()) >= options_.flush_rows;
  }
  if (!samples->empty() && counters_ != nullptr)
    counters_->Increment("positions_store_dropped", samples->size());
  if (wake) queue_cv_.notify_one();
  return accepted;
}

std::size_t Store::queued() const {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  return queue_.size();
}

std::uint64_t Store::enqueued() const {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  return enqueued_;
}

std::uint64_t Store::done() const {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  return committed_;
}

void Store::Flush() {
  std::unique_lock<std::mutex> lock(queue_mutex_);
  const std::uint64_t target = enqueued_;
  flush_requested_ = true;
  queue_cv_.notify_one();
  flushed_cv_.wait(lock, [&] { return committed_ >= target || writer_done_; });
}

void Store::WriterLoop() {
  using Clock = std::chrono::steady_clock;
  const auto interval = std::chrono::milliseconds(options_.flush_interval_ms);
  const bool prune = options_.retention.max_age_s > 0 || options_.retention.max_rows > 0;
  auto next_prune = Clock::now() + std::chrono::milliseconds(options_.retention.prune_interval_ms);
  std::vector<PositionRecord> batch;
  std::map<std::string, std::int64_t> seen;
  for (;;) {
    bool stop = false;
    {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      // A batch waits for flush_rows positions, at most flush_interval_ms.
      queue_cv_.wait_for(lock, interval, [&] {
        return stopping_ || flush_requested_ ||
               static_cast<std::int64_t>(queue_.size()) >= options_.flush_rows;
      });
      flush_requested_ = false;
      stop = stopping_;
      batch.swap(queue_);
      queue_.reserve(static_cast<std::size_t>(options_.flush_rows));
      seen.swap(seen_);
    }
    const std::uint64_t count = batch.size();
    if (!batch.empty() || !seen.empty()) {
      const auto started = Clock::now();
      const Status s = WriteBatch(&batch, &seen);
      batch_latency_.Observe(std::chrono::duration<double>(Clock::now() - started).count());
      if (!s.ok()) {
        if (counters_ != nullptr) counters_->Increment("positions_store_failed", count);
        if (logger_ != nullptr)
          logger_->Error("store_batch_failed",
                         {{"rows", static_cast<double>(count)}, {"reason", s.ToString()}});
      }
    }
    batch.clear();
    seen.clear();
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      committed_ += count;
    }
    flushed_cv_.notify_all();
    if (prune && (Clock::now() >= next_prune || stop)) {
      Result<std::int64_t> deleted = Prune();
      if (!deleted.ok() && logger_ != nullptr)
        logger_->Error("store_prune_failed", {{"reason", deleted.status().ToString()}});
      // A pass that hit its bound continues soon; otherwise wait a full interval.
      const bool more = deleted.ok() && *deleted >= kPrunePassMax;
      next_prune =
          Clock::now() +
          (more ? interval : std::chrono::milliseconds(options_.retention.prune_interval_ms));
    }
    if (stop) {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      if (queue_.empty() && seen_.empty()) {
        writer_done_ = true;
        break;
      }
    }
  }
  flushed_cv_.notify_all();
}

Status Store::WriteBatch(std::vector<PositionRecord>* batch,
                         std::map<std::string, std::int64_t>* seen) {
  std::map<std::string, std::uint64_t> added;
  std::uint64_t stored = 0;
  {
    std::lock_guard<std::mutex> lock(write_mutex_);
    Result<sqlite::Transaction> tx = sqlite::Transaction::Begin(writer_);
    if (!tx.ok()) return tx.status();
    double cov[9];
    for (const PositionRecord& p : *batch) {
      sqlite::Statement& s = insert_position_;
      s.Bind(1, p.tracker_id).Bind(2, p.target_id).Bind(3, p.stamp_ns);
      s.Bind(4, p.lat_deg).Bind(5, p.lon_deg).Bind(6, p.height_m);
      s.Bind(7, p.ecef_m.x()).Bind(8, p.ecef_m.y()).Bind(9, p.ecef_m.z());
      msg::ToRowMajor(p.cov_enu_m2, cov);
      s.BindDoubles(10, cov, 9).Bind(11, p.calibration_id);
      s.Bind(12, p.calibration_version).Bind(13, static_cast<std::int64_t>(p.flags));
      s.Bind(14, static_cast<std::int64_t>(p.observation_sequence));
      if (Status st = NoteWrite(s.Run()); !st.ok()) return st;
      if (writer_.Changes() == 0) continue;  // stored before (a replay): ignored
      ++added[p.tracker_id];
      ++stored;
    }
    for (const auto& [tracker, ns] : *seen) {
      upsert_seen_.Bind(1, tracker).Bind(2, ns);
      if (Status st = upsert_seen_.Run(); !st.ok()) return st;
    }
    if (Status st = NoteWrite(tx->Commit()); !st.ok()) return st;
  }
  std::lock_guard<std::mutex> lock(counts_mutex_);
  for (const auto& [tracker, n] : added) per_tracker_[tracker] += n;
  total_positions_ += static_cast<std::int64_t>(stored);
  if (counters_ != nullptr) {
    counters_->Increment("positions_stored", stored);
    counters_->Increment("positions_duplicate", batch->size() - stored);
  }
  return Status::Ok();
}

Result<std::int64_t> Store::PruneNow() {
  Flush();
  return Prune();
}

Result<std::int64_t> Store::Prune() {
  std::int64_t deleted_total = 0;
  std::lock_guard<std::mutex> lock(write_mutex_);
  // Deletes the chunk selected by `where_order` ("WHERE ... ORDER BY ... LIMIT n" over
  // target_positions), keeping the per-tracker counts exact.
  auto delete_chunk =
      [&](const std::string& select_ids,
          const std::function<void(sqlite::Statement&)>& bind) -> Result<std::int64_t> {
    Result<sqlite::Transaction> tx = sqlite::Transaction::Begin(writer_);
    if (!tx.ok()) return tx.status();
    Result<sqlite::Statement> counts =
        writer_.Prepare("SELECT tracker_id, count(*) FROM target_positions WHERE id IN (" +
                        select_ids + ") GROUP BY tracker_id");
    if (!counts.ok()) return counts.status();
    bind(*counts);
    std::map<std::string, std::uint64_t> removed;
    if (Status st = counts->ForEachRow([&](const sqlite::Statement& r) {
          removed[r.ColumnText(0)] = static_cast<std::uint64_t>(r.ColumnInt(1));
        });
        !st.ok())
      return st;
    if (removed.empty()) return std::int64_t{0};
    Result<sqlite::Statement> del =
        writer_.Prepare("DELETE FROM target_positions WHERE id IN (" + select_ids + ")");
    if (!del.ok()) return del.status();
    bind(*del);
    if (Status st = del->Run(); !st.ok()) return st;
    const std::int64_t n = writer_.Changes();
    if (Status st = tx->Commit(); !st.ok()) return st;
    std::lock_guard<std::mutex> c(counts_mutex_);
    for (const auto& [tracker, k] : removed) {
      std::uint64_t& have = per_tracker_[tracker];
      have = have >= k ? have - k : 0;
    }
    total_positions_ -= n;
    return n;
  };

  if (options_.retention.max_age_s > 0) {
    const std::int64_t cutoff = NowNs() - options_.retention.max_age_s * 1000000000LL;
    std::vector<std::string> trackers;
    {
      std::lock_guard<std::mutex> c(counts_mutex_);
      for (const auto& [tracker, n] : per_tracker_)
        if (n > 0) trackers.push_back(tracker);
    }
    for (const std::string& tracker : trackers) {
      for (;;) {
        Result<std::int64_t> n = delete_chunk(
            "SELECT id FROM target_positions WHERE tracker_id = ?1 AND stamp_ns < ?2 LIMIT ?3",
            [&](sqlite::Statement& s) { s.Bind(1, tracker).Bind(2, cutoff).Bind(3, kPruneChunk); });
        if (!n.ok()) return n.status();
        deleted_total += *n;
        if (*n < kPruneChunk || deleted_total >= kPrunePassMax) break;
      }
      if (deleted_total >= kPrunePassMax) break;
    }
  }
  if (options_.retention.max_rows > 0) {
    while (deleted_total < kPrunePassMax) {
      const std::int64_t excess = total_positions_.load() - options_.retention.max_rows;
      if (excess <= 0) break;
      const std::int64_t chunk = std::min(excess, kPruneChunk);
      Result<std::int64_t> n = delete_chunk("SELECT id FROM target_positions ORDER BY id LIMIT ?1",
                                            [&](sqlite::Statement& s) { s.Bind(1, chunk); });
      if (!n.ok()) return n.status();
      deleted_total += *n;
      if (*n == 0) break;
    }
  }
  if (deleted_total > 0 && counters_ != nullptr)
    counters_->Increment("positions_pruned", static_cast<std::uint64_t>(deleted_total));
  return deleted_total;
}

Result<std::vector<PositionRow>> Store::QueryPositions(const PositionQuery& q) {
  std::lock_guard<std::mutex> lock(read_mutex_);
  // The keyset (stamp_ns, id) continues after the previous page; without one, the range
  // starts at start_ns. Index: positions_by_target_time or positions_by_tracker_time, whose
  // implicit trailing rowid gives the (stamp_ns, id) order.
  const std::int64_t from = q.has_after ? std::max(q.after_stamp_ns, q.start_ns) : q.start_ns;
  const std::int64_t after_id =
      q.has_after && q.after_stamp_ns >= q.start_ns ? q.after_id : INT64_MIN;
  std::string sql =
      std::string("SELECT ") + kPositionColumns + " FROM target_positions WHERE tracker_id = ?1";
  if (!q.target_id.empty()) sql += " AND target_id = ?6";
  sql +=
      " AND stamp_ns >= ?2 AND stamp_ns < ?3 AND (stamp_ns > ?2 OR id > ?4) ORDER BY stamp_ns, id "
      "LIMIT ?5";
  Result<sqlite::Statement> s = reader_.Prepare(sql);
  if (!s.ok()) return s.status();
  s->Bind(1, q.tracker_id).Bind(2, from).Bind(3, q.end_ns).Bind(4, after_id);
  s->Bind(5, static_cast<std::int64_t>(q.limit));
  if (!q.target_id.empty()) s->Bind(6, q.target_id);
  return s->Rows(PositionFrom, static_cast<std::size_t>(std::max(0, q.limit)));
}

}  // namespace ldst::gateway
