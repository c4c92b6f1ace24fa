// libFuzzer target: a scenario file (`ldst simulate --scenario FILE`) through
// cli::ScenarioFromJson. Property: a rejection says why; an accepted scenario passes
// Scenario::IsValid or says why not.

#include <string>

#include "fuzz_check.hpp"
#include "io/json.hpp"
#include "scenario_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ldst;
  Result<io::JsonValue> json = io::ParseJson(fuzz::AsText(data, size));
  if (!json.ok()) return 0;
  Result<sim::Scenario> scenario = cli::ScenarioFromJson(*json);
  if (!scenario.ok()) {
    LDST_FUZZ_CHECK(!scenario.status().message().empty(), "a rejection says why");
    return 0;
  }
  std::string error;
  LDST_FUZZ_CHECK(scenario->IsValid(&error) || !error.empty(), "an invalid scenario says why");
  return 0;
}
