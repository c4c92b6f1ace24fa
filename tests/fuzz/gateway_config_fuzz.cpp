// libFuzzer target: an ldst-gateway config file, through the gateway's own command line
// (ParseCommandLine with --config FILE: the file read, every member checked, the options
// validated). The input is written to one file in a private temp folder per process.
// Properties: a rejection is an InvalidArgument that names the member or the flag; each duration
// an accepted config gives fits a clock reading in int64 ns (fuzz::FitsClockNs).

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fuzz_check.hpp"
#include "gateway/options.hpp"

namespace {

const std::string& ConfigPath() {
  static const std::string path = [] {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("ldst-gateway-config-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return (dir / "gateway.json").string();
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ldst;
  {
    std::ofstream file(ConfigPath(), std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    LDST_FUZZ_CHECK(file.good(), "temp config written");
  }
  std::ostringstream out, err;
  Result<gateway::CommandLine> cl = gateway::ParseCommandLine({"--config", ConfigPath()}, out, err);
  if (!cl.ok()) {
    LDST_FUZZ_CHECK(cl.status().code() == StatusCode::kInvalidArgument, "InvalidArgument");
    const std::string message = cl.status().message();  // status() is a copy
    LDST_FUZZ_CHECK(message.rfind("gateway", 0) == 0 || message.rfind("--config", 0) == 0,
                    "a rejection names the member");
    return 0;
  }
  LDST_FUZZ_CHECK(!cl->exit_code.has_value(), "no exit for a plain --config");
  const gateway::GatewayOptions& o = cl->options;
  for (const std::int64_t ms :
       {o.activate_timeout_ms, o.window_run_timeout_ms, o.run_reply_grace_ms,
        o.run_persist_interval_ms, o.shutdown_grace_ms, o.store.flush_interval_ms,
        o.store.retention.prune_interval_ms})
    LDST_FUZZ_CHECK(fuzz::FitsClockNs(ms), "a duration in ms fits");
  LDST_FUZZ_CHECK(fuzz::FitsClockNs(static_cast<double>(o.store.retention.max_age_s)),
                  "retention.max_age_s fits");
  return 0;
}
