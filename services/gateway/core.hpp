#pragma once
// Internal to the gateway: the state shared by the DDS loop (gateway.cpp, runs.cpp) and the
// gRPC handlers (service.cpp).

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "bus/bus.hpp"
#include "gateway/access_policy.hpp"
#include "gateway/gaps.hpp"
#include "gateway/gateway.hpp"
#include "gateway/process_report.hpp"
#include "gateway/store.hpp"
#include "gateway/streams.hpp"
#include "ldst/v1/ldst.grpc.pb.h"
#include "service/clock_offset.hpp"
#include "service/replay_trackers.hpp"
#include "service/status.hpp"

namespace ldst::gateway {

class TrackerApiService;
class WebServer;

/// The observer's pose from a tracker's latest Observation (WGS-84; the INS heading reading,
/// uncalibrated). The web page draws the tracker there.
struct ObserverPose {
  std::int64_t stamp_ns = 0;  ///< Observation.stamp_ns, UTC ns
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double height_m = 0.0;     ///< above the WGS-84 ellipsoid
  double heading_rad = 0.0;  ///< clockwise from true north
};

/// What the gateway knows about one tracker.
struct TrackerInfo {
  std::int64_t last_seen_ns = 0;
  std::string current_calibration_id;
  std::int64_t current_version = 0;
  std::map<std::string, std::uint64_t> counters;  ///< "<process_kind>.<counter>" from ProcessStatus
  /// process_id -> that process's clock minus this host's, from its heartbeats.
  std::map<std::string, service::ClockOffsetEstimator> clocks;
  std::optional<ObserverPose> pose;  ///< from the latest Observation seen; none before one
  /// A process whose latest ProcessStatus lists this tracker as degraded (ProcessStatus.trackers).
  struct Degraded {
    std::string reason;            ///< "<process_kind>: <reason>" (Tracker.degraded_reasons)
    std::int64_t received_ns = 0;  ///< that heartbeat's arrival (gateway clock)
  };
  std::map<std::string, Degraded> degraded;  ///< by process_id
};

/// Tracker.degraded counts a process's listing while its heartbeats keep coming: one silent this
/// long (killed, or cut off) no longer degrades the tracker it listed.
inline constexpr std::int64_t kDegradedStaleNs = 10'000'000'000;

/// A process silent this long is dropped from Core::Processes() (a new run of a process has a
/// new process_id; without this the list would grow with every restart).
inline constexpr std::int64_t kForgetProcessAfterNs = 3600LL * 1'000'000'000;

/// A tracker's clock offset past this is logged (warn) and flagged in Tracker.clock_offset_warning.
inline constexpr std::int64_t kClockOffsetWarnNs = 50'000'000;

class Core {
 public:
  Core(GatewayOptions options, service::Logger* logger);
  ~Core();

  Status Start();
  Status Run(const bus::GuardCondition* stop);
  void RequestStop();
  void Shutdown();

  // ---- used by the gRPC handlers -----------------------------------------------------------
  const GatewayOptions& options() const { return options_; }
  Store& store() { return *store_; }
  service::Counters& counters() { return counters_; }
  service::Logger& logger() { return *logger_; }
  PositionHub& hub() { return hub_; }
  RunRegistry& runs() { return runs_; }
  int port() const { return port_; }
  /// The HTTP port of the web view; 0 when it is off (GatewayOptions::http.listen "").
  int http_port() const;
  const bus::Participant& participant() const { return *participant_; }

  /// Publishes a catalog entry (deleted: then disposes the instance).
  Status PublishReferencePoint(const ReferencePointRow& row, bool deleted);
  /// A store write of an API call (`what`, e.g. "CreateReferencePoint") failed: logged
  /// (store_write_failed, with the gRPC code) and counted (store_write_failed). Returns the
  /// answer: RESOURCE_EXHAUSTED when the store's disk is full (Store::disk_full()), otherwise
  /// `status` as ToGrpc maps it.
  grpc::Status StoreWriteFailed(std::string_view what, const Status& status);
  /// kUnavailable when no calibration service reads CalibrationRequest.
  Status CheckCalibrationService() const;
  /// Reserves the tracker, commits the PENDING run, starts tracking it and publishes its
  /// CalibrationRequest when a calibration service is matched (else ResendRuns sends it once
  /// one matches). On error nothing stays reserved; a failed store write is answered as
  /// StoreWriteFailed does (RESOURCE_EXHAUSTED on a full disk).
  grpc::Status StartRun(RunRow* row);
  /// Sends an ACTIVATE request and finishes `reactor` when the service republished the set
  /// (or with DEADLINE_EXCEEDED after activate_timeout_ms / the service's error); `audit` is
  /// written with the final status.
  void StartActivation(const std::string& tracker_id, const std::string& calibration_id,
                       grpc::ServerUnaryReactor* reactor, v1::Calibration* response,
                       AuditRecordRow audit);

  // ---- access (grpc_access.cpp) ------------------------------------------------------------
  const AccessPolicy& access() const { return *access_; }
  /// Identifies the caller and checks its role for `method`; a denial is logged with the
  /// identity and counted (access_unauthenticated / access_denied).
  AccessDecision Authorize(grpc::CallbackServerContext* context, std::string_view method);
  /// Authorize() as a gRPC status: nullopt when allowed.
  std::optional<grpc::Status> Deny(grpc::CallbackServerContext* context, std::string_view method);
  /// Appends an audit record (fills in its id); a failure is logged and counted
  /// (audit_records_failed), the call's result stands.
  void WriteAudit(AuditRecordRow* record);

  std::map<std::string, TrackerInfo> Trackers() const;
  std::optional<TrackerInfo> Tracker(const std::string& tracker_id) const;
  /// The latest ProcessStatus of every process heard from within kForgetProcessAfterNs (those
  /// silent longer are dropped here), ordered by process_id.
  std::vector<ProcessReport> Processes();

 private:
  struct Activation {
    std::string request_id;
    std::string tracker_id;
    std::string calibration_id;
    std::int64_t version_before = 0;
    std::chrono::steady_clock::time_point deadline;
    grpc::ServerUnaryReactor* reactor = nullptr;
    v1::Calibration* response = nullptr;
    bool replied_ok = false;
    AuditRecordRow audit;  ///< written with the final status
  };
  /// Writes the activation's audit record with `status`, then finishes its call.
  void FinishActivation(Activation* a, const grpc::Status& status);

  Status CreateBus();
  Status StartServer();
  Status StartWeb();
  Status RepublishCatalog();
  Status ResumeRuns();
  std::chrono::steady_clock::time_point DeadlineOf(const RunRow& row) const;
  Status PublishRequest(const RunRow& row);

  void DrainPositions();
  void DrainObservations();
  void DrainCalibrations();
  void DrainReplies();
  void ReplyToActivation(const ldst_CalibrationReply& reply, const std::string& request_id);
  /// Applies a reply to its run; true when something changed.
  static bool ApplyReply(const ldst_CalibrationReply& reply, RunRow* row);
  /// Re-sends requests: every run not terminal for a while after a new calibration service
  /// matched, and PENDING runs each second (runs.cpp).
  void ResendRuns();
  /// Ends FAILED/UNAVAILABLE the runs still PENDING past their timeout.
  void FailUntakenRuns();
  void CheckGaps();
  void DrainStatus();
  void CheckDeadlines();
  /// Updates an active run: the new state is written (always when terminal, else throttled),
  /// then published to the watchers; a terminal run is retired.
  void UpdateRun(const std::string& run_id, const RunRegistry::Update& update);
  void FinishActivations(const std::string& tracker_id, const std::string& calibration_id,
                         std::int64_t version);
  void SeeTracker(const std::string& tracker_id, std::int64_t seen_ns);

  GatewayOptions options_;
  std::optional<AccessPolicy> access_;
  service::Logger* logger_;
  service::Counters counters_;
  std::unique_ptr<Store> store_;

  std::optional<bus::Participant> participant_;
  std::optional<bus::Topic<ldst_TargetPosition>> position_topic_;
  std::optional<bus::Topic<ldst_Observation>> observation_topic_;
  std::optional<bus::Topic<ldst_CalibrationParameters>> calibration_topic_;
  std::optional<bus::Topic<ldst_CalibrationRequest>> request_topic_;
  std::optional<bus::Topic<ldst_CalibrationReply>> reply_topic_;
  std::optional<bus::Topic<ldst_ReferencePoint>> reference_topic_;
  std::optional<bus::Topic<ldst_ProcessStatus>> status_topic_;
  std::optional<bus::Reader<ldst_TargetPosition>> position_reader_;
  std::optional<service::ReplayTrackers> position_trackers_;  ///< trackers position_reader_ has
  std::optional<bus::Reader<ldst_Observation>> observation_reader_;
  std::optional<bus::WriterTrackers> observation_writers_;  ///< the tracker each writer is bound to
  msg::ObservationScreen observation_screen_;  ///< the DDS loop's; before a tracker is "seen"
  std::optional<bus::Reader<ldst_CalibrationParameters>> calibration_reader_;
  std::optional<bus::Reader<ldst_CalibrationReply>> reply_reader_;
  std::optional<bus::Reader<ldst_ProcessStatus>> status_reader_;
  std::optional<bus::Writer<ldst_CalibrationRequest>> request_writer_;
  std::optional<bus::Writer<ldst_ReferencePoint>> reference_writer_;
  std::vector<bus::ReadCondition> conditions_;
  std::optional<bus::GuardCondition> stop_guard_;
  std::optional<bus::WaitSet> waitset_;
  std::unique_ptr<service::StatusPublisher> status_publisher_;
  std::mutex request_mutex_;  // serialises CalibrationRequest writes (sample build + write)
  std::map<std::string, std::chrono::steady_clock::time_point> last_sent_;  // by run id (mutex)
  std::uint32_t matched_total_ = 0;  // publication-matched total_count seen (DDS loop)
  std::chrono::steady_clock::time_point resend_all_until_;
  GapDetector gaps_{std::chrono::milliseconds(2000)};
  std::chrono::steady_clock::time_point next_gap_check_;

  PositionHub hub_;
  RunRegistry runs_;

  mutable std::mutex trackers_mutex_;
  std::map<std::string, TrackerInfo> trackers_;
  std::map<std::string, ProcessReport> processes_;  // by process_id (trackers_mutex_)

  std::mutex activations_mutex_;
  std::vector<Activation> activations_;

  std::unique_ptr<TrackerApiService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<WebServer> web_;  // after server_: it calls it through an in-process channel
  int port_ = 0;
  bool shut_down_ = false;
};

}  // namespace ldst::gateway
