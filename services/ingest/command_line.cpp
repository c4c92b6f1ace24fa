// ParseCommandLine: the flags of ldst-ingest (CLI11), applied over the config file.
#include <CLI/CLI.hpp>

#include "config_checks.hpp"
#include "ingest_config.hpp"
#include "io/config_reader.hpp"
#include "recording.hpp"

namespace ldst::ingest {
namespace {

using namespace config;  // Bad, Member, Check*, Read*: the shared config checks

// Every flag as given (text; numbers are checked here so that errors name the flag).
struct Flags {
  std::string config, domain, log_level, tracker = "tracker-1", source, scenario, seed, speed,
                                         replay, session_start_ns, process_id, record, recording,
                                         wait_for_readers;
  bool publish_references = false, exit_when_done = false, help = false;
  CLI::App app{"ldst-ingest: sensor ingest", "ldst-ingest"};

  bool Set(const char* name) const { return app.count(name) > 0; }
};

void Declare(Flags* f) {
  CLI::App& app = f->app;
  app.set_help_flag();  // ours below: HelpText() is the reference
  app.add_flag("--help", f->help);
  for (auto [name, text] : {std::pair<const char*, std::string*>{"--config", &f->config},
                            {"--domain", &f->domain},
                            {"--log-level", &f->log_level},
                            {"--tracker", &f->tracker},
                            {"--source", &f->source},
                            {"--scenario", &f->scenario},
                            {"--seed", &f->seed},
                            {"--speed", &f->speed},
                            {"--replay", &f->replay},
                            {"--session-start-ns", &f->session_start_ns},
                            {"--process-id", &f->process_id},
                            {"--record", &f->record},
                            {"--recording", &f->recording},
                            {"--wait-for-readers", &f->wait_for_readers}}) {
    app.add_option(name, *text);
  }
  app.add_flag("--publish-references", f->publish_references);
  app.add_flag("--exit-when-done", f->exit_when_done);
}

Result<std::optional<SourceKind>> SourceFlag(const Flags& f, bool* recorded) {
  *recorded = false;
  if (!f.Set("--source")) return std::optional<SourceKind>();
  if (f.source == "sim") return std::optional<SourceKind>(SourceKind::kSim);
  if (f.source == "replay") return std::optional<SourceKind>(SourceKind::kReplay);
  if (f.source == "sensors") return std::optional<SourceKind>(SourceKind::kSensors);
  if (f.source == "recorded") {
    *recorded = true;
    return std::optional<SourceKind>(SourceKind::kSensors);
  }
  return InvalidArgument("--source: '" + f.source +
                         "' is not one of sim, replay, sensors, recorded");
}

Result<IngestConfig> ConfigFile(const std::string& path) {
  if (path.empty()) return InvalidArgument("--config: needs a file name");
  Result<io::JsonValue> json = io::LoadConfigFile(path);
  if (!json.ok()) return InvalidArgument("--config: " + json.status().message());
  Result<IngestConfig> parsed = ConfigFromJson(*json, "config");
  if (!parsed.ok()) return InvalidArgument("--config " + path + ": " + parsed.status().message());
  return parsed;
}

// --source recorded --recording DIR: the trackers of the recording's manifest.
Status UseRecording(const Flags& f, IngestConfig* config) {
  if (f.recording.empty()) {
    return InvalidArgument("--recording: --source recorded needs --recording DIR");
  }
  if (!config->trackers.empty()) {
    return InvalidArgument(
        "--source recorded: the trackers come from the recording's manifest; "
        "the --config file must not have \"trackers\"");
  }
  Result<RecordingManifest> manifest = ReadRecordingManifest(f.recording);
  if (!manifest.ok()) return InvalidArgument("--recording: " + manifest.status().message());
  Result<IngestConfig> recorded = ConfigFromJson(manifest->config, "manifest.config");
  if (!recorded.ok()) return InvalidArgument("--recording: " + recorded.status().message());
  for (const TrackerConfig& t : recorded->trackers) {
    if (t.source == SourceKind::kSensors) config->trackers.push_back(t);
  }
  if (config->trackers.empty()) {
    return InvalidArgument("--recording " + f.recording + ": the manifest has no sensor tracker");
  }
  config->recorded = RecordedSourceConfig{f.recording, Pace{}};
  if (f.Set("--speed")) {
    Result<Pace> pace = ParsePace(f.speed);
    if (!pace.ok()) return InvalidArgument("--speed: " + pace.status().message());
    config->recorded->speed = *pace;
  }
  config->config_json = manifest->config;
  return Status::Ok();
}

Status ApplyProcessFlags(const Flags& f, IngestConfig* config) {
  if (f.Set("--domain")) {
    const std::optional<std::int64_t> domain = ParseInt64(f.domain);
    if (!domain || *domain < 0 || *domain > kMaxDomain) {
      return InvalidArgument("--domain: '" + f.domain + "' is not an integer in [0, " +
                             std::to_string(kMaxDomain) + "]");
    }
    config->domain = static_cast<int>(*domain);
  }
  if (f.Set("--log-level") && !service::ParseLogLevel(f.log_level, &config->log_level)) {
    return InvalidArgument("--log-level: '" + f.log_level +
                           "' is not one of debug, info, warn, error");
  }
  if (f.Set("--process-id")) {
    config->process_id = f.process_id;
    LDST_RETURN_IF_ERROR(CheckId("--process-id", config->process_id, false));
  }
  if (f.Set("--exit-when-done")) config->exit_when_done = f.exit_when_done;
  if (f.Set("--wait-for-readers")) {
    const std::optional<std::int64_t> n = ParseInt64(f.wait_for_readers);
    if (!n || *n < 1 || *n > 64) {
      return InvalidArgument("--wait-for-readers: '" + f.wait_for_readers +
                             "' is not an integer in [1, 64]");
    }
    config->wait_for_readers = *n;
  }
  if (f.Set("--record")) {
    if (f.record.empty()) return InvalidArgument("--record: needs a directory");
    config->record.dir = f.record;
  }
  return Status::Ok();
}

// The trackers: one from the flags when the file has none, else the file's (checked).
Status ApplyTrackerFlags(const Flags& f, std::optional<SourceKind> source, IngestConfig* config) {
  if (config->trackers.empty()) {
    TrackerConfig tracker;
    tracker.source = source.value_or(SourceKind::kSim);
    tracker.tracker_id = f.tracker;
    LDST_RETURN_IF_ERROR(CheckId("--tracker", tracker.tracker_id, false));
    if (tracker.source == SourceKind::kSensors) {
      return InvalidArgument(
          "--source sensors: needs --config FILE whose trackers[] have "
          "\"pose\" and/or \"range\" (see --help)");
    }
    config->trackers.push_back(std::move(tracker));
    return Status::Ok();
  }
  if (source) {
    for (std::size_t i = 0; i < config->trackers.size(); ++i) {
      const TrackerConfig& t = config->trackers[i];
      if (t.source != *source) {
        return InvalidArgument("--source " + std::string(SourceKindName(*source)) +
                               ": config.trackers[" + std::to_string(i) + "] ('" + t.tracker_id +
                               "') is a " + SourceKindName(t.source) + " tracker");
      }
    }
  }
  if (f.Set("--tracker")) {
    if (config->trackers.size() != 1) {
      return InvalidArgument("--tracker: the config file has " +
                             std::to_string(config->trackers.size()) +
                             " trackers; set each tracker_id there");
    }
    LDST_RETURN_IF_ERROR(CheckId("--tracker", f.tracker, false));
    config->trackers[0].tracker_id = f.tracker;
    io::JsonValue* trackers = config->config_json.Find("trackers");
    if (trackers != nullptr && trackers->is_array() && trackers->size() == 1) {
      io::JsonValue::Array copy = trackers->AsArray();
      copy[0].Set("tracker_id", f.tracker);
      config->config_json.Set("trackers", std::move(copy));
    }
  }
  return Status::Ok();
}

int CountSources(const IngestConfig& config, SourceKind a, std::optional<SourceKind> b = {}) {
  int n = 0;
  for (const TrackerConfig& t : config.trackers) n += (t.source == a || (b && t.source == *b));
  return n;
}

// Source-specific flags apply to every tracker of that source; a flag nothing uses is an error.
Status ApplySourceFlags(const Flags& f, IngestConfig* config) {
  if (f.Set("--seed") && (!ParseInt64(f.seed) || *ParseInt64(f.seed) < 0)) {
    return InvalidArgument("--seed: '" + f.seed + "' is not an integer >= 0");
  }
  std::optional<Pace> speed;
  if (f.Set("--speed") && !config->recorded) {
    Result<Pace> pace = ParsePace(f.speed);
    if (!pace.ok()) return InvalidArgument("--speed: " + pace.status().message());
    speed = *pace;
  }
  std::optional<std::int64_t> start;
  if (f.Set("--session-start-ns")) {
    start = ParseInt64(f.session_start_ns);
    if (!start || *start < 0) {
      return InvalidArgument("--session-start-ns: '" + f.session_start_ns +
                             "' is not an integer >= 0");
    }
  }
  const bool sim_flags = f.Set("--scenario") || f.Set("--seed") || f.Set("--publish-references");
  if (sim_flags && CountSources(*config, SourceKind::kSim) == 0) {
    const char* flag = f.Set("--scenario") ? "--scenario"
                       : f.Set("--seed")   ? "--seed"
                                           : "--publish-references";
    return InvalidArgument(std::string(flag) +
                           ": only applies to --source sim, and no tracker uses the sim source");
  }
  if ((speed || start) && CountSources(*config, SourceKind::kSim, SourceKind::kReplay) == 0) {
    return InvalidArgument(
        std::string(speed ? "--speed" : "--session-start-ns") +
        ": only applies to the sim, replay and recorded sources, and no tracker uses them");
  }
  if (f.Set("--replay") && CountSources(*config, SourceKind::kReplay) == 0) {
    return InvalidArgument("--replay: only applies to --source replay");
  }
  for (std::size_t i = 0; i < config->trackers.size(); ++i) {
    TrackerConfig& t = config->trackers[i];
    if (t.source == SourceKind::kSim) {
      const bool from_flags = f.Set("--scenario") || !t.sim.scenario_loaded;
      if (f.Set("--scenario")) t.sim.scenario_spec = f.scenario;
      if (f.Set("--seed")) t.sim.seed = static_cast<std::uint64_t>(*ParseInt64(f.seed));
      if (f.Set("--publish-references")) t.sim.publish_references = f.publish_references;
      if (from_flags) {
        LDST_RETURN_IF_ERROR(LoadSimScenario(
            &t.sim, f.Set("--scenario")
                        ? std::string("--scenario")
                        : "config.trackers[" + std::to_string(i) + "].sim.scenario"));
      }
      if (speed) t.sim.speed = *speed;
      if (start) t.sim.session_start_ns = *start;
    } else if (t.source == SourceKind::kReplay) {
      if (f.Set("--replay")) t.replay.path = f.replay;
      if (t.replay.path.empty())
        return InvalidArgument(
            "--replay: --source replay needs --replay FILE (an observations CSV)");
      if (speed) t.replay.speed = *speed;
      if (start) t.replay.session_start_ns = *start;
    }
  }
  return Status::Ok();
}

}  // namespace

Result<CommandLine> ParseCommandLine(const std::vector<std::string>& args) {
  Flags f;
  Declare(&f);
  try {
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them reversed
    f.app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return InvalidArgument(std::string("flag ") + e.what());
  }
  CommandLine line;
  if (f.help) {
    line.help = true;
    return line;
  }
  IngestConfig config;
  if (f.Set("--config")) {
    Result<IngestConfig> file = ConfigFile(f.config);
    if (!file.ok()) return file.status();
    config = std::move(file).value();
  }
  bool recorded = false;
  Result<std::optional<SourceKind>> source = SourceFlag(f, &recorded);
  if (!source.ok()) return source.status();
  if (recorded) {
    LDST_RETURN_IF_ERROR(UseRecording(f, &config));
  } else if (f.Set("--recording")) {
    return InvalidArgument("--recording: only applies to --source recorded");
  }
  LDST_RETURN_IF_ERROR(ApplyProcessFlags(f, &config));
  LDST_RETURN_IF_ERROR(ApplyTrackerFlags(f, *source, &config));
  LDST_RETURN_IF_ERROR(ApplySourceFlags(f, &config));
  line.config = std::move(config);
  return line;
}

}  // namespace ldst::ingest
