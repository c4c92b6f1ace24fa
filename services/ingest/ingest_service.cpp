#include "ingest_service.hpp"

#include <poll.h>

#include <algorithm>
#include <array>
#include <map>
#include <optional>
#include <set>
#include <thread>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "geoid_cache.hpp"
#include "ingest_counters.hpp"
#include "io/number_text.hpp"
#include "io/sightings_csv.hpp"
#include "messages/messages.hpp"
#include "recorded_runner.hpp"
#include "recording.hpp"
#include "sensor_runner.hpp"
#include "service/status.hpp"
#include "session_runner.hpp"
#include "sim/simulator.hpp"

namespace ldst::ingest {
namespace {

using namespace std::chrono_literals;
using Json = io::JsonValue;

constexpr auto kMaxPollWait = 50ms;

// The observations of a replay tracker's CSV (one tracker's rows, in stamp order).
Result<std::vector<Observation>> ReplayRows(const TrackerConfig& t, const std::string& where,
                                            TrackerCounters* counters, service::Logger* log) {
  io::ReadReport report;
  Result<std::vector<Observation>> rows =
      io::ReadObservationsCsv(t.replay.path, t.default_sigmas, &report);
  if (!rows.ok()) {
    return Status(StatusCode::kIoError,
                  "tracker " + t.tracker_id + ": replay: " + rows.status().message());
  }
  counters->Add(counter::kReplayRowsSkipped, report.rows_skipped);
  for (std::size_t k = 0; k < report.issues.size() && k < 20; ++k) {
    log->Warn("replay_row_skipped", {{"tracker_id", t.tracker_id},
                                     {"file", t.replay.path},
                                     {"reason", report.issues[k].message}});
  }
  std::set<std::string> ids;
  for (const Observation& o : *rows) ids.insert(o.tracker_id);
  std::vector<Observation> selected;
  if (t.replay.select_tracker_id.empty()) {
    if (ids.size() > 1) {
      return InvalidArgument(
          fmt::format("{}.replay.select_tracker_id: {} holds several trackers ({}); choose one",
                      where, t.replay.path, fmt::join(ids, ", ")));
    }
    selected = std::move(rows).value();
  } else {
    for (Observation& o : *rows) {
      if (o.tracker_id == t.replay.select_tracker_id) selected.push_back(std::move(o));
    }
  }
  std::stable_sort(
      selected.begin(), selected.end(),
      [](const Observation& a, const Observation& b) { return a.stamp_s < b.stamp_s; });
  return selected;
}

}  // namespace

struct IngestService::Impl {
  IngestConfig config;
  service::Logger* log = nullptr;
  service::Counters counters;
  BusOutputs bus;  // declared before everything that uses its entities
  std::unique_ptr<service::StatusPublisher> status;
  std::unique_ptr<bus::ShutdownSignal> shutdown;
  GeoidCache geoids;
  std::unique_ptr<RecordingWriter> recorder;
  std::vector<std::unique_ptr<Runner>> runners;
  std::string last_event;
  std::chrono::steady_clock::time_point next_match_check{};
  std::array<int, 4> matched_readers = {0, 0, 0, 0};

  ~Impl() {
    runners.clear();
    status.reset();
    shutdown.reset();
  }

  Result<const nmea::GeoidModel*> Geoid(const PoseSourceConfig& source, const std::string& where) {
    if (source.format.empty()) return static_cast<const nmea::GeoidModel*>(nullptr);
    std::string note;
    Result<const nmea::GeoidModel*> model = geoids.Get(source.geoid, where + ".geoid", &note);
    if (!note.empty()) log->Info("geoid_model", {{"detail", note}});
    return model;
  }

  Status MakeSensorRunner(const Shared& shared, const TrackerConfig& t, const std::string& where,
                          bool several) {
    Result<const nmea::GeoidModel*> pose_geoid = Geoid(t.pose, where + ".pose");
    if (!pose_geoid.ok()) return pose_geoid.status();
    Result<const nmea::GeoidModel*> position_geoid = Geoid(t.position, where + ".position");
    if (!position_geoid.ok()) return position_geoid.status();
    Result<std::unique_ptr<Runner>> runner =
        config.recorded
            ? MakeRecordedRunner(shared, t, several, *config.recorded, *pose_geoid, *position_geoid)
            : ingest::MakeSensorRunner(shared, t, several, *pose_geoid, *position_geoid);
    if (!runner.ok()) {
      return {runner.status().code(), "tracker " + t.tracker_id + ": " + runner.status().message()};
    }
    runners.push_back(std::move(runner).value());
    return Status::Ok();
  }

  Status MakeRunners() {
    const bool several = config.trackers.size() > 1;
    const Shared shared{&bus, log, &counters, &config, &last_event, recorder.get()};
    for (std::size_t i = 0; i < config.trackers.size(); ++i) {
      const TrackerConfig& t = config.trackers[i];
      const std::string where = fmt::format("config.trackers[{}]", i);
      if (t.source == SourceKind::kSim) {
        Result<sim::SimulatedRun> run = sim::Simulate(t.sim.scenario, t.sim.seed);
        if (!run.ok())
          return {StatusCode::kFailedPrecondition,
                  "tracker " + t.tracker_id + ": simulation failed: " + run.status().message()};
        std::vector<ReferencePoint> references;
        if (t.sim.publish_references) references = run->references;
        runners.push_back(MakeSessionRunner(shared, t, several, std::move(run->observations),
                                            std::move(references), t.sim.speed,
                                            t.sim.session_start_ns, "sim"));
      } else if (t.source == SourceKind::kReplay) {
        TrackerCounters tc(&counters, several ? t.tracker_id + "/" : "");
        Result<std::vector<Observation>> rows = ReplayRows(t, where, &tc, log);
        if (!rows.ok()) return rows.status();
        runners.push_back(MakeSessionRunner(shared, t, several, std::move(rows).value(), {},
                                            t.replay.speed, t.replay.session_start_ns, "replay"));
      } else if (Status s = MakeSensorRunner(shared, t, where, several); !s.ok()) {
        return s;
      }
    }
    return Status::Ok();
  }

  Status StartRecording() {
    if (config.record.dir.empty()) return Status::Ok();
    Result<std::unique_ptr<RecordingWriter>> writer = RecordingWriter::Open(
        config.record.dir, config.record.max_file_bytes, config.config_json, msg::NowNs());
    if (!writer.ok()) return writer.status();
    recorder = std::move(writer).value();
    log->Info("recording", {{"dir", config.record.dir}});
    return Status::Ok();
  }

  void StopRecording() {
    if (!recorder) return;
    std::map<std::string, std::uint64_t> snapshot;
    for (const auto& [name, value] : counters.Snapshot()) snapshot[name] = value;
    const Status s = recorder->Close(snapshot, msg::NowNs());
    if (!s.ok()) log->Warn("record_failed", {{"reason", s.message()}});
    log->Info("recording_closed",
              {{"dir", config.record.dir}, {"lines", static_cast<double>(recorder->lines())}});
  }
};

IngestService::IngestService(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
IngestService::~IngestService() = default;
service::Counters& IngestService::counters() { return impl_->counters; }

Result<std::unique_ptr<IngestService>> IngestService::Create(IngestConfig config,
                                                             service::Logger* logger) {
  auto impl = std::make_unique<Impl>();
  impl->config = std::move(config);
  impl->log = logger;
  for (const std::string& name : CounterNames()) impl->counters.Get(name);
  const bool references = std::any_of(
      impl->config.trackers.begin(), impl->config.trackers.end(), [](const TrackerConfig& t) {
        return t.source == SourceKind::kSim && t.sim.publish_references;
      });
  std::vector<std::string> tracker_ids;
  for (const TrackerConfig& t : impl->config.trackers) tracker_ids.push_back(t.tracker_id);
  if (Status s = impl->bus.Open(impl->config.domain, tracker_ids, references); !s.ok()) return s;
  const std::string process_id = impl->config.process_id.empty()
                                     ? service::StatusPublisher::DefaultProcessId("sensor-ingest")
                                     : impl->config.process_id;
  const std::string status_tracker =
      impl->config.trackers.size() == 1 ? impl->config.trackers[0].tracker_id : "";
  auto status = service::StatusPublisher::Create(
      *impl->bus.participant, "sensor-ingest", process_id, status_tracker, &impl->counters,
      std::chrono::milliseconds(impl->config.status_period_ms));
  if (!status.ok()) return status.status();
  impl->status = std::move(status).value();
  auto shutdown = bus::ShutdownSignal::Install(*impl->bus.participant);
  if (!shutdown.ok()) return shutdown.status();
  impl->shutdown = std::move(shutdown).value();

  if (Status s = impl->StartRecording(); !s.ok()) return s;
  if (Status s = impl->MakeRunners(); !s.ok()) return s;
  Json trackers = Json::Array{};
  for (const TrackerConfig& t : impl->config.trackers) {
    trackers.Push(t.tracker_id + " (" + SourceKindName(t.source) + ")");
  }
  impl->log->Info("started", {{"process_id", process_id},
                              {"domain", impl->config.domain},
                              {"trackers", trackers},
                              {"exit_when_done", impl->config.exit_when_done}});
  return std::unique_ptr<IngestService>(new IngestService(std::move(impl)));
}

void IngestService::LogMatchedReaders(std::chrono::steady_clock::time_point now) {
  Impl& s = *impl_;
  if (now < s.next_match_check) return;
  s.next_match_check = now + 100ms;
  const std::array<int, 4> matched = s.bus.MatchedReaders();
  if (matched == s.matched_readers) return;
  s.matched_readers = matched;
  // Writers know their readers from here on: samples written now reach them (volatile topics).
  s.log->Info("readers_matched", {{"pose_readers", matched[0]},
                                  {"range_readers", matched[1]},
                                  {"observation_readers", matched[2]},
                                  {"reference_readers", matched[3]}});
}

int IngestService::Run() {
  Impl& s = *impl_;
  std::optional<Clock::time_point> drain_until;
  std::vector<Runner::PollItem> items;
  std::vector<pollfd> fds;
  (void)s.status->Publish(service::ProcessState::kRunning, "");
  while (!s.shutdown->requested()) {
    const auto now = Clock::now();
    Clock::time_point wake = now + kMaxPollWait;
    for (const auto& r : s.runners) wake = std::min(wake, r->NextWake(now));
    items.clear();
    for (const auto& r : s.runners) r->CollectPollItems(&items);
    fds.clear();
    for (const Runner::PollItem& item : items) {
      fds.push_back({item.transport->poll_fd(), item.transport->poll_events(), 0});
    }
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(wake - now);
    const int timeout_ms =
        static_cast<int>(std::clamp<std::int64_t>(wait.count(), 0, kMaxPollWait.count()));
    if (fds.empty()) {
      if (timeout_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
    } else {
      const int n = ::poll(fds.data(), fds.size(), timeout_ms);
      if (n > 0) {
        for (std::size_t i = 0; i < fds.size(); ++i) {
          if (fds[i].revents != 0) *items[i].ready = true;
        }
      }
    }
    const auto after = Clock::now();
    for (const auto& r : s.runners) r->Service(after);

    LogMatchedReaders(after);
    bool healthy = true;
    for (const auto& r : s.runners) healthy = healthy && r->healthy();
    (void)s.status->MaybePublish(
        healthy ? service::ProcessState::kRunning : service::ProcessState::kDegraded, s.last_event);

    if (s.config.exit_when_done && !drain_until) {
      bool all_done = true, any_finite = false;
      for (const auto& r : s.runners) {
        any_finite = any_finite || r->finite();
        all_done = all_done && r->finite() && r->done();
      }
      if (any_finite && all_done) {
        drain_until = after + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(s.config.drain_s));
        s.log->Info("done", {{"detail", "every source is done; draining for " +
                                            io::FormatShortest(s.config.drain_s) + " s"}});
      }
    }
    if (drain_until && after >= *drain_until) break;
  }
  for (const auto& r : s.runners) r->Stop();
  s.StopRecording();
  const bool by_signal = s.shutdown->requested();
  (void)s.status->Publish(service::ProcessState::kStopping,
                          by_signal
                              ? "stopping on signal " + std::to_string(s.shutdown->signal_number())
                              : "stopping: done");
  (void)s.bus.WaitForAcks(kAckWait);
  Json counters = Json::Object{};
  for (const auto& [name, value] : s.counters.Snapshot()) {
    if (name.find('/') == std::string::npos) counters.Set(name, static_cast<double>(value));
  }
  s.log->Info("stopped", {{"reason", by_signal ? "signal" : "done"},
                          {"signal", s.shutdown->signal_number()},
                          {"counters", counters}});
  return 0;
}

}  // namespace ldst::ingest
