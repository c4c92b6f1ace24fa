// ldst-ingest: wires the command line, logging and the ingest service (logic: ldst_ingest).

#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "base/exit_codes.hpp"
#include "ingest_config.hpp"
#include "ingest_service.hpp"
#include "service/dds_peers.hpp"
#include "service/log.hpp"
#include "service/process.hpp"

namespace {

using ldst::kExitOk;
using ldst::kExitUsage;
constexpr int kExitRuntime = ldst::kExitFailed;

int RunIngest(int argc, char** argv) {
  ldst::service::StopSignalsHeld stop_signals;  // until the service has started
  const std::vector<std::string> args(argv + 1, argv + argc);
  ldst::Result<ldst::ingest::CommandLine> line = ldst::ingest::ParseCommandLine(args);
  if (!line.ok()) {
    std::cerr << "ldst-ingest: " << line.status().message() << "\n"
              << "(ldst-ingest --help documents the flags and the config file)\n";
    return kExitUsage;
  }
  if (line->help) {
    std::cout << ldst::ingest::HelpText();
    return kExitOk;
  }
  ldst::service::PrepareServiceProcess();
  ldst::service::Logger logger("ingest", line->config.log_level);
  if (!ldst::service::WaitForDdsPeerNames(&logger, &stop_signals)) return kExitOk;
  auto service = ldst::ingest::IngestService::Create(std::move(line->config), &logger);
  stop_signals.Release();
  if (!service.ok()) {
    const bool usage = service.status().code() == ldst::StatusCode::kInvalidArgument;
    logger.Error("start_failed", {{"reason", service.status().message()}});
    std::cerr << "ldst-ingest: " << service.status().message() << "\n";
    return usage ? kExitUsage : kExitRuntime;
  }
  return (*service)->Run() == 0 ? kExitOk : kExitRuntime;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return RunIngest(argc, argv);
  } catch (const std::exception& e) {  // exceptions never leave the process
    std::cerr << "ldst-ingest: internal error: " << e.what() << "\n";
    return kExitRuntime;
  }
}
