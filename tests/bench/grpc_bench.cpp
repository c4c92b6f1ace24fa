// grpc_bench: the gateway's numbers, through its real gRPC API on 127.0.0.1 and loopback DDS.
//
//   1. store insert throughput: positions written through gateway::Store (batched transactions)
//   2. query throughput: positions/s returned by paginated QueryTargetPositions over them
//   3. sustained stream: positions published on DDS -> committed in the store (and one live
//      StreamTargetPositions client), with the drop counters
//   4. calibration run round trip: CreateCalibrationRun (window mode over N stored reference
//      sightings in ldst-calibration) -> WatchCalibrationRun until SUCCEEDED
//
// The gateway runs in this process (the ldst_gateway library, as ldst-gateway's main does);
// ldst-calibration runs as a child process. Everything on a random DDS domain, in a temp dir.
//   ./grpc_bench [--positions 1000000] [--stream-positions 200000] [--sightings 1000] [--runs 20]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "base/exit_codes.hpp"
#include "bus/bus.hpp"
#include "bus_test_env.hpp"
#include "child_process.hpp"
#include "cli/command_line.hpp"
#include "gateway/gateway.hpp"
#include "gateway/store.hpp"
#include "ldst/v1/ldst.grpc.pb.h"
#include "messages/messages.hpp"
#include "reference_point_request.hpp"
#include "service/log.hpp"
#include "sim/scenario.hpp"
#include "sim/simulator.hpp"
#include "test_paths.hpp"

namespace {

using namespace ldst;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

ldst_TargetPosition Position(const std::string& tracker, int target, std::int64_t stamp_ns,
                             std::uint64_t sequence) {
  ldst_TargetPosition p{};
  (void)bus::CopyToFixed(p.tracker_id, tracker);
  (void)bus::CopyToFixed(p.target_id, "T" + std::to_string(target));
  p.stamp_ns = stamp_ns;
  p.lat_deg = 45.0 + 1e-7 * static_cast<double>(sequence % 1000);
  p.lon_deg = 120.0;
  p.height_m = 50.0;
  p.ecef_x_m = -2.2e6;
  p.ecef_y_m = 3.9e6;
  p.ecef_z_m = 4.5e6;
  p.cov_enu_m2[0] = p.cov_enu_m2[4] = p.cov_enu_m2[8] = 0.25;
  p.flags = ldst_TARGET_COVARIANCE_VALID | ldst_TARGET_SIMULATED;
  p.observation_sequence = sequence;
  return p;
}

std::unique_ptr<grpc::ClientContext> Ctx(std::chrono::milliseconds timeout = 30s) {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + timeout);
  return context;
}

struct Percentiles {
  double min = 0, median = 0, p90 = 0, max = 0;
};
Percentiles Summarise(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
  };
  return {v.front(), at(0.5), at(0.9), v.back()};
}

bool WaitUntil(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return condition();
}

// ---- 1. store inserts ------------------------------------------------------------------------

bool BenchStoreInsert(const fs::path& db, std::int64_t count, service::Logger* logger) {
  gateway::StoreOptions options;
  options.path = db.string();
  options.queue_max_rows = count + 1;  // measure the writer, not back-pressure
  service::Counters counters;
  Result<std::unique_ptr<gateway::Store>> store = gateway::Store::Open(options, &counters, logger);
  if (!store.ok()) {
    std::fprintf(stderr, "store: %s\n", store.status().ToString().c_str());
    return false;
  }
  const std::int64_t t0 = msg::NowNs() - count * 1000000;  // 1 kHz, ending now
  const auto start = Clock::now();
  for (std::int64_t i = 0; i < count; ++i)
    (*store)->EnqueuePosition(gateway::PositionFromIdl(Position(
        "bench-1", static_cast<int>(i % 10), t0 + i * 1000000, static_cast<std::uint64_t>(i + 1))));
  const auto queued = Clock::now();
  (*store)->Flush();
  const auto done = Clock::now();
  (*store)->NoteTrackerSeen("bench-1", msg::NowNs());
  (*store)->Close();
  std::printf(
      "store insert        %9lld positions  %8.2f s  %10.0f positions/s (batches of %lld, queueing "
      "%.2f s)\n",
      static_cast<long long>(count), Seconds(done - start),
      static_cast<double>(count) / Seconds(done - start),
      static_cast<long long>(options.flush_rows), Seconds(queued - start));
  const auto bytes = fs::file_size(db) +
                     (fs::exists(db.string() + "-wal") ? fs::file_size(db.string() + "-wal") : 0);
  std::printf("                    database %.1f MB (%.0f bytes/position incl. indexes)\n",
              static_cast<double>(bytes) / 1e6,
              static_cast<double>(bytes) / static_cast<double>(count));
  return true;
}

// ---- 2. queries ------------------------------------------------------------------------------

void BenchQuery(v1::TrackerApi::Stub& api, std::int64_t expected, int page_size) {
  v1::QueryTargetPositionsRequest request;
  request.set_tracker("trackers/bench-1");
  request.set_page_size(page_size);
  std::int64_t total = 0;
  std::vector<double> page_ms;
  const auto start = Clock::now();
  for (;;) {
    v1::QueryTargetPositionsResponse response;
    const auto t = Clock::now();
    const grpc::Status status = api.QueryTargetPositions(Ctx().get(), request, &response);
    page_ms.push_back(Seconds(Clock::now() - t) * 1e3);
    if (!status.ok()) {
      std::fprintf(stderr, "query: %s\n", status.error_message().c_str());
      return;
    }
    total += response.target_positions_size();
    if (response.next_page_token().empty()) break;
    request.set_page_token(response.next_page_token());
  }
  const double s = Seconds(Clock::now() - start);
  const Percentiles p = Summarise(page_ms);
  std::printf(
      "query (paginated)   %9lld positions  %8.2f s  %10.0f positions/s (%zu pages of %d; page "
      "median %.2f ms, p90 %.2f ms)%s\n",
      static_cast<long long>(total), s, static_cast<double>(total) / s, page_ms.size(), page_size,
      p.median, p.p90, total == expected ? "" : "  << COUNT MISMATCH");
}

// ---- 3. sustained DDS stream -----------------------------------------------------------------

// Publishes `count` positions on DDS at `rate` per second (0 = as fast as acknowledgements
// allow), with one live StreamTargetPositions client when `with_client`, and reports what the
// gateway received, committed and streamed.
void BenchStream(gateway::Gateway& gw, v1::TrackerApi::Stub& api,
                 bus::Writer<ldst_TargetPosition>& writer, const std::string& tracker,
                 std::int64_t count, double rate, bool with_client) {
  auto context = Ctx(300s);
  std::unique_ptr<grpc::ClientReader<v1::TargetPosition>> reader;
  std::atomic<std::int64_t> streamed{0};
  std::thread client;
  if (with_client) {
    v1::StreamTargetPositionsRequest stream_request;
    stream_request.set_tracker("trackers/" + tracker);
    reader = api.StreamTargetPositions(context.get(), stream_request);
    reader->WaitForInitialMetadata();
    client = std::thread([&] {
      v1::TargetPosition p;
      while (reader->Read(&p)) {
        ++streamed;
        if (p.observation_sequence() == static_cast<std::uint64_t>(count)) break;
      }
    });
  }
  const std::int64_t stored_before = gw.store().total_positions();
  const std::uint64_t received_before = gw.counters().Value("positions_received");
  const std::uint64_t dropped_before = gw.counters().Value("stream_positions_dropped");
  const std::uint64_t store_dropped_before = gw.counters().Value("positions_store_dropped");
  constexpr int kTargets = 100;  // 100 instances x keep-last 100
  const std::int64_t t0 = msg::NowNs();
  const auto start = Clock::now();
  for (std::int64_t i = 0; i < count; ++i) {
    if (rate > 0 && i % 100 == 0) {
      std::this_thread::sleep_until(
          start + std::chrono::duration_cast<Clock::duration>(
                      std::chrono::duration<double>(static_cast<double>(i) / rate)));
    }
    (void)writer.Write(Position(tracker, static_cast<int>(i % kTargets), t0 + i * 100000,
                                static_cast<std::uint64_t>(i + 1)));
    if (rate <= 0 && i % 2000 == 1999) (void)writer.WaitForAcks(10s);
  }
  (void)writer.WaitForAcks(10s);
  const auto published = Clock::now();
  // Done when everything is stored, or nothing moved for a second (samples were lost).
  std::int64_t last = -1;
  auto last_change = Clock::now();
  while (gw.store().total_positions() - stored_before < count && Clock::now() - last_change < 1s) {
    const std::int64_t now_stored = gw.store().total_positions();
    if (now_stored != last) {
      last = now_stored;
      last_change = Clock::now();
    }
    std::this_thread::sleep_for(2ms);
  }
  const auto stored =
      gw.store().total_positions() - stored_before >= count ? Clock::now() : last_change;
  const std::int64_t committed = gw.store().total_positions() - stored_before;
  if (with_client) {
    WaitUntil([&] { return streamed.load() >= count; }, 1s);
    context->TryCancel();
    client.join();
    (void)reader->Finish();
  }
  const std::uint64_t received = gw.counters().Value("positions_received") - received_before;
  char rate_text[32];
  if (rate > 0)
    std::snprintf(rate_text, sizeof rate_text, "%.0f/s", rate);
  else
    std::snprintf(rate_text, sizeof rate_text, "max");
  std::printf(
      "DDS -> store @%-7s %8lld positions  %8.2f s  %10.0f positions/s committed (published at "
      "%.0f/s; "
      "received %llu, lost on DDS %lld, store-dropped %llu)\n",
      rate_text, static_cast<long long>(count), Seconds(stored - start),
      static_cast<double>(committed) / Seconds(stored - start),
      static_cast<double>(count) / Seconds(published - start),
      static_cast<unsigned long long>(received),
      static_cast<long long>(count) - static_cast<long long>(received),
      static_cast<unsigned long long>(gw.counters().Value("positions_store_dropped") -
                                      store_dropped_before));
  if (with_client) {
    std::printf(
        "  live stream client  %lld of %llu positions delivered, %llu dropped (drop-oldest, queue "
        "1024)\n",
        static_cast<long long>(streamed.load()), static_cast<unsigned long long>(received),
        static_cast<unsigned long long>(gw.counters().Value("stream_positions_dropped") -
                                        dropped_before));
  }
}

// ---- 4. calibration round trip ---------------------------------------------------------------

void BenchCalibration(v1::TrackerApi::Stub& api, bus::Participant& participant, int domain,
                      const fs::path& dir, int sightings, int runs) {
  ldst::testing::ChildProcess* calibration = nullptr;
  auto process =
      ldst::testing::ChildProcess::Start(test_paths::kCalibration,
                                         {"--domain", std::to_string(domain), "--db",
                                          (dir / "calibration.db").string(), "--log-level", "warn"},
                                         dir / "calibration", false);
  calibration = process.get();
  if (calibration == nullptr) return;

  // A paper:12 session long enough for `sightings` reference sightings (2 points at 1 Hz).
  sim::Scenario scenario = sim::PaperScenario(12).value();
  scenario.tracker_id = "cal-1";
  scenario.duration_s = sightings / 2.0 + 1.0;
  scenario.target_rate_hz = 0.0;
  const sim::SimulatedRun session = sim::Simulate(scenario, 1).value();
  for (const ReferencePoint& r : session.references) {
    const v1::CreateReferencePointRequest request = gateway_test::ReferencePointRequest(r);
    v1::ReferencePoint created;
    (void)api.CreateReferencePoint(Ctx().get(), request, &created);
  }
  auto obs_topic = bus::Topic<ldst_Observation>::Create(participant).value();
  auto obs_writer = bus::Writer<ldst_Observation>::Create(participant, obs_topic).value();
  auto status_topic = bus::Topic<ldst_ProcessStatus>::Create(participant).value();
  auto status_reader = bus::Reader<ldst_ProcessStatus>::Create(participant, status_topic).value();
  auto stored_sightings = [&]() -> std::int64_t {
    static std::int64_t last = 0;
    Result<std::vector<bus::Owned<ldst_ProcessStatus>>> statuses = status_reader.Take();
    if (statuses.ok()) {
      for (const auto& s : *statuses) {
        if (bus::FromFixed(s.process_kind) != "calibration") continue;
        for (const ldst_Counter& c : bus::ViewSequence(s.counters))
          if (bus::FromFixed(c.name) == "sightings_stored")
            last = static_cast<std::int64_t>(c.value);
      }
    }
    return last;
  };
  if (!obs_writer.WaitForReaders(2, 15s).ok()) {  // the gateway's and the service's
    std::fprintf(stderr, "calibration: ldst-calibration did not come up:\n%s\n",
                 calibration->Stderr().c_str());
    return;
  }
  std::this_thread::sleep_for(300ms);  // the catalog reaches the service
  const std::int64_t base_ns =
      msg::NowNs() - static_cast<std::int64_t>(scenario.duration_s * 1e9) - 1000000000LL;
  int published = 0;
  for (std::size_t i = 0; i < session.observations.size() && published < sightings; ++i) {
    const Observation& o = session.observations[i];
    if (!o.reference_id) continue;
    ldst_Observation idl{};
    (void)msg::ObservationToIdl(o, static_cast<std::uint64_t>(i + 1), &idl,
                                base_ns + static_cast<std::int64_t>(o.stamp_s * 1e9));
    (void)obs_writer.Write(idl);
    if (++published % 500 == 0) (void)obs_writer.WaitForAcks(10s);
  }
  (void)obs_writer.WaitForAcks(10s);
  if (!WaitUntil([&] { return stored_sightings() >= published; }, 20s)) {
    std::fprintf(stderr, "calibration: the service stored %lld of %d sightings\n",
                 static_cast<long long>(stored_sightings()), published);
  }

  for (const auto& [label, model] :
       {std::pair{"paper", v1::ATTITUDE_MODEL_PAPER}, std::pair{"tilt", v1::ATTITUDE_MODEL_TILT}}) {
    std::vector<double> ms, create_ms, service_ms;
    int used = 0;
    for (int r = 0; r < runs; ++r) {
      v1::CreateCalibrationRunRequest request;
      request.set_parent("trackers/cal-1");
      request.mutable_calibration_run()->set_model(model);
      auto* window = request.mutable_calibration_run()->mutable_window();
      window->mutable_start_time()->set_seconds(base_ns / 1000000000LL - 1);
      window->mutable_end_time()->set_seconds(msg::NowNs() / 1000000000LL + 1);
      const auto start = Clock::now();
      v1::CalibrationRun run;
      const grpc::Status status = api.CreateCalibrationRun(Ctx().get(), request, &run);
      create_ms.push_back(Seconds(Clock::now() - start) * 1e3);
      if (!status.ok()) {
        std::fprintf(stderr, "calibration: %s\n", status.error_message().c_str());
        break;
      }
      v1::WatchCalibrationRunRequest watch;
      watch.set_name(run.name());
      auto context = Ctx();
      auto reader = api.WatchCalibrationRun(context.get(), watch);
      v1::CalibrationRun state;
      while (reader->Read(&state)) {
      }
      (void)reader->Finish();
      const double elapsed = Seconds(Clock::now() - start) * 1e3;
      if (state.state() != v1::CalibrationRun::SUCCEEDED) {
        std::fprintf(stderr, "calibration run %s: %s\n", run.name().c_str(),
                     state.error_message().c_str());
        break;
      }
      used = static_cast<int>(state.observability().sightings_used());
      ms.push_back(elapsed);
      // Gateway clock: request committed (create_time) -> final reply handled (update_time).
      const auto ns = [](const google::protobuf::Timestamp& t) {
        return t.seconds() * 1000000000LL + t.nanos();
      };
      service_ms.push_back(static_cast<double>(ns(state.update_time()) - ns(state.create_time())) *
                           1e-6);
    }
    const Percentiles p = Summarise(ms);
    const Percentiles c = Summarise(create_ms);
    const Percentiles sv = Summarise(service_ms);
    std::printf(
        "calibration round trip (%s, window over %d stored sightings, %zu runs): min %.1f ms, "
        "median %.1f ms, p90 %.1f ms, max %.1f ms\n"
        "  of which CreateCalibrationRun (acknowledged after its commit) median %.1f ms; request "
        "published -> final reply handled by the gateway median %.1f ms\n",
        label, used, ms.size(), p.min, p.median, p.p90, p.max, c.median, sv.median);
  }
  const int code = calibration->Stop();
  if (code != 0) std::fprintf(stderr, "ldst-calibration exited %d\n", code);
}

// The command line's values, defaults as --help shows them.
struct BenchFlags {
  std::int64_t positions = 1000000;
  long page_size = 1000;
  std::int64_t stream_positions = 200000;
  double stream_seconds = 5;
  std::string stream_rates = "10000,50000,100000";
  long sightings = 1000;
  long runs = 20;
  std::string dir;
};

void AddFlags(CLI::App& app, BenchFlags* f) {
  app.add_option("--positions", f->positions, "positions stored, then queried");
  app.add_option("--page-size", f->page_size, "QueryTargetPositions page size");
  app.add_option("--stream-positions", f->stream_positions,
                 "positions of the as-fast-as-possible DDS bursts");
  app.add_option("--stream-seconds", f->stream_seconds, "duration of each fixed-rate DDS stream");
  app.add_option("--stream-rates", f->stream_rates,
                 "fixed DDS publish rates (positions/s), comma-separated");
  app.add_option("--sightings", f->sightings, "stored reference sightings of the calibration run");
  app.add_option("--runs", f->runs, "calibration runs per model");
  app.add_option("--dir", f->dir, "work folder (default: a fresh temp dir, removed afterwards)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Gateway benchmarks through gRPC on 127.0.0.1 and loopback DDS.", "grpc_bench");
  cli::Configure(app);
  BenchFlags f;
  AddFlags(app, &f);
  if (std::optional<int> code = cli::ParseMain(app, argc, argv)) return *code;
  const bool own_dir = f.dir.empty();
  const fs::path dir =
      own_dir ? fs::temp_directory_path() / ("ldst_grpc_bench_" + std::to_string(::getpid()))
              : fs::path(f.dir);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int domain = std::uniform_int_distribution<int>(
      1, 200)(*std::make_unique<std::mt19937>(std::random_device{}()));
  service::Logger logger("grpc_bench", service::LogLevel::kWarn);

  if (!BenchStoreInsert(dir / "gateway.db", f.positions, &logger)) return kExitFailed;

  gateway::GatewayOptions options;
  options.listen = "127.0.0.1:0";
  options.domain = domain;
  options.store.path = (dir / "gateway.db").string();
  options.stream_queue_depth = 1024;
  Result<std::unique_ptr<gateway::Gateway>> gw = gateway::Gateway::Create(options, &logger);
  if (!gw.ok()) {
    std::fprintf(stderr, "gateway: %s\n", gw.status().ToString().c_str());
    return kExitFailed;
  }
  std::thread loop([&] { (void)(*gw)->Run(nullptr); });
  auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string((*gw)->port()),
                                     grpc::InsecureChannelCredentials());
  auto api = v1::TrackerApi::NewStub(channel);
  bus::Participant participant =
      bus::Participant::Create(static_cast<dds_domainid_t>(domain)).value();

  BenchQuery(*api, f.positions, static_cast<int>(f.page_size));
  {
    auto topic = bus::Topic<ldst_TargetPosition>::Create(participant).value();
    auto writer = bus::Writer<ldst_TargetPosition>::Create(participant, topic).value();
    if (!writer.WaitForReaders(1, 10s).ok()) {
      std::fprintf(stderr, "stream: the gateway's reader did not match\n");
      return kExitFailed;
    }
    const std::int64_t n = f.stream_positions;
    const double seconds = f.stream_seconds;
    std::vector<double> rates;
    for (std::size_t start = 0; start < f.stream_rates.size();) {
      const std::string& text = f.stream_rates;
      const std::size_t comma = text.find(',', start);
      rates.push_back(std::strtod(text.substr(start, comma - start).c_str(), nullptr));
      start = comma == std::string::npos ? text.size() : comma + 1;
    }
    for (double rate : rates) {
      if (rate <= 0) continue;
      BenchStream(**gw, *api, writer, "stream-" + std::to_string(static_cast<int>(rate)),
                  static_cast<std::int64_t>(rate * seconds), rate, true);
    }
    BenchStream(**gw, *api, writer, "burst", n, 0, false);
    BenchStream(**gw, *api, writer, "burst-client", n, 0, true);
  }
  BenchCalibration(*api, participant, domain, dir, static_cast<int>(f.sightings),
                   static_cast<int>(f.runs));

  (*gw)->RequestStop();
  loop.join();
  (*gw)->Shutdown();
  gw->reset();
  if (own_dir) fs::remove_all(dir);
  return kExitOk;
}
