#pragma once
// The main() of every service, in two halves:
//   - the command line: ServiceMain/RunServiceMain for a service configured by a JSON file plus
//     flags (ldst-positioning, ldst-calibration): the flags every such service has (--config,
//     --domain, --log-level, --process-id) and its own, --help with the config file's
//     documentation, the file read and validated, flags applied over it; a service with its own
//     parser (ldst-gateway) parses, then calls the second half itself;
//   - StartService: the process prepared, the logger, the DDS peer names resolved
//     (WaitForDdsPeerNames: retried until they do), Service::Create (which installs the
//     shutdown signal), the held stop signals released, Service::Run until SIGINT/SIGTERM.
// CatchingExceptions wraps either: exceptions never leave the process.
// Exit codes: 0 clean stop (SIGINT/SIGTERM) or --help, 1 runtime failure, 2 bad flags or config
// (also when Service::Create rejects the configuration with InvalidArgument).

#include <exception>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "base/exit_codes.hpp"
#include "cli/command_line.hpp"
#include "service/config.hpp"
#include "service/dds_peers.hpp"
#include "service/log.hpp"
#include "service/process.hpp"

namespace ldst::service {

/// What one service brings. Config needs the members domain, log_level and process_id.
template <typename Config>
struct ServiceMainSpec {
  std::string program;    ///< "ldst-positioning": messages and usage
  std::string component;  ///< "positioning": the logger's process name
  std::string summary;    ///< --help's first paragraph
  std::string config_help;
  /// Its own flags, bound to members of `flag_values` (a Config that holds only them).
  std::function<void(CLI::App& app, Config* flag_values)> add_flags;
  /// Copies the flags given on the command line (app.count("--name") > 0) over the file's.
  std::function<void(const CLI::App& app, const Config& flag_values, Config*)> apply_flags;
  std::function<Status(const io::JsonValue&, Config*)> read_config;  ///< the file's members
  std::function<Status(const Config&)> validate;
};

/// Creates and runs the service. Service::Create(const Config&, Logger*) returns a
/// Result<std::unique_ptr<Service>>, Service::Run() a Status when it stops.
template <typename Service, typename Config>
int StartService(const std::string& program, const std::string& component, LogLevel level,
                 const Config& config, StopSignalsHeld* stop_signals) {
  PrepareServiceProcess();
  Logger logger(component, level);
  if (!WaitForDdsPeerNames(&logger, stop_signals)) return kExitOk;  // stopped while waiting
  auto service = Service::Create(config, &logger);
  stop_signals->Release();
  if (!service.ok()) {
    logger.Error("startup_failed", {{"reason", service.status().ToString()}});
    if (service.status().code() != StatusCode::kInvalidArgument) return kExitFailed;
    std::cerr << program << ": bad config: " << service.status().message() << "\n";
    return kExitUsage;
  }
  if (Status run = (*service)->Run(); !run.ok()) {
    logger.Error("failed", {{"reason", run.ToString()}});
    return kExitFailed;
  }
  return kExitOk;
}

/// body() with anything thrown turned into exit code 1 and a message on stderr.
template <typename Body>
int CatchingExceptions(const std::string& program, Body&& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::cerr << program << ": internal error: " << e.what() << "\n";
    return kExitFailed;
  }
}

template <typename Service, typename Config>
int RunServiceMain(const ServiceMainSpec<Config>& spec, int argc, char** argv) {
  StopSignalsHeld stop_signals;  // until the service has started
  CLI::App app(spec.summary, spec.program);
  cli::Configure(app);
  std::string config_path;
  Config flag_values;
  app.add_option("--config", config_path,
                 "config file (JSON, see below); flags override its members");
  app.add_option("--domain", flag_values.domain, "DDS domain id (config: domain)");
  app.add_option("--log-level", flag_values.log_level,
                 "debug | info | warn | error (config: log_level)");
  app.add_option("--process-id", flag_values.process_id, "ProcessStatus key (config: process_id)");
  if (spec.add_flags) spec.add_flags(app, &flag_values);
  app.footer(spec.config_help);
  if (std::optional<int> exit_code = cli::ParseMain(app, argc, argv)) return *exit_code;
  Config config;
  Result<io::JsonValue> file = LoadConfigFile(config_path);
  const Status read = file.ok() ? spec.read_config(*file, &config) : file.status();
  if (!read.ok()) {
    std::cerr << spec.program << ": bad config " << config_path << ": " << read.message() << "\n";
    return kExitUsage;
  }
  if (app.count("--domain") > 0) config.domain = flag_values.domain;
  if (app.count("--log-level") > 0) config.log_level = flag_values.log_level;
  if (app.count("--process-id") > 0) config.process_id = flag_values.process_id;
  if (spec.apply_flags) spec.apply_flags(app, flag_values, &config);
  if (Status valid = spec.validate(config); !valid.ok()) {
    std::cerr << spec.program << ": bad config: " << valid.message() << "\n";
    return kExitUsage;
  }
  LogLevel level = LogLevel::kInfo;
  ParseLogLevel(config.log_level, &level);
  return StartService<Service>(spec.program, spec.component, level, config, &stop_signals);
}

/// RunServiceMain inside CatchingExceptions.
template <typename Service, typename Config>
int ServiceMain(const ServiceMainSpec<Config>& spec, int argc, char** argv) {
  return CatchingExceptions(spec.program,
                            [&] { return RunServiceMain<Service>(spec, argc, argv); });
}

}  // namespace ldst::service
