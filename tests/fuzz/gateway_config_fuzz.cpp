// libFuzzer target: an ldst-gateway config file, through the gateway's own command line
// (ParseCommandLine with --config FILE: the file read, every member checked, the options
// validated). The input is written to one file in a private temp folder per process.
// Property: a rejection is an InvalidArgument that names the member or the flag.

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
    const std::string& message = cl.status().message();
    LDST_FUZZ_CHECK(message.rfind("gateway", 0) == 0 || message.rfind("--config", 0) == 0,
                    "a rejection names the member");
    return 0;
  }
  LDST_FUZZ_CHECK(!cl->exit_code.has_value(), "no exit for a plain --config");
  return 0;
}
