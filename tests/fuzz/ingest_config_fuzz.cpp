// libFuzzer target: an ldst-ingest config file (ingest::ConfigFromJson: trackers, sensors,
// transports, alignment, sigmas, recording). Properties: a rejection names the member; an
// accepted config has at most one tracker per id, and each duration it accepts (waits, gaps,
// history, retry delays, poll periods) fits a clock reading in int64 ns (fuzz::FitsClockNs).

#include <set>
#include <string>

#include "fuzz_check.hpp"
#include "ingest_config.hpp"
#include "io/json.hpp"

namespace {

using ldst::fuzz::FitsClockNs;

void CheckTransport(const ldst::ingest::TransportConfig& t) {
  LDST_FUZZ_CHECK(FitsClockNs(t.reconnect_initial_s), "reconnect_initial_s fits");
  LDST_FUZZ_CHECK(FitsClockNs(t.reconnect_max_s), "reconnect_max_s fits");
  LDST_FUZZ_CHECK(FitsClockNs(t.follow_poll_s), "follow_poll_s fits");
}

void CheckDurations(const ldst::ingest::TrackerConfig& t) {
  const ldst::ingest::AlignerOptions& a = t.alignment;
  LDST_FUZZ_CHECK(FitsClockNs(a.attitude_max_gap_s), "attitude max_gap_s fits");
  LDST_FUZZ_CHECK(FitsClockNs(a.position_max_gap_s), "position max_gap_s fits");
  LDST_FUZZ_CHECK(FitsClockNs(a.max_extrapolation_s), "max_extrapolation_s fits");
  LDST_FUZZ_CHECK(FitsClockNs(a.pose_history_s), "pose_history_s fits");
  LDST_FUZZ_CHECK(FitsClockNs(t.max_wait_s), "max_wait_s fits");
  CheckTransport(t.pose.transport);
  CheckTransport(t.position.transport);
  CheckTransport(t.range.transport);
}

}  // namespace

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
  LDST_FUZZ_CHECK(FitsClockNs(config->wait_for_readers_s), "wait_for_readers_s fits");
  LDST_FUZZ_CHECK(FitsClockNs(config->drain_s), "drain_s fits");
  std::set<std::string> ids;
  for (const ingest::TrackerConfig& tracker : config->trackers) {
    LDST_FUZZ_CHECK(ids.insert(tracker.tracker_id).second, "one tracker per id");
    CheckDurations(tracker);
  }
  return 0;
}
