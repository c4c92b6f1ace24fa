#pragma once
// The positioning logic of ldst-positioning, without DDS: per tracker, the current calibration
// and its TargetLocator (built once per calibration version), sighting validation, and the
// TargetPosition of each target sighting.
//
// Frames and units are those of the topics (idl/ldst.idl): WGS-84 geodetic in degrees and metres,
// ECEF in metres, the position covariance in the ENU frame at the target (m^2), which includes
// the calibration's covariance propagated through the model when a calibration is applied, and
// the tracker's prior attitude and installation uncertainty (EngineOptions) when none is.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>

#include "base/result.hpp"
#include "bus/topics.hpp"
#include "messages/messages.hpp"
#include "messages/observation_screen.hpp"
#include "model/positioning.hpp"
#include "service/counters.hpp"

namespace ldst::positioning {

struct EngineOptions {
  bool include_references = false;   ///< also position reference sightings (reference_id set)
  bool per_tracker_counters = true;  ///< "<tracker_id>/<counter>" beside the totals
  /// Propagated into a position's covariance while its tracker has no calibration: the prior
  /// attitude and installation uncertainty (UncalibratedCovariance); zero = sensor noise only.
  ParamMatrix uncalibrated_covariance = ParamMatrix::Zero();
  msg::ScreenOptions screen;  ///< the checks every received Observation passes
};

/// What happened to one Observation.
enum class Outcome {
  kPositioned,        ///< `position` was filled in
  kRejectedInvalid,   ///< the sighting failed validation; `why` names the field
  kSkippedReference,  ///< a reference sighting while include_references is off
};

/// What happened to one CalibrationParameters sample.
enum class CalibrationOutcome {
  kApplied,    ///< it is the tracker's current set from now on
  kDuplicate,  ///< same version and id as the current set (a republish): nothing changes
  kStale,      ///< not newer than the current set (version and creation time): ignored
  /// A lower version created after the current set: the calibration store was reset (its
  /// versions restarted), so this set is applied. `why` says which set it replaced.
  kAppliedAfterReset,
  kInvalid,  ///< malformed: ignored; `why` names the field
};

/// Not thread-safe: one thread (the service loop) owns it.
class PositionEngine {
 public:
  /// Counters (may be null) get: observations_in, positions_out, rejected_invalid (and
  /// rejected.<field> per field named), references_skipped, sequence_gaps, sequence_restarts,
  /// calibrations_applied, calibrations_ignored, and the first four and sequence_gaps per tracker
  /// (not for a sample rejected for its tracker_id; at most screen.max_trackers trackers).
  PositionEngine(EngineOptions options, service::Counters* counters);

  /// Installs `calibration` as its tracker's current set when its version is newer, or when its
  /// version is not newer but it was created after the current set with another id (a reset
  /// calibration store numbers from 1 again; a republished or reordered older set is older).
  CalibrationOutcome ApplyCalibration(const msg::PublishedCalibration& calibration, Status* why);

  /// Positions one Observation with its tracker's current calibration. `writer_tracker`: the
  /// tracker its writer is bound to (bus::WriterTrackers::Of; "" = unbound, the site partition).
  Outcome Process(const ldst_Observation& idl, ldst_TargetPosition* position, Status* why,
                  const Result<std::string>& writer_tracker = std::string());

  /// The tracker's current calibration, or null when none was applied.
  const msg::PublishedCalibration* CurrentCalibration(std::string_view tracker_id) const;
  std::size_t tracker_count() const { return trackers_.size(); }

 private:
  using Counter = std::atomic<std::uint64_t>;
  struct TrackerCounters {
    Counter* observations_in = nullptr;
    Counter* positions_out = nullptr;
    Counter* rejected_invalid = nullptr;
    Counter* sequence_gaps = nullptr;
  };
  struct TrackerState {
    std::unique_ptr<msg::PublishedCalibration> calibration;  ///< null: uncalibrated
    TargetLocator locator;                                   ///< for `calibration`
    TrackerCounters counters;
  };
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
  };

  TrackerState& Tracker(std::string_view tracker_id);
  Counter* Register(const std::string& name);
  static void Add(Counter* counter, std::uint64_t by = 1) {
    if (counter != nullptr) counter->fetch_add(by, std::memory_order_relaxed);
  }

  EngineOptions options_;
  service::Counters* counters_;
  Counter dummy_{0};
  Counter* observations_in_;
  Counter* positions_out_;
  Counter* rejected_invalid_;
  Counter* references_skipped_;
  Counter* sequence_gaps_;
  Counter* sequence_restarts_;
  Counter* calibrations_applied_;
  Counter* calibrations_ignored_;
  msg::ObservationScreen screen_;
  std::unordered_map<std::string, TrackerState, Hash, std::equal_to<>> trackers_;
};

/// Received Observations pass msg::ObservationScreen (common/messages/observation_screen.hpp).

/// Checks a received calibration: tracker_id and calibration_id non-empty, version >= 1, finite
/// values and covariance. The message names the field.
Status ValidateCalibration(const msg::PublishedCalibration& p);

}  // namespace ldst::positioning
