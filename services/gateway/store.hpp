#pragma once
// The gateway's embedded store: one SQLite file (WAL) holding the reference-point catalog, every
// CalibrationParameters version seen on the bus (with its report JSON), the calibration runs,
// the trackers seen and the target positions.
//
// Durability: the synchronous calls (reference points, runs, calibrations) return after their
// transaction committed (synchronous=FULL), so a caller may acknowledge them. Target positions
// are queued and written by a background thread in batches (a transaction every
// flush_interval_ms or flush_rows rows, whichever comes first); the same thread prunes them to
// the retention limits. A position is visible to queries once its batch committed. Each
// position is stored once: one already stored (same tracker_id, observation_sequence,
// stamp_ns, calibration_id and calibration_version, e.g. replayed after a restart) is ignored
// and counted as positions_duplicate. Gap records (positions published but never stored) are
// committed on return.
//
// Threads: every method may be called from any thread. Writes go through one connection
// (guarded by a mutex, store_db.hpp); reads use a second connection so a query never waits for
// a batch.
//
// Schema (PRAGMA user_version = 7; versions 1 to 6 are migrated at open): see kSchema in
// store_schema.cpp; times are UTC ns since the Unix epoch (int64), the ids are the DDS ids
// (<= 63 bytes).
//
// The parts: store_schema.cpp (the file, schema, migrations), store_db.hpp (the connections,
// the one write path), store_positions.hpp (the writer thread; store_queue.hpp its queue,
// store_prune.cpp the retention), store_catalog.cpp (reference points, calibrations,
// trackers), store_runs.cpp, store_gaps.cpp, store_audit.cpp.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.hpp"
#include "gateway/latency_histogram.hpp"
#include "gateway/position.hpp"
#include "gateway/store_counts.hpp"
#include "messages/messages.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"

namespace ldst::gateway {

/// How long target positions are kept. 0 = no limit of that kind.
struct Retention {
  std::int64_t max_age_s = 0;  ///< delete positions whose time (stamp_ns) is older than now - this
  std::int64_t max_rows = 0;   ///< keep at most this many positions (oldest stored go first)
  std::int64_t prune_interval_ms = 1000;  ///< how often the limits are enforced
};

struct StoreOptions {
  std::string path = "ldst-gateway.db";
  std::int64_t flush_interval_ms = 50;   ///< longest time a queued position waits for its batch
  std::int64_t flush_rows = 1000;        ///< a batch is written as soon as it has this many
  std::int64_t queue_max_rows = 200000;  ///< positions waiting beyond this are dropped (counted)
  /// > 0: the file's size cap in pages (PRAGMA max_page_count, 4096 bytes a page); a write that
  /// would grow it beyond fails as on a full disk (disk_full()). 0 = no cap.
  std::int64_t max_pages = 0;
  Retention retention;
};

struct ReferencePointRow {
  std::string reference_id;
  double lat_deg = 0.0;  ///< WGS-84
  double lon_deg = 0.0;
  double height_m = 0.0;  ///< ellipsoidal
  double sigma_m = 0.0;   ///< 1-sigma per ENU axis
  std::int64_t create_ns = 0;
};

/// One CalibrationParameters version as received.
struct CalibrationRow {
  std::int64_t seq = 0;  ///< receive order (store row id)
  msg::PublishedCalibration published;
  std::int64_t received_ns = 0;
};

struct TrackerRow {
  std::string tracker_id;
  std::int64_t last_seen_ns = 0;       ///< last observation/position/status received
  std::string current_calibration_id;  ///< the calibration service's current set; "" = none
  std::int64_t current_version = 0;
};

/// Calibration run states; the numbers are those of ldst.v1.CalibrationRun.State.
enum class RunState : int {
  kPending = 1,
  kCollecting = 2,
  kRunning = 3,
  kSucceeded = 4,
  kFailed = 5
};
inline bool IsTerminal(RunState s) { return s == RunState::kSucceeded || s == RunState::kFailed; }
const char* RunStateName(RunState s);
std::optional<RunState> RunStateFromName(std::string_view name);

/// A single-tracker run (trackers/{t}/calibrationRuns/{run}, CalibrationRequest kind RUN,
/// calibration_runs.kind 'single') or a network run (networkCalibrationRuns/{run}, kind NETWORK,
/// 'network'). Set when the run is created (run_handlers.cpp, network_runs.cpp) and stored.
enum class RunKind { kTracker, kNetwork };

struct RunRow {
  std::string run_id;  ///< also the CalibrationRequest.request_id
  RunKind kind = RunKind::kTracker;
  std::string tracker_id;             ///< kTracker: the tracker; kNetwork: ""
  std::vector<std::string> trackers;  ///< kNetwork: its trackers; kTracker: empty
  std::int64_t seq = 0;               ///< creation order (store row id), filled in by InsertRun
  AttitudeModel model = AttitudeModel::kTilt;
  std::vector<std::string> params;   ///< as sent in CalibrationRequest.params "params"
  std::int64_t window_start_ns = 0;  ///< window mode when window_end_ns > 0
  std::int64_t window_end_ns = 0;
  std::uint32_t collect_count = 0;  ///< collect mode
  std::uint32_t timeout_ms = 0;
  RunState state = RunState::kPending;
  std::uint32_t sightings_collected = 0;
  std::uint32_t sightings_needed = 0;
  std::string calibration_id;   ///< on success
  std::int32_t error_code = 0;  ///< google.rpc.Code on failure
  std::string error_message;
  /// kTracker: the final CalibrationReply.result as received (the calibration service's JSON
  /// document: the observability report and the per-sighting residuals the web view plots).
  /// kNetwork: "".
  std::string result_json;
  /// kNetwork: the result as served, a serialized ldst.v1.NetworkCalibrationRun holding only
  /// results, targets, report and undetermined (run_reply.cpp writes it, convert.cpp reads it);
  /// "" = no result. kTracker: "".
  std::string network_result_pb;
  std::int64_t create_ns = 0;
  std::int64_t update_ns = 0;
};

/// The trackers a run holds: its network trackers, or its one tracker.
inline std::vector<std::string> RunTrackers(const RunRow& row) {
  return row.kind == RunKind::kNetwork ? row.trackers : std::vector<std::string>{row.tracker_id};
}

struct PositionRow {
  std::int64_t id = 0;  ///< store row id: insertion order, the keyset tie-breaker
  PositionRecord position;
};

/// Positions of one tracker that were published but never stored (gaps.hpp detects them).
struct PositionGapRow {
  std::int64_t id = 0;  ///< store row id: detection order
  std::string tracker_id;
  /// stamp_ns of the last position stored before the gap (UTC ns); 0 = none stored before.
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;  ///< stamp_ns of the first position stored after the gap (UTC ns)
  std::uint64_t last_stored_sequence = 0;  ///< observation_sequence of that last one; 0 = none
  std::uint64_t next_sequence = 0;         ///< observation_sequence of that first one after
  /// A position known lost: the previous_observation_sequence the first one after names.
  std::uint64_t lost_sequence = 0;
  std::int64_t detect_ns = 0;  ///< when the gateway recorded it, UTC ns
};

/// A predecessor gap detection waits for (gaps.hpp): position `next_sequence` of the tracker
/// named `lost_sequence` as the one before it, and that one was not yet received or stored.
struct PendingGapRow {
  std::string tracker_id;
  std::uint64_t lost_sequence = 0;
  std::uint64_t next_sequence = 0;
  std::int64_t next_stamp_ns = 0;  ///< stamp_ns of position next_sequence (UTC ns)
};

/// One state-changing API call (store_audit.cpp): who, what, when, and how it ended.
struct AuditRecordRow {
  std::int64_t id = 0;       ///< store row id: append order (filled in by AppendAuditRecord)
  std::int64_t time_ns = 0;  ///< when the call ended, UTC ns
  std::string identity;      ///< access_policy.hpp Identity::name ("anonymous" without credentials)
  std::string identity_source;   ///< IdentitySourceName: "token" | "certificate" | "anonymous"
  std::string role;              ///< RoleName of the caller's role
  std::string method;            ///< the API method's short name ("DeleteReferencePoint")
  std::string resource;          ///< the resource name acted on ("referencePoints/R1"); may be ""
  std::int32_t status_code = 0;  ///< google.rpc.Code of the result (0 = OK)
  std::string status_message;    ///< the error message; "" when OK
};

/// A page of positions of one tracker, oldest first: stamp_ns in [start_ns, end_ns), after the
/// keyset position (after_stamp_ns, after_id) exclusive.
struct PositionQuery {
  std::string tracker_id;
  std::string target_id;  ///< "" = every target
  std::int64_t start_ns = INT64_MIN;
  std::int64_t end_ns = INT64_MAX;
  bool has_after = false;
  std::int64_t after_stamp_ns = 0;
  std::int64_t after_id = 0;
  int limit = 100;
};

/// The store's options in range (every duration at most base/config_limits.hpp's bounds, so that
/// `now + interval` and `now_ns - max_age_s * 1e9` fit int64 ns); the error names the member.
Status ValidateStoreOptions(const StoreOptions& options);

class StoreDb;
class PositionWriter;

class Store {
 public:
  /// Opens (creating) the database, checks/creates the schema and starts the writer thread.
  static Result<std::unique_ptr<Store>> Open(const StoreOptions& options,
                                             service::Counters* counters, service::Logger* logger);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  /// Writes what is queued and stops the writer thread. Idempotent.
  void Close();
  /// True while the store's last write failed because its disk (or file-size limit) is full;
  /// the next successful write clears it (every write: StoreDb::Write). The API answers such
  /// failures RESOURCE_EXHAUSTED.
  bool disk_full() const;

  // ---- Reference points (store_catalog.cpp; committed on return) --------------------------
  /// false when a point with that id already exists (nothing changed).
  Result<bool> InsertReferencePoint(const ReferencePointRow& row);
  Result<std::optional<ReferencePointRow>> GetReferencePoint(const std::string& id);
  /// Ordered by id, ids > after_id.
  Result<std::vector<ReferencePointRow>> ListReferencePoints(const std::string& after_id,
                                                             int limit);
  /// false when there was no such point.
  Result<bool> DeleteReferencePoint(const std::string& id);

  // ---- Calibrations and trackers (store_catalog.cpp) --------------------------------------
  /// Records a version seen on the bus (ignored when already stored) and makes it the
  /// tracker's current one: the calibration service owns "current" and republishes it.
  /// Returns true when the version was new.
  Result<bool> RecordCalibration(const msg::PublishedCalibration& published,
                                 std::int64_t received_ns);
  Result<std::optional<CalibrationRow>> GetCalibrationVersion(const std::string& tracker_id,
                                                              const std::string& calibration_id,
                                                              std::int64_t version);
  /// The newest version stored with that id.
  Result<std::optional<CalibrationRow>> GetCalibration(const std::string& tracker_id,
                                                       const std::string& calibration_id);
  /// Newest version first; rows after the keyset (after_version, after_seq) when has_after.
  Result<std::vector<CalibrationRow>> ListCalibrations(const std::string& tracker_id,
                                                       bool has_after, std::int64_t after_version,
                                                       std::int64_t after_seq, int limit);
  Result<std::vector<TrackerRow>> LoadTrackers();
  /// Remembers that a tracker was seen; persisted with the next position batch.
  void NoteTrackerSeen(const std::string& tracker_id, std::int64_t seen_ns);
  /// Positions stored for the tracker (committed ones).
  std::uint64_t StoredPositions(const std::string& tracker_id) const;

  // ---- Calibration runs (store_runs.cpp; committed on return) -----------------------------
  /// Inserts and fills in row->seq. kFailedPrecondition when the run id exists.
  Status InsertRun(RunRow* row);
  Status UpdateRun(const RunRow& row);
  /// A network run when `network`, else a single run (no run of the other kind).
  Result<std::optional<RunRow>> GetRun(const std::string& run_id, RunKind kind = RunKind::kTracker);
  /// Newest first; tracker_id "" = all; seq < before_seq when before_seq > 0.
  Result<std::vector<RunRow>> ListRuns(const std::string& tracker_id, std::int64_t before_seq,
                                       int limit);
  /// Network runs, newest first; seq < before_seq when before_seq > 0.
  Result<std::vector<RunRow>> ListNetworkRuns(std::int64_t before_seq, int limit);
  /// Runs (single and network) not in a terminal state (to resume tracking after a restart).
  Result<std::vector<RunRow>> ActiveRuns();

  // ---- Target positions (store_positions.hpp: the writer thread) --------------------------
  /// Queues one position for the next batch; false when the queue is full (it is dropped and
  /// counted as positions_store_dropped).
  bool EnqueuePosition(PositionRecord position);
  /// Queues a batch (one lock), moving the queued ones out of `positions`: what is left in it
  /// was dropped (queue full, counted). Returns how many were queued.
  std::size_t EnqueuePositions(std::vector<PositionRecord>* positions);
  Result<std::vector<PositionRow>> QueryPositions(const PositionQuery& query);
  /// Blocks until everything queued before the call is committed (tests, benchmarks).
  void Flush();
  /// Runs one pruning pass now (tests); returns the rows deleted.
  Result<std::int64_t> PruneNow();

  /// Queued positions not yet committed.
  std::size_t queued() const;
  /// Queued positions beyond which EnqueuePosition drops (StoreOptions::queue_max_rows).
  std::int64_t queue_capacity() const { return options_.queue_max_rows; }
  /// How long each position batch's transaction took (WriteBatch, failed ones too), seconds.
  LatencySnapshot batch_latency() const;
  /// Positions ever queued, and of those the ones the writer thread is done with (committed,
  /// ignored as duplicates or failed): a position queued when enqueued() was n has been
  /// written once done() >= n.
  std::uint64_t enqueued() const;
  std::uint64_t done() const;

  // ---- Gaps (store_gaps.cpp; committed on return) -----------------------------------------
  /// Whether a committed position of the tracker has this observation_sequence.
  Result<bool> HasPosition(const std::string& tracker_id, std::uint64_t observation_sequence);
  /// The committed position of the tracker with the largest stamp_ns < before_ns, if any.
  Result<std::optional<PositionRecord>> LastPositionBefore(const std::string& tracker_id,
                                                           std::int64_t before_ns);
  /// Inserts a gap record (fills in row->id) and counts it (position_gaps); the pending row
  /// of its lost_sequence goes in the same transaction.
  Status RecordGap(PositionGapRow* row);
  /// Pending predecessors (gaps.hpp), written at once (one transaction), durable on return.
  Status SavePendingGaps(const std::vector<PendingGapRow>& rows);
  /// Removes the pending rows of these (tracker_id, lost_sequence) pairs.
  Status DropPendingGaps(const std::vector<std::pair<std::string, std::uint64_t>>& keys);
  /// Every pending row, as the last run left them.
  Result<std::vector<PendingGapRow>> LoadPendingGaps();
  /// The tracker's gaps ("" = every tracker), oldest first, ids > after_id.
  Result<std::vector<PositionGapRow>> ListGaps(const std::string& tracker_id, std::int64_t after_id,
                                               int limit);
  /// Gap records stored for the tracker.
  std::uint64_t Gaps(const std::string& tracker_id) const;
  std::int64_t total_positions() const {
    return static_cast<std::int64_t>(position_counts_.total());
  }

  // ---- Audit records (store_audit.cpp; committed on return) --------------------------------
  /// Appends a record (fills in row->id; row->time_ns = now when 0) and counts it
  /// (audit_records).
  Status AppendAuditRecord(AuditRecordRow* row);
  /// Newest first; ids < before_id when before_id > 0.
  Result<std::vector<AuditRecordRow>> ListAuditRecords(std::int64_t before_id, int limit);

 private:
  Store(StoreOptions options, std::unique_ptr<StoreDb> db, service::Counters* counters);
  Status LoadCounts();

  StoreOptions options_;
  service::Counters* counters_;
  std::unique_ptr<StoreDb> db_;
  TrackerCounts position_counts_;              // committed positions per tracker
  TrackerCounts gap_counts_;                   // gap records per tracker
  std::unique_ptr<PositionWriter> positions_;  // last: stopped before the rest goes
};

}  // namespace ldst::gateway
