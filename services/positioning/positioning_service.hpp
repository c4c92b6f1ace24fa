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
// window. The Observation reader depends on state_file: unset, it is volatile (live
// observations only: a restart loses the observations of its own outage, and counts none of
// them); set, it is a replay reader (like the calibration service's) and a restart receives
// each ingest writer's window again: the restart marks (restart_marks.hpp, in state_file)
// skip what was handled before the restart (counter replay_skipped), the rest is positioned
// once, and the sequence numbers the window no longer held are counted (restart_missed, warn
// restart_observations_missed). A writer that matches again (a partition healed) replays its
// window too: the same marks skip it. The position chain goes on across the restart (the first
// position names the last one before it), so the gateway records a gap when a position sent
// just before the kill never reached it. Before taking the replay, the start waits up to
// calibration_wait_ms for the current calibrations, so the outage's observations are
// positioned with them.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>

#include <dds/dds.h>

#include "base/result.hpp"
#include "io/json.hpp"
#include "position_engine.hpp"
#include "restart_marks.hpp"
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
///    "state_file": "", "calibration_wait_ms": 1000,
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
  /// Where the restart marks live (restart_marks.hpp); "" = none: the Observation reader is
  /// live and a restart loses the observations of its outage. Set, the reader is a replay
  /// reader and a restart positions the outage's observations (those still in the window),
  /// each once.
  std::string state_file;
  /// With a state_file: how long the start waits for the current calibrations before taking
  /// the replayed observations, [0, 60000].
  std::int64_t calibration_wait_ms = 1000;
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
  Status HoldForCalibrations();
  const WriterGuid& WriterOf(dds_instance_handle_t publication);
  RestartMarks::Mark& NewMark(std::string_view tracker);
  void NoteMissed(const RestartMarks::Mark& mark, std::uint64_t sequence, std::uint64_t missed);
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
  std::atomic<std::uint64_t>* replay_skipped_ = nullptr;
  /// Per tracker: the writer and sequence handled last, and the observation_sequence of the
  /// last TargetPosition written (the chain); in state_file when one is set.
  std::unique_ptr<RestartMarks> marks_;
  /// The GUID of each Observation writer (by its publication handle), the last one looked up.
  std::unordered_map<dds_instance_handle_t, WriterGuid> writer_guids_;
  dds_instance_handle_t last_publication_ = 0;
  WriterGuid last_guid_{};
};

}  // namespace ldst::positioning
