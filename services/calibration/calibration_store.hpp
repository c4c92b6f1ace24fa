#pragma once
// The calibration service's SQLite store (one file, WAL, synchronous FULL): what a restart must
// not lose.
//
//   reference_sightings   every reference sighting received (all Observation fields, stamp_ns
//                         exact, reference_id), per tracker
//   common_target_sightings  every common-target sighting received (OBS_COMMON_TARGET: the
//                         same columns, target_id set), per tracker, for network calibration
//   reference_points      the copy of the ReferencePoint catalog (deleted entries kept, flagged)
//   calibrations          every calibration ever made current, all versions, with the report
//                         JSON of its reply; key (tracker_id, version)
//   current_calibrations  the current version per tracker
//
// Not thread-safe: the service loop owns it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "messages/messages.hpp"
#include "model/observation.hpp"
#include "sqlite/sqlite.hpp"

namespace ldst::calibration {

/// Which table a sighting belongs in.
enum class SightingKind {
  kReference,     ///< reference_id set: a surveyed reference point
  kCommonTarget,  ///< target_id set with OBS_COMMON_TARGET: an unsurveyed common target
};

/// A reference (or common-target) sighting as received: the core observation plus what the
/// topic adds.
struct StoredSighting {
  Observation observation;     ///< stamp_s = stamp_ns * 1e-9 (UTC s); tracker_id, reference_id set
  std::int64_t stamp_ns = 0;   ///< UTC ns, exact
  std::uint64_t sequence = 0;  ///< Observation.sequence
};

/// One calibration version.
struct StoredCalibration {
  msg::PublishedCalibration published;  ///< parameters, version, created_ns, observability JSON
  std::string report_json;              ///< the reply's result: cal.json report plus "version"
  std::string source;                   ///< "request", "activate" or "continuous"
  std::string request_id;               ///< the request that produced it ("" for continuous)
};

class CalibrationStore {
 public:
  /// Opens or creates the database file (":memory:" for tests) and its schema.
  static Result<CalibrationStore> Open(const std::string& path);

  /// Inserts sightings of one kind in one transaction; a sighting already stored (same tracker,
  /// stamp_ns, reference_id or target_id, and sequence) is skipped. Returns how many were new.
  Result<std::int64_t> AddSightings(const std::vector<StoredSighting>& sightings,
                                    std::int64_t received_ns,
                                    SightingKind kind = SightingKind::kReference);
  /// The tracker's sightings with stamp_ns in [start_ns, end_ns), oldest first, at most `limit`.
  Result<std::vector<StoredSighting>> Sightings(const std::string& tracker_id,
                                                std::int64_t start_ns, std::int64_t end_ns,
                                                std::int64_t limit,
                                                SightingKind kind = SightingKind::kReference);
  /// Stored sightings of one tracker ("" = all).
  Result<std::int64_t> CountSightings(const std::string& tracker_id,
                                      SightingKind kind = SightingKind::kReference);

  /// Inserts or replaces a catalog entry.
  Status PutReference(const ReferencePoint& point, bool deleted, std::int64_t updated_ns);
  /// The catalog entries not deleted.
  Result<std::vector<ReferencePoint>> References();

  /// max(version) + 1 over the tracker's calibrations (1 for a new tracker).
  Result<std::int64_t> NextVersion(const std::string& tracker_id);
  /// Stores a calibration version and makes it the tracker's current one, in one transaction.
  Status AddCurrentCalibration(const StoredCalibration& calibration);
  /// Stores several versions (of different trackers) and makes each its tracker's current one,
  /// all in one transaction: on any error none is stored (network runs, all or none).
  Status AddCurrentCalibrations(const std::vector<StoredCalibration>& calibrations);
  /// The current calibration of every tracker.
  Result<std::vector<StoredCalibration>> CurrentCalibrations();
  /// The newest stored version with this id for the tracker, or nullopt.
  Result<std::optional<StoredCalibration>> FindCalibration(const std::string& tracker_id,
                                                           const std::string& calibration_id);
  /// All versions of a tracker, oldest first.
  Result<std::vector<StoredCalibration>> Calibrations(const std::string& tracker_id);

  /// The schema, as created (documentation and tests).
  static const char* Schema();

 private:
  explicit CalibrationStore(sqlite::Database db) : db_(std::move(db)) {}
  /// One version into calibrations and current_calibrations (inside the caller's transaction).
  Status InsertCurrent(const StoredCalibration& calibration);
  Result<std::vector<StoredCalibration>> QueryCalibrations(const std::string& where,
                                                           const std::vector<std::string>& args);
  sqlite::Database db_;
};

}  // namespace ldst::calibration
