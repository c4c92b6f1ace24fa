// ldst-cot: wires flags, the config file and logging to CotService.
// Exit codes: 0 clean stop (SIGINT/SIGTERM), 1 runtime failure, 2 bad flags or config.

#include "cot_service.hpp"
#include "service/service_main.hpp"

int main(int argc, char** argv) {
  using ldst::cot::CotConfig;
  ldst::service::ServiceMainSpec<CotConfig> spec;
  spec.program = "ldst-cot";
  spec.component = "cot";
  spec.summary =
      "Cursor-on-Target out: subscribes ldst/TargetPosition and ldst/Observation and sends every\n"
      "target position, and each tracker's own position, as a CoT 2.0 event (XML) to the\n"
      "configured UDP and TCP endpoints (ATAK, a TAK server's plain CoT input), rate-limited\n"
      "per uid. Stops cleanly on SIGINT/SIGTERM.";
  spec.config_help = ldst::cot::CotConfigHelp();
  spec.read_config = ldst::cot::ReadCotConfig;
  spec.validate = ldst::cot::ValidateCotConfig;
  return ldst::service::ServiceMain<ldst::cot::CotService>(spec, argc, argv);
}
