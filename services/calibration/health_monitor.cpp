#include "health_monitor.hpp"

#include <cmath>

#include <fmt/format.h>

#include "estimation/sighting.hpp"

namespace ldst::calibration {

HealthMonitor::HealthMonitor(HealthConfig config, service::Counters* counters,
                             service::Logger* logger)
    : config_(std::move(config)), counters_(counters), logger_(logger) {
  for (const char* name : {"health_tests", "health_alarms", "health_untestable"})
    counters_->Get(name);
}

void HealthMonitor::SetCalibration(const msg::PublishedCalibration& current) {
  if (!config_.enabled) return;
  const Calibration& c = current.calibration;
  auto it = trackers_.find(c.tracker_id);
  if (it == trackers_.end()) {
    // The options were validated with the config (ValidateCalibrationConfig).
    it = trackers_
             .emplace(c.tracker_id, Tracker(CalibrationHealthTest::Create(config_.test).value()))
             .first;
  }
  Tracker& t = it->second;
  if (t.test.flagged()) {
    logger_->Info("calibration_health_cleared", {{"tracker_id", c.tracker_id},
                                                 {"calibration_id", c.calibration_id},
                                                 {"version", current.version}});
  }
  t.test.Reset(c.covariance);
  t.locator = TargetLocator(c.values);
  t.calibration_id = c.calibration_id;
  t.version = current.version;
  t.reason.clear();
}

void HealthMonitor::CheckReference(const Observation& sighting, std::int64_t stamp_ns,
                                   const std::vector<ReferencePoint>& catalog) {
  if (!config_.enabled) return;
  auto it = trackers_.find(sighting.tracker_id);
  if (it == trackers_.end()) return;
  Result<std::vector<ReferenceSighting>> prepared = PrepareReferenceSightings({sighting}, catalog);
  if (!prepared.ok() || prepared->size() != 1) {
    counters_->Increment("health_untestable");
    logger_->Debug(
        "calibration_health_skipped",
        {{"tracker_id", sighting.tracker_id},
         {"reason", prepared.ok() ? "not a reference sighting" : prepared.status().message()}});
    return;
  }
  HealthSighting h = ReferenceHealthSighting(prepared->front(), it->second.locator);
  h.stamp_ns = stamp_ns;
  Check(sighting.tracker_id, h);
}

void HealthMonitor::Check(const std::string& tracker_id, const HealthSighting& sighting) {
  if (!config_.enabled) return;
  auto it = trackers_.find(tracker_id);
  if (it == trackers_.end()) return;
  Tracker& t = it->second;
  Result<HealthVerdict> verdict = t.test.Add(sighting);
  if (!verdict.ok() || !verdict->tested) {
    counters_->Increment("health_untestable");
    logger_->Debug("calibration_health_untestable",
                   {{"tracker_id", tracker_id},
                    {"reason", verdict.ok() ? "window covariance not positive definite"
                                            : verdict.status().message()}});
    return;
  }
  counters_->Increment("health_tests");
  if (!verdict->alarm) return;
  counters_->Increment("health_alarms");
  counters_->Increment(service::TrackerCounterName(tracker_id, "health_alarms"));
  t.reason = fmt::format(
      "calibration health: the last {} sightings do not fit calibration {} v{} (chi-square "
      "{:.1f} > {:.1f}, {} dof, mean residual {:.2f} m): mount knocked? recalibrate",
      verdict->sightings, t.calibration_id, t.version, verdict->statistic, verdict->threshold,
      verdict->dof, verdict->mean_residual_m);
  logger_->Warn("calibration_health_alarm", {{"tracker_id", tracker_id},
                                             {"calibration_id", t.calibration_id},
                                             {"version", t.version},
                                             {"point_id", sighting.point_id},
                                             {"stamp_ns", static_cast<double>(sighting.stamp_ns)},
                                             {"sightings", verdict->sightings},
                                             {"statistic", verdict->statistic},
                                             {"threshold", verdict->threshold},
                                             {"mean_residual_m", verdict->mean_residual_m}});
}

std::vector<std::pair<std::string, std::string>> HealthMonitor::Flagged() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [tracker, t] : trackers_) {
    if (t.test.flagged()) out.emplace_back(tracker, t.reason);
  }
  return out;
}

}  // namespace ldst::calibration
