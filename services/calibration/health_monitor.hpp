#pragma once
// Calibration health in ldst-calibration (issue 24): every tracker's live reference sightings
// tested against its current calibration (estimation/calibration_health.hpp: a chi-square test
// of the residuals over a sliding window). This service runs it because it is the one that holds
// both inputs: the reference catalog and each tracker's current calibration (it makes them
// current), and it screens every reference sighting already. No DDS here: the service feeds it
// and publishes Flagged() in its ProcessStatus (state DEGRADED, ProcessStatus.trackers).
//
// A tracker is tested once it has a current calibration; a new current calibration (a run, a
// network run, an activation, continuous mode, or the stored one at start-up) starts its test
// over and lowers its flag. Counters: health_tests, health_alarms, health_untestable (window
// covariance not positive definite, or a sighting the model cannot evaluate), and
// "<tracker>/health_alarms". An alarm is logged (warn "calibration_health_alarm").

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "estimation/calibration_health.hpp"
#include "messages/messages.hpp"
#include "model/observation.hpp"
#include "model/positioning.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"

namespace ldst::calibration {

struct HealthConfig {
  bool enabled = true;
  HealthOptions test;  ///< window (sightings), false_alarm_probability (per test)
};

class HealthMonitor {
 public:
  HealthMonitor(HealthConfig config, service::Counters* counters, service::Logger* logger);

  /// `current` is now its tracker's current calibration.
  void SetCalibration(const msg::PublishedCalibration& current);
  /// Tests a reference sighting (reference_id set, screened) against its tracker's current
  /// calibration; `catalog` has its point. Nothing when the tracker has none.
  void CheckReference(const Observation& sighting, std::int64_t stamp_ns,
                      const std::vector<ReferencePoint>& catalog);
  /// Tests any sighting of a known point (e.g. an associated common target against its network
  /// estimate) for `tracker_id`. Nothing when the tracker has no current calibration.
  void Check(const std::string& tracker_id, const HealthSighting& sighting);

  /// (tracker_id, reason) of every flagged tracker, by tracker_id.
  std::vector<std::pair<std::string, std::string>> Flagged() const;

 private:
  struct Tracker {
    explicit Tracker(CalibrationHealthTest t) : test(std::move(t)) {}
    CalibrationHealthTest test;
    TargetLocator locator;
    std::string calibration_id;
    std::int64_t version = 0;
    std::string reason;  ///< set when flagged
  };

  HealthConfig config_;
  service::Counters* counters_;
  service::Logger* logger_;
  std::map<std::string, Tracker> trackers_;
};

}  // namespace ldst::calibration
