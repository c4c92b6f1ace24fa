#pragma once
// Internal to the gateway: calibration runs from creation to their end (runs.cpp).
//
// A run is either taken by a calibration service or ends. Its CalibrationRequest is sent when
// the run is created, to every calibration service that matches later (the request goes out
// again each second for a while after a new match, since a reader that has not discovered the
// writer yet drops a volatile sample), and each second while the run is PENDING. The service's
// first reply takes it (COLLECTING / RUNNING); a run still PENDING when its timeout has passed
// ends FAILED with UNAVAILABLE; one without a final reply by its deadline ends FAILED with
// DEADLINE_EXCEEDED. Every state a client was shown is written to the store first.

#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "gateway/gateway.hpp"
#include "gateway/request_writer.hpp"
#include "gateway/run_registry.hpp"
#include "gateway/store.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"

namespace ldst::gateway {

class RunCoordinator {
 public:
  RunCoordinator(const GatewayOptions* options, Store* store, RequestWriter* requests,
                 service::Counters* counters, service::Logger* logger)
      : options_(options),
        store_(store),
        requests_(requests),
        counters_(counters),
        logger_(logger) {}

  /// Tracks again the runs the store holds as in progress (start-up).
  Status Resume();
  /// Reserves the run's trackers, commits the PENDING run, starts tracking it and publishes its
  /// CalibrationRequest when a calibration service is matched (else Resend sends it once one
  /// matches). On error nothing stays reserved; a failed store write is answered as
  /// StoreWriteFailed does (RESOURCE_EXHAUSTED on a full disk).
  grpc::Status Start(RunRow* row);
  /// The run of `kind` as it is now: the live row while in progress (newer progress than the
  /// store), else the stored one; nullopt when there is none of that kind.
  Result<std::optional<RunRow>> Find(const std::string& run_id, RunKind kind) const;
  /// Replaces each stored row by its live row when the run is in progress.
  void Refresh(std::vector<RunRow>* rows) const;
  /// The runs in progress and their watchers (WatchCalibrationRun).
  RunRegistry& registry() { return registry_; }

  // ---- the DDS loop ------------------------------------------------------------------------
  /// Applies a reply to a run's request (PROGRESS or FINAL); replies to no run in progress are
  /// ignored.
  void OnReply(const ldst_CalibrationReply& reply);
  /// Re-sends requests: every run not terminal for a while after a new calibration service
  /// matched, and PENDING runs each second.
  void Resend();
  /// Ends FAILED the runs untaken past their timeout and those past their deadline.
  void CheckDeadlines();

 private:
  std::chrono::steady_clock::time_point DeadlineOf(const RunRow& row) const;
  Status PublishRequest(const RunRow& row);
  /// Updates an active run: the new state is written (always when terminal, else throttled),
  /// then published to the watchers; a terminal run is retired.
  void Update(const std::string& run_id, const RunRegistry::Update& update);
  void FailUntaken();

  const GatewayOptions* options_;
  Store* store_;
  RequestWriter* requests_;
  service::Counters* counters_;
  service::Logger* logger_;
  RunRegistry registry_;
  std::mutex sent_mutex_;
  std::map<std::string, std::chrono::steady_clock::time_point> last_sent_;  // by run id
  std::chrono::steady_clock::time_point resend_all_until_;                  // DDS loop
};

}  // namespace ldst::gateway
