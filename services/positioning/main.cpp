// ldst-positioning: wires flags, the config file and logging to PositioningService.
// Exit codes: 0 clean stop (SIGINT/SIGTERM), 1 runtime failure, 2 bad flags or config.

#include "positioning_service.hpp"
#include "service/service_main.hpp"

int main(int argc, char** argv) {
  using ldst::positioning::PositioningConfig;
  ldst::service::ServiceMainSpec<PositioningConfig> spec;
  spec.program = "ldst-positioning";
  spec.component = "positioning";
  spec.summary =
      "Positions every target sighting on the bus: subscribes ldst/Observation (all trackers) and\n"
      "ldst/CalibrationParameters, publishes ldst/TargetPosition with the tracker's current\n"
      "calibration applied (calibration_id/version say which). Stops cleanly on SIGINT/SIGTERM.";
  spec.config_help = ldst::positioning::PositioningConfigHelp();
  spec.add_flags = [](CLI::App& app, PositioningConfig* flag_values) {
    app.add_option("--include-references", flag_values->include_references,
                   "1 = also publish positions of reference sightings (config: include_references)")
        ->default_str("0");
    app.add_option("--state-file", flag_values->state_file,
                   "restart marks file; set = replay reader, a restart loses nothing (config: "
                   "state_file)");
  };
  spec.apply_flags = [](const CLI::App& app, const PositioningConfig& flag_values,
                        PositioningConfig* config) {
    if (app.count("--include-references") > 0)
      config->include_references = flag_values.include_references;
    if (app.count("--state-file") > 0) config->state_file = flag_values.state_file;
  };
  spec.read_config = ldst::positioning::ReadPositioningConfig;
  spec.validate = ldst::positioning::ValidatePositioningConfig;
  return ldst::service::ServiceMain<ldst::positioning::PositioningService>(spec, argc, argv);
}
