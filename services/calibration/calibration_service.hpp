#pragma once
// ldst-calibration: keeps every reference sighting and the ReferencePoint catalog in SQLite,
// answers CalibrationRequests with the core estimators and publishes CalibrationParameters
// (transient-local: the current set per tracker, republished from the store at start-up).
//
// Protocol (idl/ldst.idl CalibrationRequest / CalibrationReply):
//   kind RUN, model "paper" | "tilt" | "euler": a run, over the stored sightings in
//     [window_start_ns, window_end_ns) when window_end_ns > 0, else over the next collect_count
//     reference sightings of the tracker (PROGRESS replies, phase COLLECTING, while collecting,
//     one with phase ESTIMATING when the estimator starts; FAILED_PRECONDITION "timed out after
//     N ms with k of M sightings" after timeout_ms).
//   kind ACTIVATE with calibration_id: that calibration becomes current again under a NEW
//     version (NOT_FOUND when the tracker has no such id).
//   kind NETWORK with tracker_ids (calibration_network.cpp): the listed trackers together, by
//     EstimateNetwork over their stored common-target and reference sightings in the window, or
//     over the next collect_count common-target sightings of EVERY listed tracker (PROGRESS
//     with the fewest collected); FINAL OK with calibrations (one per tracker, stored in one
//     transaction before any is published) and targets; FAILED_PRECONDITION when a tracker has
//     no sighting or no usable estimate (nothing stored or published); ABORTED when a listed
//     tracker has a run in progress (and a RUN for a tracker of a network run in progress).
//   A repeated request_id (the gateway re-sends runs not finished) is the same request: the
//     run's latest progress, or its final reply, is sent again (the last 1024 request ids).
//   FINAL reply: OK with calibration_id and result = cal.json (CalibrationToJson) plus "version";
//   INVALID_ARGUMENT (bad model/params/window), FAILED_PRECONDITION (too few or unobservable
//   sightings; message has the observability report), ABORTED (a run for that tracker is in
//   progress), NOT_FOUND (activate of an unknown id), IO_ERROR (the store failed).
//
// Threads: one loop thread owns DDS, the store and the state; each run's estimation runs on a
// worker thread that hands its result back through a guard condition. Nothing blocks in a
// listener. Optional continuous mode updates a RecursiveEstimator per tracker on every reference
// sighting and publishes a new calibration every publish_every applied updates.
// Calibration health (health_monitor.hpp): every screened reference sighting of a tracker with a
// current calibration is tested against it; a flagged tracker makes the ProcessStatus DEGRADED,
// named in its message and listed in ProcessStatus.trackers with the reason, until a new
// calibration of that tracker becomes current.

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "calibration_run.hpp"
#include "calibration_store.hpp"
#include "estimation/network_estimator.hpp"
#include "health_monitor.hpp"
#include "io/json.hpp"
#include "messages/observation_screen.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"
#include "service/matched_writers.hpp"

namespace ldst::calibration {

struct ContinuousConfig {
  bool enabled = false;
  std::string model = "tilt";       ///< paper | tilt | euler
  std::vector<std::string> params;  ///< [] = the model's set; or a list / +/- items
  double random_walk_psd = 0.0;     ///< attitude-error random walk, rad^2/s
  std::int64_t publish_every = 50;  ///< applied updates between publications, >= 1
};

/// The config file (a JSON object; every member optional, flags override it):
///   {"domain": 0, "log_level": "info", "process_id": "", "database": "ldst-calibration.db",
///    "min_sightings": 2, "default_timeout_ms": 60000, "progress_interval_ms": 250,
///    "status_period_ms": 1000, "max_window_sightings": 100000,
///    "continuous": {"enabled": false, "model": "tilt", "params": [], "random_walk_psd": 0,
///                   "publish_every": 50},
///    "health": {"enabled": true, "window": 5, "false_alarm_probability": 1e-7},
///    "observations": {"trackers": [], "max_future_s": 86400, "max_trackers": 4096},
///    "lds": {"range_linearity": 0.0015, "linearity_threshold_m": 300,
///            "range_noise_sigma_m": 0.005}}
struct CalibrationConfig {
  std::int64_t domain = 0;
  std::string log_level = "info";
  std::string process_id;  ///< "" = calibration@<host>/<pid>
  std::string database = "ldst-calibration.db";
  std::int64_t min_sightings = 2;           ///< fewer usable sightings: FAILED_PRECONDITION
  std::int64_t default_timeout_ms = 60000;  ///< collect mode with timeout_ms = 0
  std::int64_t progress_interval_ms = 250;  ///< at most one progress reply per interval
  std::int64_t status_period_ms = 1000;
  std::int64_t max_window_sightings = 100000;  ///< window runs use at most this many
  ContinuousConfig continuous;
  HealthConfig health;              ///< calibration health of every tracker (health_monitor.hpp)
  msg::ScreenOptions observations;  ///< allow-list and clock limit (service/screen_config.hpp)
  /// The trackers' LDS (data sheet) for network runs: linearity bound, its threshold, white
  /// noise (estimation/network_estimator.hpp LdsLinearity); the simulator's LDS by default.
  LdsLinearity lds{0.0015, 300.0, 0.005};
};

Status ReadCalibrationConfig(const io::JsonValue& json, CalibrationConfig* config);
Status ValidateCalibrationConfig(const CalibrationConfig& config);
const char* CalibrationConfigHelp();

class CalibrationService {
 public:
  /// Opens the store, joins the domain, creates the endpoints and republishes the stored
  /// current calibration of every tracker.
  static Result<std::unique_ptr<CalibrationService>> Create(const CalibrationConfig& config,
                                                            service::Logger* logger);
  ~CalibrationService();

  /// Runs until SIGINT/SIGTERM (or Stop()); Ok on a clean stop.
  Status Run();
  void Stop();

  service::Counters& counters() { return counters_; }

 private:
  struct Bus;
  struct ActiveRun;
  struct Finished;
  struct Continuous;
  struct NetworkRun;
  /// A reply's members (a FINAL reply as remembered for a repeated request).
  struct FinalReply {
    int status_code = 0;
    std::string message;
    std::string calibration_id;
    std::string result;
    std::vector<ldst_NetworkCalibrationResult> calibrations;  ///< NETWORK OK
    std::vector<ldst_NetworkTargetResult> targets;            ///< NETWORK OK
  };

  CalibrationService(const CalibrationConfig& config, service::Logger* logger,
                     CalibrationStore store);
  Status RepublishCurrent();
  Status DrainCatalog();
  Status DrainObservations();
  Status DrainRequests();
  void HandleRequest(const ldst_CalibrationRequest& request);
  void Activate(const RunSpec& spec);
  void StartWorker(ActiveRun& run, std::vector<Observation> sightings);
  void CheckCollecting(bool stopping);
  void FinishRuns();
  void StoreCommonTargetSightings(const std::vector<StoredSighting>& common);
  void Feed(const StoredSighting& sighting);
  void FeedContinuous(const StoredSighting& sighting);
  /// Stores `calibration` as its tracker's current set under the next version, with `report`
  /// plus that "version" as its report_json, then publishes it. Returns the version.
  Result<std::int64_t> MakeCurrent(StoredCalibration calibration, io::JsonValue report);
  /// Sends a FINAL reply and remembers it for a repeated request.
  void ReplyFinal(const std::string& request_id, FinalReply reply);
  void ReplyProgress(const ActiveRun& run);
  void SendReply(const std::string& request_id, const FinalReply& reply,
                 const ldst_CalibrationProgress* progress);
  void AnswerRepeated(const std::string& request_id, const std::optional<FinalReply>& final_reply);
  void ReplyError(const std::string& request_id, const Status& status);
  std::vector<ReferencePoint> Catalog() const;

  // ---- network runs (calibration_network.cpp) ----------------------------------------------
  /// The request id of the run (single or network) holding `tracker_id`, or "".
  std::string RunHolding(const std::string& tracker_id) const;
  void StartNetworkRun(RunSpec spec);
  /// Hands new sightings to the network runs collecting them.
  void FeedNetwork(const std::vector<StoredSighting>& common,
                   const std::vector<StoredSighting>& references);
  /// Starts the estimation of the collect runs that have their sightings; fails the ones past
  /// their timeout (or all, when stopping); sends progress.
  void CheckNetworkRuns(bool stopping);
  void ReplyNetworkProgress(const NetworkRun& run);
  /// Estimates, stores every tracker's calibration in one transaction, then publishes them and
  /// replies; on any failure nothing is stored or published.
  void FinishNetworkRun(const RunSpec& spec, const std::vector<Observation>& sightings);
  /// Stores the calibrations as their trackers' current sets (one transaction), then publishes
  /// each. Returns their versions.
  Result<std::vector<std::int64_t>> MakeCurrentTogether(std::vector<StoredCalibration> all,
                                                        const std::vector<io::JsonValue>& reports);
  void NoteStoreError(const Status& status);
  /// The heartbeat (at most once per status_period_ms): DEGRADED with the store error and the
  /// trackers calibration health flags, RUNNING otherwise.
  void PublishStatus();

  CalibrationConfig config_;
  service::Logger* logger_;
  service::Counters counters_;
  service::MatchedWritersLog matched_writers_;
  CalibrationStore store_;
  std::unique_ptr<Bus> bus_;
  std::map<std::string, ReferencePoint> catalog_;           ///< not deleted, by reference_id
  std::map<std::string, std::unique_ptr<ActiveRun>> runs_;  ///< by tracker_id
  std::map<std::string, std::unique_ptr<NetworkRun>> network_runs_;  ///< by request_id
  msg::ObservationScreen screen_;  ///< every received Observation passes it
  HealthMonitor health_;           ///< live reference sightings against the current calibrations
  std::map<std::string, std::unique_ptr<Continuous>> continuous_;
  /// Request ids seen (the last kRecentRequests), with their final reply once sent.
  std::map<std::string, std::optional<FinalReply>> recent_requests_;
  std::deque<std::string> recent_order_;
  std::mutex finished_mutex_;
  std::vector<std::unique_ptr<Finished>> finished_;  ///< from the workers
  std::string last_error_;
};

}  // namespace ldst::calibration
