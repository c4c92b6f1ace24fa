// libFuzzer target: an ldst-ingest config file (ingest::ConfigFromJson: trackers, sensors,
// transports, alignment, sigmas, recording). Property: a rejection names the member; an accepted
// config has at most one tracker per id.

#include <set>
#include <string>

#include "fuzz_check.hpp"
#include "ingest_config.hpp"
#include "io/json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ldst;
  Result<io::JsonValue> json = io::ParseJson(fuzz::AsText(data, size));
  if (!json.ok()) return 0;
  Result<ingest::IngestConfig> config = ingest::ConfigFromJson(*json, "config");
  if (!config.ok()) {
    LDST_FUZZ_CHECK(config.status().message().rfind("config", 0) == 0,
                    "a rejection names the member");
    return 0;
  }
  std::set<std::string> ids;
  for (const ingest::TrackerConfig& tracker : config->trackers)
    LDST_FUZZ_CHECK(ids.insert(tracker.tracker_id).second, "one tracker per id");
  return 0;
}
