#include "ingest_config.hpp"

#include <set>

#include "config_checks.hpp"
#include "io/config_reader.hpp"
#include "scenario_json.hpp"

namespace ldst::ingest {
namespace {

using namespace config;  // Bad, Member, Check*, Read*: the shared config checks
using io::ConfigReader;

Status ReadRecord(const io::JsonValue& json, const std::string& where, RecordConfig* record) {
  ConfigReader r(json, where);
  std::int64_t max_file_bytes = static_cast<std::int64_t>(record->max_file_bytes);
  r.Require("dir").String("dir", &record->dir).Integer("max_file_bytes", &max_file_bytes);
  LDST_RETURN_IF_ERROR(r.Finish());
  if (record->dir.empty()) return Bad(Member(where, "dir"), "must not be empty");
  LDST_RETURN_IF_ERROR(
      CheckRange(Member(where, "max_file_bytes"), static_cast<double>(max_file_bytes), 4096, 1e12));
  record->max_file_bytes = static_cast<std::uint64_t>(max_file_bytes);
  return Status::Ok();
}

}  // namespace

Status LoadSimScenario(SimSourceConfig* sim, const std::string& where) {
  Result<sim::Scenario> scenario = cli::LoadScenario(sim->scenario_spec);
  if (!scenario.ok()) return Bad(where, scenario.status().message());
  std::string error;
  if (!scenario->IsValid(&error)) return Bad(where, "invalid scenario: " + error);
  sim->scenario = std::move(scenario).value();
  sim->scenario_loaded = true;
  return Status::Ok();
}

Result<IngestConfig> ConfigFromJson(const io::JsonValue& json, const std::string& where) {
  IngestConfig config;
  ConfigReader r(json, where);
  std::int64_t domain = config.domain;
  std::string log_level = "info", description;
  r.Integer("domain", &domain)
      .String("log_level", &log_level)
      .String("process_id", &config.process_id)
      .String("description", &description)
      .Integer("status_period_ms", &config.status_period_ms)
      .Bool("exit_when_done", &config.exit_when_done)
      .Number("wait_for_readers_s", &config.wait_for_readers_s)
      .Integer("wait_for_readers", &config.wait_for_readers)
      .Number("drain_s", &config.drain_s);
  const io::JsonValue* trackers = r.Child("trackers");
  const io::JsonValue* record = r.Child("record");
  LDST_RETURN_IF_ERROR(r.Finish());
  LDST_RETURN_IF_ERROR(
      CheckRange(Member(where, "domain"), static_cast<double>(domain), 0, kMaxDomain));
  config.domain = static_cast<int>(domain);
  if (!service::ParseLogLevel(log_level, &config.log_level)) {
    return Bad(Member(where, "log_level"),
               "'" + log_level + "' is not one of debug, info, warn, error");
  }
  LDST_RETURN_IF_ERROR(CheckId(Member(where, "process_id"), config.process_id, true));
  LDST_RETURN_IF_ERROR(CheckRange(Member(where, "status_period_ms"),
                                  static_cast<double>(config.status_period_ms), 100, 60000));
  LDST_RETURN_IF_ERROR(
      CheckRange(Member(where, "wait_for_readers_s"), config.wait_for_readers_s, 0, 60));
  LDST_RETURN_IF_ERROR(CheckRange(Member(where, "wait_for_readers"),
                                  static_cast<double>(config.wait_for_readers), 1, 64));
  LDST_RETURN_IF_ERROR(CheckRange(Member(where, "drain_s"), config.drain_s, 0, 60));
  if (record) LDST_RETURN_IF_ERROR(ReadRecord(*record, Member(where, "record"), &config.record));
  if (trackers != nullptr) {
    if (!trackers->is_array())
      return Bad(Member(where, "trackers"), "expected an array of tracker objects");
    if (trackers->size() == 0) return Bad(Member(where, "trackers"), "must not be empty");
    std::set<std::string> ids;
    for (std::size_t i = 0; i < trackers->size(); ++i) {
      const std::string at = where + ".trackers[" + std::to_string(i) + "]";
      if (!(*trackers)[i].is_object()) return Bad(at, "expected an object");
      TrackerConfig tracker;
      LDST_RETURN_IF_ERROR(ReadTrackerJson((*trackers)[i], at, &tracker));
      if (!ids.insert(tracker.tracker_id).second) {
        return Bad(at + ".tracker_id", "'" + tracker.tracker_id + "' is used by another tracker");
      }
      if (tracker.source == SourceKind::kSim) {
        LDST_RETURN_IF_ERROR(LoadSimScenario(&tracker.sim, at + ".sim.scenario"));
      }
      config.trackers.push_back(std::move(tracker));
    }
  }
  config.config_json = json;
  return config;
}

}  // namespace ldst::ingest
