#include "position_engine.hpp"

#include <cmath>

#include "bus/strings.hpp"

namespace ldst::positioning {

Status ValidateCalibration(const msg::PublishedCalibration& p) {
  const Calibration& c = p.calibration;
  if (c.tracker_id.empty()) return InvalidArgument("tracker_id: must not be empty");
  if (c.calibration_id.empty()) return InvalidArgument("calibration_id: must not be empty");
  if (p.version < 1)
    return InvalidArgument("version = " + std::to_string(p.version) + ": must be >= 1");
  for (int i = 0; i < kParamCount; ++i) {
    if (!std::isfinite(c.values(i))) {
      return InvalidArgument("values[" + std::to_string(i) + "] (" +
                             std::string(ParamName(static_cast<Param>(i))) + "): must be finite");
    }
    for (int j = 0; j < kParamCount; ++j) {
      if (!std::isfinite(c.covariance(i, j))) {
        return InvalidArgument("covariance[" + std::to_string(i * kParamCount + j) +
                               "]: must be finite");
      }
    }
    if (c.covariance(i, i) < 0.0) {
      return InvalidArgument("covariance[" + std::to_string(i * kParamCount + i) +
                             "]: a variance must be >= 0");
    }
  }
  return Status::Ok();
}

PositionEngine::PositionEngine(EngineOptions options, service::Counters* counters)
    : options_(options), counters_(counters), screen_(options_.screen) {
  observations_in_ = Register("observations_in");
  positions_out_ = Register("positions_out");
  rejected_invalid_ = Register("rejected_invalid");
  references_skipped_ = Register("references_skipped");
  sequence_gaps_ = Register("sequence_gaps");
  sequence_restarts_ = Register("sequence_restarts");
  calibrations_applied_ = Register("calibrations_applied");
  calibrations_ignored_ = Register("calibrations_ignored");
}

PositionEngine::Counter* PositionEngine::Register(const std::string& name) {
  return counters_ == nullptr ? nullptr : &counters_->Get(name);
}

PositionEngine::TrackerState& PositionEngine::Tracker(std::string_view tracker_id) {
  auto it = trackers_.find(tracker_id);
  if (it != trackers_.end()) return it->second;
  TrackerState& state = trackers_[std::string(tracker_id)];
  if (options_.per_tracker_counters) {
    const auto per_tracker = [&](std::string_view counter) -> Counter* {
      const std::string name = service::TrackerCounterName(tracker_id, counter);
      return name.empty() ? nullptr : Register(name);
    };
    state.counters.observations_in = per_tracker("observations_in");
    state.counters.positions_out = per_tracker("positions_out");
    state.counters.rejected_invalid = per_tracker("rejected_invalid");
    state.counters.sequence_gaps = per_tracker("sequence_gaps");
  }
  return state;
}

CalibrationOutcome PositionEngine::ApplyCalibration(const msg::PublishedCalibration& calibration,
                                                    Status* why) {
  if (Status valid = ValidateCalibration(calibration); !valid.ok()) {
    Add(calibrations_ignored_);
    if (why != nullptr) *why = valid;
    return CalibrationOutcome::kInvalid;
  }
  TrackerState& state = Tracker(calibration.calibration.tracker_id);
  CalibrationOutcome outcome = CalibrationOutcome::kApplied;
  if (state.calibration != nullptr) {
    const msg::PublishedCalibration& current = *state.calibration;
    const bool same_id =
        calibration.calibration.calibration_id == current.calibration.calibration_id;
    if (calibration.version == current.version && same_id) return CalibrationOutcome::kDuplicate;
    if (calibration.version <= current.version) {
      if (same_id || calibration.created_ns <= current.created_ns) {
        Add(calibrations_ignored_);
        if (why != nullptr) {
          *why = FailedPrecondition("version " + std::to_string(calibration.version) +
                                    " is not newer than the current version " +
                                    std::to_string(current.version) + " (" +
                                    current.calibration.calibration_id + ")");
        }
        return CalibrationOutcome::kStale;
      }
      outcome = CalibrationOutcome::kAppliedAfterReset;
      if (why != nullptr) {
        *why = Status(StatusCode::kOk, "replaces version " + std::to_string(current.version) +
                                           " (" + current.calibration.calibration_id +
                                           ") created earlier: the calibration store was reset");
      }
    }
  }
  state.calibration = std::make_unique<msg::PublishedCalibration>(calibration);
  state.locator = TargetLocator(calibration.calibration.values);
  Add(calibrations_applied_);
  return outcome;
}

Outcome PositionEngine::Process(const ldst_Observation& idl, ldst_TargetPosition* position,
                                Status* why, const Result<std::string>& writer_tracker) {
  Add(observations_in_);
  Observation observation;
  msg::Screening screening = screen_.Check(idl, &observation, msg::NowNs(), writer_tracker);
  if (!screening.ok()) {
    Add(rejected_invalid_);
    if (counters_ != nullptr) Add(&counters_->Get("rejected." + screening.field));
    // Per-tracker counts for a tracker id the screen accepted (the rejection is about another
    // field), and never for more ids than the screen remembers: made-up ids grow nothing.
    const std::string_view tracker = bus::ViewFixed(idl.tracker_id);
    if (screening.field != "tracker_id" &&
        (trackers_.contains(tracker) || trackers_.size() < options_.screen.max_trackers)) {
      TrackerState& state = Tracker(tracker);
      Add(state.counters.observations_in);
      Add(state.counters.rejected_invalid);
    }
    if (why != nullptr) *why = std::move(screening.status);
    return Outcome::kRejectedInvalid;
  }
  TrackerState& state = Tracker(bus::ViewFixed(idl.tracker_id));
  Add(state.counters.observations_in);
  if (screening.skipped > 0) {
    Add(sequence_gaps_, screening.skipped);
    Add(state.counters.sequence_gaps, screening.skipped);
  }
  if (screening.restarted) Add(sequence_restarts_);

  if (observation.reference_id && !options_.include_references) {
    Add(references_skipped_);
    return Outcome::kSkippedReference;
  }
  LocateOptions options;
  options.calibration_covariance = state.calibration != nullptr
                                       ? &state.calibration->calibration.covariance
                                       : &options_.uncalibrated_covariance;
  Result<TargetFix> fix = LocateTarget(observation, state.locator, options);
  Status converted = fix.ok()
                         ? msg::TargetPositionToIdl(*fix, idl, state.calibration.get(), 0, position)
                         : fix.status();
  if (!converted.ok()) {
    Add(rejected_invalid_);
    Add(state.counters.rejected_invalid);
    if (why != nullptr) *why = std::move(converted);
    return Outcome::kRejectedInvalid;
  }
  Add(positions_out_);
  Add(state.counters.positions_out);
  return Outcome::kPositioned;
}

const msg::PublishedCalibration* PositionEngine::CurrentCalibration(
    std::string_view tracker_id) const {
  auto it = trackers_.find(tracker_id);
  return it == trackers_.end() ? nullptr : it->second.calibration.get();
}

}  // namespace ldst::positioning
