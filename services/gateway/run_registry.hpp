#pragma once
// Internal to the gateway: the calibration runs in progress and their watchers.
//
// RunRegistry + RunWatch (WatchCalibrationRun, and the state of runs in progress): the
//    registry holds the runs not yet terminal; each state change is pushed to the run's
//    watchers, which write every change in order and finish (OK) after the terminal state.

#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "gateway/queued_writer.hpp"
#include "gateway/store.hpp"
#include "ldst/v1/ldst.grpc.pb.h"

namespace ldst::gateway {

/// The run's kind (RunRow::kind, set when the run was created).
inline RunKind KindOf(const RunRow& row) { return row.kind; }
/// The run's resource name: networkCalibrationRuns/{run} or trackers/{t}/calibrationRuns/{run}.
std::string NameOf(const RunRow& row);

class RunRegistry;

class RunWatch : public QueuedWriter<v1::CalibrationRun> {
 public:
  RunWatch(RunRegistry* registry, std::string run_id);
  const std::string& run_id() const { return run_id_; }
  /// Queues a state; after a terminal state the stream finishes once everything is written.
  void Push(const v1::CalibrationRun& run);

  void OnDone() override;

 private:
  void OnDrainedLocked() override;  // finishes OK after the terminal state

  RunRegistry* registry_;
  const std::string run_id_;
  bool terminal_queued_ = false;
};

/// The runs in progress (not terminal), one at most per tracker (a network run holds each of
/// its trackers), and their watchers (single-tracker runs only).
class RunRegistry {
 public:
  struct Active {
    RunRow row;
    std::chrono::steady_clock::time_point deadline;   ///< gateway-side give-up time
    std::chrono::steady_clock::time_point persisted;  ///< last time the row was written
    RunState persisted_state = RunState::kPending;
  };

  /// Claims the trackers (one, or a network run's) for a new run, all or none: kAborted naming
  /// the run in progress on the first one that has one.
  Status Reserve(const std::vector<std::string>& trackers, const std::string& run_id);
  /// Releases a reservation whose run could not be created.
  void Release(const std::vector<std::string>& trackers, const std::string& run_id);
  /// Starts tracking a run (reserved, or resumed from the store after a restart).
  void Activate(const RunRow& row, std::chrono::steady_clock::time_point deadline);

  std::optional<RunRow> Get(const std::string& run_id) const;
  /// Copies of the active runs, in run id order.
  std::vector<RunRow> ActiveRows() const;
  /// A copy of the active run with `update` applied (the registry is unchanged), or nullopt
  /// when the run is not active or `update` changed nothing. The run's updates all come from
  /// one thread at a time (the DDS loop), so Prepare -> persist -> Commit cannot interleave.
  using Update = std::function<bool(RunRow*)>;  // returns true when something changed
  std::optional<RunRow> Prepare(const std::string& run_id, const Update& update) const;
  /// Whether a run in `state` should be written now: a new state, or `every` elapsed since the
  /// last write; marks it written.
  bool ShouldPersist(const std::string& run_id, RunState state, std::chrono::milliseconds every);
  /// Makes `row` the run's state and pushes it to the run's watchers; a terminal state frees
  /// the tracker for a new run. Call after the row was written when it had to be.
  void Commit(const RunRow& row);
  /// Forgets a terminal run (after its row was committed).
  void Retire(const std::string& run_id);
  /// Runs whose deadline passed.
  std::vector<std::string> Expired(std::chrono::steady_clock::time_point now) const;

  /// Registers a watcher. If the run is active its current state is pushed (under the lock, so
  /// no change is missed) and true returned; false when the run is not active.
  bool Watch(RunWatch* watch);
  void Unwatch(RunWatch* watch);
  void CloseAll(const grpc::Status& status);

 private:
  mutable std::mutex mutex_;
  std::map<std::string, Active> active_;            // run id ->
  std::map<std::string, std::string> by_tracker_;   // tracker id -> run id (reserved/active)
  std::multimap<std::string, RunWatch*> watchers_;  // run id ->
  bool closed_ = false;
};

}  // namespace ldst::gateway
