#pragma once
// Server-streaming calls of the gateway, on the gRPC callback API.
//
//  * PositionHub + PositionStream (StreamTargetPositions): the DDS loop hands every received
//    TargetPosition to the hub, which copies it into the queue of each matching stream and
//    returns at once. Each stream writes one message at a time from its own bounded queue; when
//    a client reads too slowly the queue drops its oldest positions (counted per stream, in the
//    trailing metadata "ldst-dropped-positions", and in the gateway counter
//    stream_positions_dropped), so a slow client never blocks the DDS loop or other clients.
//    Counters streams_opened and streams_closed: their difference is the streams open now.
//  * RunRegistry + RunWatch (WatchCalibrationRun, and the state of runs in progress): the
//    registry holds the runs not yet terminal; each state change is pushed to the run's
//    watchers, which write every change in order and finish (OK) after the terminal state.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "gateway/queued_writer.hpp"
#include "gateway/store.hpp"
#include "ldst/v1/ldst.grpc.pb.h"
#include "service/counters.hpp"

namespace ldst::gateway {

class PositionHub;

class PositionStream : public QueuedWriter<v1::TargetPosition> {
 public:
  /// Registers itself with the hub. tracker_id / target_id "" = all.
  PositionStream(grpc::CallbackServerContext* context, PositionHub* hub, std::string tracker_id,
                 std::string target_id, std::size_t queue_depth, service::Counters* counters);

  bool Matches(std::string_view tracker_id, std::string_view target_id) const;
  /// Queues one position (drops the oldest queued one when full). Never blocks on the client.
  void Push(const v1::TargetPosition& position);

  void OnDone() override;

 private:
  void BeforeFinishLocked() override;  // the drop count goes into the trailers

  grpc::CallbackServerContext* context_;
  PositionHub* hub_;
  const std::string tracker_id_, target_id_;
  const std::size_t queue_depth_;
  service::Counters* counters_;
  std::uint64_t dropped_ = 0;
};

class PositionHub {
 public:
  // The stream counters (streams_opened, ...) are each PositionStream's, not the hub's.
  /// Converts the sample once and queues it on every matching stream.
  void Publish(const PositionRecord& position);
  /// Ends every stream (shutdown); later Add()s are finished at once.
  void CloseAll(const grpc::Status& status);
  std::size_t size() const;

 private:
  friend class PositionStream;
  /// false when the hub is closed (the stream is then finished by the caller).
  bool Add(PositionStream* stream);
  void Remove(PositionStream* stream);

  mutable std::mutex mutex_;
  std::set<PositionStream*> streams_;
  bool closed_ = false;
};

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
