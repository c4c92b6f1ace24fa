#pragma once
// Internal to the gateway: the DDS loop. It waits on the gateway's readers (bus_endpoints.hpp)
// and hands what it takes to the part that owns it: positions to the intake (one call per
// wake), observations, process status and calibration sets to the tracker directory,
// calibration sets also to the store and the activations waiting for them, replies to the
// activation or run that sent the request. Between wakes it resends requests, ends runs and
// activations past their deadlines, records settled gaps and publishes the gateway's own
// ProcessStatus. Nothing it does waits for a gRPC client.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "bus/bus.hpp"
#include "gateway/activations.hpp"
#include "gateway/bus_endpoints.hpp"
#include "gateway/position_intake.hpp"
#include "gateway/run_coordinator.hpp"
#include "gateway/store.hpp"
#include "gateway/tracker_directory.hpp"
#include "messages/observation_screen.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"
#include "service/replay_trackers.hpp"
#include "service/status.hpp"

namespace ldst::gateway {

/// The parts the DDS loop feeds.
struct BridgeSinks {
  PositionIntake* positions;
  TrackerDirectory* trackers;
  RunCoordinator* runs;
  Activations* activations;
  Store* store;  ///< calibration sets are recorded here
};

class BusBridge {
 public:
  BusBridge(GatewayBus* bus, const msg::ScreenOptions& observations, BridgeSinks sinks,
            service::Counters* counters, service::Logger* logger);
  /// Creates the gateway's ProcessStatus publisher (process_id "" = gateway@host/pid).
  Status Start(const std::string& process_id);
  /// Runs the loop until `stop` (may be null) or RequestStop() triggers; `serving` is the
  /// ProcessStatus message while running.
  Status Run(const bus::GuardCondition* stop, const std::string& serving);
  void RequestStop();

 private:
  void DrainPositions();
  void DrainObservations();
  void DrainCalibrations();
  void DrainReplies();
  void DrainStatus();

  GatewayBus* bus_;
  BridgeSinks sinks_;
  service::Counters* counters_;
  service::Logger* logger_;
  msg::ObservationScreen observation_screen_;                 ///< before a tracker is "seen"
  std::optional<service::ReplayTrackers> position_trackers_;  ///< trackers the replay reader has
  std::optional<bus::WriterTrackers> observation_writers_;  ///< the tracker each writer is bound to
  std::unique_ptr<service::StatusPublisher> status_publisher_;
};

}  // namespace ldst::gateway
