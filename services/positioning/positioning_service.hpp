#pragma once
// ldst-positioning: subscribes Observation (every tracker) and CalibrationParameters, publishes
// one TargetPosition per target sighting with its tracker's current calibration applied.
//
// One thread: a WaitSet wakes on Observation data, CalibrationParameters data or the shutdown
// signal (SIGINT/SIGTERM); nothing runs in DDS listeners. Calibrations are taken before
// observations on every wake-up and between observation batches, so a new calibration applies
// from the next observation taken. Observations are taken in batches (take_batch) for
// throughput. A ProcessStatus heartbeat with the counters goes out every status_period_ms.
//
// Replay window: the TargetPosition writer is transient-local (bus/qos.hpp kTargetPositions):
// it keeps the site's replay window, ReplayWindow::Depth() positions per tracker
// (bus/replay_window.hpp, LDST_REPLAY_*), and a gateway that (re)joins receives them, so a
// gateway outage shorter than the window loses nothing. Each position names its tracker's
// previous one (previous_observation_sequence) so that the gateway can record a gap past the
// window. The Observation reader is volatile: this process takes live observations only (a
// restart of positioning loses the observations of its own outage; the gateway records that
// gap too).

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "base/result.hpp"
#include "io/json.hpp"
#include "position_engine.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"
#include "service/matched_writers.hpp"

namespace ldst::positioning {

/// The config file (a JSON object; every member optional, flags override it):
///   {"domain": 0, "log_level": "info", "process_id": "",
///    "include_references": false, "per_tracker_counters": true,
///    "take_batch": 1024, "write_batch": true,
///    "status_period_ms": 1000, "reject_log_per_s": 10,
///    "uncalibrated_attitude_sigma_deg": 0.2, "uncalibrated_installation_sigma_deg": 0.2,
///    "observations": {"trackers": [], "max_future_s": 86400, "max_trackers": 4096}}
///    (service/screen_config.hpp)
struct PositioningConfig {
  std::int64_t domain = 0;           ///< DDS domain id
  std::string log_level = "info";    ///< debug | info | warn | error
  std::string process_id;            ///< ProcessStatus key; "" = positioning@<host>/<pid>
  bool include_references = false;   ///< also publish positions of reference sightings
  bool per_tracker_counters = true;  ///< counters "<tracker_id>/<name>" beside the totals
  std::int64_t take_batch = 1024;    ///< Observations taken per read, [1, 65536]
  /// Pack the positions of one taken batch into as few datagrams as fit and send them when the
  /// batch is done (Cyclone write batching, for the TargetPosition writer only); false = one
  /// send per position.
  bool write_batch = true;
  std::int64_t status_period_ms = 1000;  ///< ProcessStatus period, [100, 60000]
  std::int64_t reject_log_per_s = 10;    ///< rejection log lines per second at most (rest counted)
  /// A tracker's prior attitude (tilt) and installation uncertainty, 1 sigma per parameter in
  /// degrees, carried into the covariance of every position made while no calibration is
  /// applied (model/parameters.hpp UncalibratedPrior); 0 = sensor noise only.
  double uncalibrated_attitude_sigma_deg = 0.2;
  double uncalibrated_installation_sigma_deg = 0.2;
  msg::ScreenOptions observations;  ///< allow-list and clock limit of received Observations
};

/// Reads the config object; InvalidArgument naming the member ("positioning.take_batch: ...").
Status ReadPositioningConfig(const io::JsonValue& json, PositioningConfig* config);
/// Range checks of the values (after flags were applied); the message names the member.
Status ValidatePositioningConfig(const PositioningConfig& config);
/// The config-file part of --help.
const char* PositioningConfigHelp();

class PositioningService {
 public:
  /// Joins the domain and creates the topics, readers, writers and the shutdown signal.
  static Result<std::unique_ptr<PositioningService>> Create(const PositioningConfig& config,
                                                            service::Logger* logger);
  ~PositioningService();

  /// Runs the loop until SIGINT/SIGTERM (or Stop()); Ok on a clean stop.
  Status Run();
  /// Asks Run() to return (thread-safe).
  void Stop();

  service::Counters& counters() { return counters_; }

 private:
  struct Bus;
  PositioningService(const PositioningConfig& config, service::Logger* logger);
  Status DrainCalibrations();
  Status DrainObservations();
  void LogRejection(const ldst_Observation& observation, const Status& why);
  /// The Observation reader's SAMPLE_LOST / SAMPLE_REJECTED totals into the counters
  /// observations_lost_in_dds / observations_rejected_by_reader.
  void NoteReaderLosses();

  PositioningConfig config_;
  service::Logger* logger_;
  service::Counters counters_;
  PositionEngine engine_;
  std::unique_ptr<Bus> bus_;
  std::atomic<std::uint64_t>* take_batches_ = nullptr;
  std::atomic<std::uint64_t>* observations_lost_in_dds_ = nullptr;
  std::atomic<std::uint64_t>* observations_rejected_by_reader_ = nullptr;
  std::int64_t reject_window_start_ns_ = 0;
  std::int64_t reject_logged_in_window_ = 0;
  std::uint64_t reject_suppressed_ = 0;
  service::MatchedWritersLog matched_writers_;
  /// Per tracker: observation_sequence of the last TargetPosition written (0 = none yet).
  std::map<std::string, std::uint64_t, std::less<>> last_published_;
};

}  // namespace ldst::positioning
