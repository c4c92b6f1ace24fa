// The positioning service's config file: reading, checking and its --help text.
#include <string>
#include <utility>

#include <fmt/format.h>

#include "positioning_service.hpp"
#include "service/config.hpp"
#include "service/screen_config.hpp"

namespace ldst::positioning {

Status ReadPositioningConfig(const io::JsonValue& json, PositioningConfig* config) {
  service::ConfigReader reader(json, "positioning");
  reader.Integer("domain", &config->domain)
      .String("log_level", &config->log_level)
      .String("process_id", &config->process_id)
      .Bool("include_references", &config->include_references)
      .Bool("per_tracker_counters", &config->per_tracker_counters)
      .Integer("take_batch", &config->take_batch)
      .Bool("write_batch", &config->write_batch)
      .Integer("status_period_ms", &config->status_period_ms)
      .Integer("reject_log_per_s", &config->reject_log_per_s)
      .Number("uncalibrated_attitude_sigma_deg", &config->uncalibrated_attitude_sigma_deg)
      .Number("uncalibrated_installation_sigma_deg", &config->uncalibrated_installation_sigma_deg)
      .String("state_file", &config->state_file)
      .Integer("calibration_wait_ms", &config->calibration_wait_ms);
  if (Status s = service::ReadScreenConfig(reader, "positioning", &config->observations); !s.ok())
    return s;
  return reader.Finish();
}

Status ValidatePositioningConfig(const PositioningConfig& c) {
  if (Status s = service::CheckDomainAndLogLevel("positioning", c.domain, c.log_level); !s.ok())
    return s;
  if (c.take_batch < 1 || c.take_batch > 65536)
    return InvalidArgument("positioning.take_batch: must be in [1, 65536]");
  if (c.status_period_ms < 100 || c.status_period_ms > 60000) {
    return InvalidArgument("positioning.status_period_ms: must be in [100, 60000]");
  }
  if (c.reject_log_per_s < 0) return InvalidArgument("positioning.reject_log_per_s: must be >= 0");
  if (c.process_id.size() > 63) return InvalidArgument("positioning.process_id: at most 63 bytes");
  if (c.calibration_wait_ms < 0 || c.calibration_wait_ms > 60000)
    return InvalidArgument("positioning.calibration_wait_ms: must be in [0, 60000]");
  for (const auto& [name, value] :
       {std::pair{"uncalibrated_attitude_sigma_deg", c.uncalibrated_attitude_sigma_deg},
        std::pair{"uncalibrated_installation_sigma_deg", c.uncalibrated_installation_sigma_deg}}) {
    if (!(value >= 0.0 && value <= 90.0))
      return InvalidArgument(
          fmt::format("positioning.{}: must be in [0, 90], not {}", name, value));
  }
  return service::ValidateScreenConfig(c.observations, "positioning");
}

const char* PositioningConfigHelp() {
  static const std::string text =
      std::string(
          "config file (--config FILE): a JSON object, every member optional; flags override it:\n"
          "  {\n"
          "    \"domain\": 0,                  DDS domain id (as --domain)\n"
          "    \"log_level\": \"info\",          debug | info | warn | error (as --log-level)\n"
          "    \"process_id\": \"\",             ProcessStatus key; \"\" = "
          "positioning@<host>/<pid>\n"
          "    \"include_references\": false,  also publish positions of reference sightings\n"
          "    \"per_tracker_counters\": true, counters \"<tracker_id>/<name>\" beside the totals\n"
          "    \"take_batch\": 1024,           Observations taken per read, 1..65536\n"
          "    \"write_batch\": true,          send a taken batch's positions packed, at its end\n"
          "    \"status_period_ms\": 1000,     ProcessStatus heartbeat period, 100..60000\n"
          "    \"reject_log_per_s\": 10,       log lines per second for rejected observations\n"
          "    \"uncalibrated_attitude_sigma_deg\": 0.2,      prior tilt error, 1 sigma per axis, "
          "in\n"
          "    \"uncalibrated_installation_sigma_deg\": 0.2,  prior alpha/beta/gamma error: the\n"
          "                                   covariance of positions made with no calibration\n"
          "    \"state_file\": \"\",             restart marks (what was positioned, per "
          "tracker);\n"
          "                                   set: Observation is read with the replay window and "
          "a\n"
          "                                   restart positions its outage, each observation "
          "once;\n"
          "                                   \"\" = live reader, a restart loses its outage\n"
          "    \"calibration_wait_ms\": 1000,  with state_file: wait at start for the current\n"
          "                                   calibrations before the replay, 0..60000\n") +
      service::ScreenConfigHelp() +
      "  }\n"
      "counters: observations_in, positions_out, rejected_invalid, rejected.<field>,\n"
      "  references_skipped,\n"
      "  sequence_gaps, sequence_restarts, calibrations_applied, calibrations_ignored,\n"
      "  write_failed, take_batches (non-empty takes), replay_skipped (taken again, handled\n"
      "  before: not positioned twice), restart_missed (sequence numbers between a tracker's\n"
      "  mark and its first observation after a restart: past the window);\n"
      "  per tracker: <id>/observations_in, "
      "<id>/positions_out,\n"
      "  <id>/rejected_invalid, <id>/sequence_gaps.\n";
  return text.c_str();
}

}  // namespace ldst::positioning
