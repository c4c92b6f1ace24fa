// ldst-probe: is a process on the bus? Reads ldst/ProcessStatus heartbeats and exits 0 when one
// matching the filters is alive and running (or degraded), 1 when none is within --timeout, 2 on
// bad flags. Container healthchecks and the three-host test run it; `--list` shows every process.
// On an installed host it reads /etc/ldst/host.env as the units do (service/host_env.hpp).

#include <chrono>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "base/exit_codes.hpp"
#include "cli/command_line.hpp"
#include "probe.hpp"
#include "service/config.hpp"
#include "service/host_env.hpp"
#include "service/process.hpp"

namespace {

std::string SettingsHelp() {
  return fmt::format(
      "Settings, as the ldst-* units get them (EnvironmentFile=/etc/ldst/host.env): a variable\n"
      "already in the environment wins; every other one the file names (CYCLONEDDS_URI,\n"
      "LDST_DOMAIN, LDST_SITE, LDST_INTERFACE, LDST_ADDRESS, LDST_CENTRAL, ...) is read from\n"
      "--host-env when that file exists (an installed host). --domain defaults to LDST_DOMAIN\n"
      "(else 0); the site is LDST_SITE; the network CYCLONEDDS_URI, unset or empty =\n"
      "  {}\n"
      "What the file set and what the environment kept is one line on stderr.",
      ldst::service::DefaultCycloneDdsUri());
}

// --domain when given, else LDST_DOMAIN when set and not empty, else the default.
ldst::Status DomainFromEnvironment(ldst::probe::ProbeOptions* options) {
  const char* text = std::getenv("LDST_DOMAIN");
  if (text == nullptr || *text == '\0') return ldst::Status::Ok();
  char* end = nullptr;
  const long domain = std::strtol(text, &end, 10);
  if (*end != '\0' || domain < 0 || domain > ldst::service::kMaxDomainId) {
    return ldst::InvalidArgument(
        fmt::format("LDST_DOMAIN must be a DDS domain id in [0, {}], got \"{}\"",
                    ldst::service::kMaxDomainId, text));
  }
  options->domain = static_cast<int>(domain);
  return ldst::Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  try {
    ldst::probe::ProbeOptions options;
    int timeout_ms = 5000;
    std::string host_env = ldst::service::kHostEnvPath;
    CLI::App app{
        "ldst-probe: exits 0 when a process matching the filters publishes a live, running (or\n"
        "degraded) ldst/ProcessStatus heartbeat within --timeout-ms, 1 otherwise.",
        "ldst-probe"};
    ldst::cli::Configure(app);
    app.add_option("--domain", options.domain, "DDS domain id [0, 230] (default: LDST_DOMAIN)");
    app.add_option("--process-id", options.process_id, "match this process_id exactly");
    app.add_option("--kind", options.kind,
                   "match this process_kind: sensor-ingest | positioning | calibration | gateway");
    app.add_option("--tracker", options.tracker, "match this tracker_id");
    app.add_option("--timeout-ms", timeout_ms, "wait at most this long");
    app.add_flag("--list", options.list,
                 "wait the whole timeout and print every matching process seen");
    app.add_option("--host-env", host_env,
                   "the host's settings file (default /etc/ldst/host.env; \"\" = none)");
    app.footer(SettingsHelp());
    if (std::optional<int> exit = ldst::cli::ParseMain(app, argc, argv)) return *exit;
    if (!host_env.empty()) {
      auto loaded = ldst::service::LoadHostEnvironment(host_env);
      if (!loaded.ok()) {
        std::cerr << "ldst-probe: --host-env: " << loaded.status().message() << "\n";
        return ldst::kExitUsage;
      }
      if (loaded->found) {
        auto names = [](const std::vector<std::string>& v) {
          return v.empty() ? std::string("-") : fmt::format("{}", fmt::join(v, " "));
        };
        std::cerr << fmt::format("ldst-probe: {}: set {}; kept from the environment: {}\n",
                                 host_env, names(loaded->set), names(loaded->kept));
      }
    }
    if (app.count("--domain") == 0) {
      if (ldst::Status s = DomainFromEnvironment(&options); !s.ok()) {
        std::cerr << "ldst-probe: " << s.message() << "\n";
        return ldst::kExitUsage;
      }
    }
    options.timeout = std::chrono::milliseconds(timeout_ms);
    if (ldst::Status valid = ldst::probe::ValidateProbeOptions(options); !valid.ok()) {
      std::cerr << "ldst-probe: " << valid.message() << "\n";
      return ldst::kExitUsage;
    }
    ldst::service::UseLoopbackDdsUnlessConfigured();
    auto seen = ldst::probe::Probe(options);
    if (!seen.ok()) {
      std::cerr << "ldst-probe: " << seen.status().ToString() << "\n";
      return ldst::kExitFailed;
    }
    ldst::probe::PrintProcesses(*seen, std::cout);
    return ldst::kExitOk;
  } catch (const std::exception& e) {
    std::cerr << "ldst-probe: internal error: " << e.what() << "\n";
    return ldst::kExitFailed;
  }
}
