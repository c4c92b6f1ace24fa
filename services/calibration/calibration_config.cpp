// The calibration service's config file: reading, checking and its --help text.
#include "base/config_limits.hpp"
#include "calibration_run.hpp"
#include "calibration_service.hpp"
#include "model/param_set.hpp"
#include "service/config.hpp"
#include "service/screen_config.hpp"

namespace ldst::calibration {

Status ReadCalibrationConfig(const io::JsonValue& json, CalibrationConfig* config) {
  service::ConfigReader reader(json, "calibration");
  reader.Integer("domain", &config->domain)
      .String("log_level", &config->log_level)
      .String("process_id", &config->process_id)
      .String("database", &config->database)
      .Integer("min_sightings", &config->min_sightings)
      .Integer("default_timeout_ms", &config->default_timeout_ms)
      .Integer("progress_interval_ms", &config->progress_interval_ms)
      .Integer("status_period_ms", &config->status_period_ms)
      .Integer("max_window_sightings", &config->max_window_sightings);
  if (const io::JsonValue* continuous = reader.Child("continuous")) {
    service::ConfigReader c(*continuous, "calibration.continuous");
    c.Bool("enabled", &config->continuous.enabled)
        .String("model", &config->continuous.model)
        .Strings("params", &config->continuous.params)
        .Number("random_walk_psd", &config->continuous.random_walk_psd)
        .Integer("publish_every", &config->continuous.publish_every);
    if (Status s = c.Finish(); !s.ok()) return s;
  }
  if (const io::JsonValue* health = reader.Child("health")) {
    service::ConfigReader h(*health, "calibration.health");
    std::int64_t window = config->health.test.window;
    h.Bool("enabled", &config->health.enabled)
        .Integer("window", &window)
        .Number("false_alarm_probability", &config->health.test.false_alarm_probability);
    if (Status s = h.Finish(); !s.ok()) return s;
    if (window < 1 || window > 64)
      return InvalidArgument("calibration.health.window: must be in [1, 64] sightings");
    config->health.test.window = static_cast<int>(window);
  }
  if (Status s = service::ReadScreenConfig(reader, "calibration", &config->observations); !s.ok())
    return s;
  if (const io::JsonValue* lds = reader.Child("lds")) {
    service::ConfigReader l(*lds, "calibration.lds");
    l.Number("range_linearity", &config->lds.range_linearity)
        .Number("linearity_threshold_m", &config->lds.linearity_threshold_m)
        .Number("range_noise_sigma_m", &config->lds.range_noise_sigma_m);
    if (Status s = l.Finish(); !s.ok()) return s;
  }
  return reader.Finish();
}

Status ValidateCalibrationConfig(const CalibrationConfig& c) {
  if (Status s = service::CheckDomainAndLogLevel("calibration", c.domain, c.log_level); !s.ok())
    return s;
  if (c.process_id.size() > 63) return InvalidArgument("calibration.process_id: at most 63 bytes");
  if (c.database.empty()) return InvalidArgument("calibration.database: must not be empty");
  if (c.min_sightings < 1) return InvalidArgument("calibration.min_sightings: must be >= 1");
  // Durations at most a day (base/config_limits.hpp): `now + milliseconds(x)` fits int64 ns.
  if (c.default_timeout_ms < 1 || c.default_timeout_ms > kMaxConfigDurationMs)
    return InvalidArgument("calibration.default_timeout_ms: must be in [1, 86400000]");
  if (c.progress_interval_ms < 0 || c.progress_interval_ms > kMaxConfigDurationMs)
    return InvalidArgument("calibration.progress_interval_ms: must be in [0, 86400000]");
  if (c.status_period_ms < 100 || c.status_period_ms > 60000) {
    return InvalidArgument("calibration.status_period_ms: must be in [100, 60000]");
  }
  if (c.max_window_sightings < 1)
    return InvalidArgument("calibration.max_window_sightings: must be >= 1");
  const auto model = AttitudeModelFromName(c.continuous.model);
  if (!model) {
    return InvalidArgument("calibration.continuous.model: must be paper, tilt or euler, not \"" +
                           c.continuous.model + "\"");
  }
  if (!c.continuous.params.empty()) {
    Result<std::vector<Param>> params = ResolveParamSet(c.continuous.params, DefaultParams(*model),
                                                        "calibration.continuous.params");
    if (!params.ok()) return params.status();
  }
  if (c.continuous.random_walk_psd < 0.0) {
    return InvalidArgument("calibration.continuous.random_walk_psd: must be >= 0");
  }
  if (c.continuous.publish_every < 1)
    return InvalidArgument("calibration.continuous.publish_every: must be >= 1");
  if (Status s = ValidateHealthOptions(c.health.test); !s.ok())
    return InvalidArgument("calibration.health." + s.message());
  if (Status s = c.lds.Check("calibration.lds."); !s.ok()) return s;
  return service::ValidateScreenConfig(c.observations, "calibration");
}

const char* CalibrationConfigHelp() {
  static const std::string text =
      std::string(
          "config file (--config FILE): a JSON object, every member optional; flags override it:\n"
          "  {\n"
          "    \"domain\": 0,                     DDS domain id (as --domain)\n"
          "    \"log_level\": \"info\",             debug | info | warn | error (as --log-level)\n"
          "    \"process_id\": \"\",                ProcessStatus key; \"\" = "
          "calibration@<host>/<pid>\n"
          "    \"database\": \"ldst-calibration.db\", SQLite store (as --db); created when "
          "missing\n"
          "    \"min_sightings\": 2,              fewer usable reference sightings: "
          "FAILED_PRECONDITION\n"
          "    \"default_timeout_ms\": 60000,     collect-mode timeout when a request says 0\n"
          "    \"progress_interval_ms\": 250,     at most one progress reply per interval\n"
          "    \"status_period_ms\": 1000,        ProcessStatus heartbeat period, 100..60000\n"
          "    \"max_window_sightings\": 100000,  window runs use at most this many sightings\n"
          "    \"continuous\": {                  recursive estimator on every reference sighting\n"
          "      \"enabled\": false,\n"
          "      \"model\": \"tilt\",               paper | tilt | euler\n"
          "      \"params\": [],                  [] = the model's set, or names / +name / -name\n"
          "      \"random_walk_psd\": 0,          attitude-error random walk, rad^2/s\n"
          "      \"publish_every\": 50            applied updates between published calibrations\n"
          "    },\n"
          "    \"health\": {                      calibration health: live reference sightings "
          "tested\n"
          "      \"enabled\": true,                 against the current calibration (chi-square, "
          "sliding\n"
          "      \"window\": 5,                     window of this many sightings, 1..64)\n"
          "      \"false_alarm_probability\": 1e-7  per test, (0, 0.01]; a flagged tracker "
          "degrades the\n"
          "    },                                 status until a new calibration is current\n") +
      service::ScreenConfigHelp() +
      "    \"lds\": {                         every tracker's LDS (data sheet), for network "
      "runs\n"
      "      \"range_linearity\": 0.0015,     linearity bound, a fraction of the range\n"
      "      \"linearity_threshold_m\": 300,  beyond this range\n"
      "      \"range_noise_sigma_m\": 0.005   white noise, weights ranges when range_scale "
      "is estimated\n"
      "    }\n"
      "  }\n"
      "request params (CalibrationRequest.params, JSON, every member optional):\n"
      "  {\"params\": [\"+range_bias_m\"], \"estimator\": \"auto|paper|batch|recursive\",\n"
      "   \"loss\": \"cauchy|huber|none\", \"random_walk_psd\": 0}\n"
      "activation: CalibrationRequest kind CALIBRATION_REQUEST_ACTIVATE with calibration_id\n"
      "counters: observations_seen, sightings_received, sightings_stored, rejected_invalid,\n"
      "  rejected.<field> (every Observation is checked; rejected reference sightings are "
      "logged),\n"
      "  sequence_gaps, catalog_updates, requests, requests_repeated, runs_ok, runs_failed, "
      "calibrations_published,\n"
      "  calibrations_republished, continuous_updates, continuous_rejected, store_errors,\n"
      "  common_target_sightings_received, common_target_sightings_stored (OBS_COMMON_TARGET\n"
      "  sightings, kept in the store's common_target_sightings table for network "
      "calibration),\n"
      "  health_tests, health_alarms, <tracker>/health_alarms, health_untestable (calibration "
      "health),\n"
      "  replay_trackers, replay_trackers_over_window (trackers beyond LDST_REPLAY_MAX_TRACKERS:\n"
      "  kept, and each logged as replay_window_trackers_exceeded).\n";
  return text.c_str();
}

}  // namespace ldst::calibration
