#pragma once
// ldst-ingest configuration: the command-line flags and the JSON config file (HelpText() is
// the reference, with an example; services/ingest/examples/ has complete files).
//
// Precedence: built-in defaults < config file < flags. Every error is an InvalidArgument whose
// message names the offending flag ("--speed: ...") or config member
// ("config.trackers[1].range.transport.baud: ..."); ldst-ingest exits 2 on it.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "io/json.hpp"
#include "service/config.hpp"
#include "service/log.hpp"
#include "tracker_config.hpp"

namespace ldst::ingest {

inline constexpr int kMaxDomain = static_cast<int>(service::kMaxDomainId);

/// Recording of every raw input line (recording.hpp); dir "" = no recording.
struct RecordConfig {
  std::string dir;
  std::uint64_t max_file_bytes = 64ull << 20;  ///< a data file is closed beyond this size
};

/// --source recorded: replay a recording's lines through the sensor path (trackers from its
/// manifest).
struct RecordedSourceConfig {
  std::string dir;
  Pace speed;  ///< realtime by default; max = as fast as the readers acknowledge
};

struct IngestConfig {
  int domain = 0;
  service::LogLevel log_level = service::LogLevel::kInfo;
  std::string process_id;  ///< "" = sensor-ingest@<host>/<pid>
  std::int64_t status_period_ms = 1000;
  bool exit_when_done = false;
  double wait_for_readers_s = 5.0;  ///< finite sources wait this long for a matching reader
  /// sim, replay and recorded sources wait (up to wait_for_readers_s) until this many
  /// Observation readers have matched: e.g. 2 for positioning and calibration, so that neither
  /// misses the first observations while the other's discovery (a DDS Security handshake) ends.
  std::int64_t wait_for_readers = 1;
  double drain_s = 1.0;  ///< after the last finite source, before exiting
  std::vector<TrackerConfig> trackers;
  RecordConfig record;
  std::optional<RecordedSourceConfig> recorded;
  /// The configuration as JSON (the file's, with the flags' tracker changes): what a
  /// recording's manifest keeps so that the session can be played again.
  io::JsonValue config_json = io::JsonValue::Object{};
};

/// The parsed command line: --help, or a complete validated configuration.
struct CommandLine {
  bool help = false;
  IngestConfig config;
};

/// Parses argv (without the program name), reads --config, applies the flags.
Result<CommandLine> ParseCommandLine(const std::vector<std::string>& args);

/// A config file's JSON object -> configuration (trackers may be empty: then flags decide).
/// `where` prefixes member paths in errors ("config").
Result<IngestConfig> ConfigFromJson(const io::JsonValue& json, const std::string& where = "config");

/// Loads sim->scenario from sim->scenario_spec; errors are prefixed with `where`.
Status LoadSimScenario(SimSourceConfig* sim, const std::string& where);

/// The --help text: flags, config file reference, an example, the LDS line format, counters.
std::string HelpText();

}  // namespace ldst::ingest
