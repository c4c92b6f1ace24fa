// load_bench: the load figures of issue 11 through the real ldst-positioning and ldst-gateway
// processes on loopback DDS, with a gRPC stream client and periodic queries on the gateway.
//
//   this process ("ingest")   ldst-positioning            ldst-gateway (SQLite store, gRPC)
//   Observation writer ----->  reader history  --------->  reader -> store queue -> SQLite
//                              TargetPosition writer --+      \-> stream queue per client ->
//   TargetPosition reader <----------------------------+          this process's stream client
//
//   load_bench burst [--base-hz 1000] [--factor 10] [--burst-s 10] [--before-s 5] [--after-s 20]
//   load_bench soak  [--minutes 30] [--base-hz 1000] [--sample-s 60]
//
// burst: --base-hz for --before-s, then factor x base-hz for --burst-s, then base-hz for
// --after-s. Printed: every queue's limit and its drops (never silent: each published
// observation is either received or counted by some queue, else the bench exits 1); VmRSS of
// both services before, at peak and after; the publish-to-receipt latency (p99 per 100 ms) of
// the base rate before the burst, during it, and the time after the burst's end until the p99
// is back to normal (<= 2 x the p99 before the burst + 1 ms) and stays there.
// soak: base-hz for --minutes; VmRSS and open fds of both services every --sample-s, the growth
// from the first sample to the last (and per hour). Not CI (30 min); `--minutes 5` for a short run.
//
// The base rate, 1 kHz on one tracker, is bus_bench's first latency phase (--rates 1000); the
// burst, 10 kHz, its second.

#include <dirent.h>

#include <algorithm>
#include <atomic>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <grpcpp/grpcpp.h>
#include <sys/prctl.h>

#include "base/exit_codes.hpp"
#include "cli/command_line.hpp"
#include "ldst/v1/ldst.grpc.pb.h"
#include "messages/messages.hpp"
#include "proc_status.hpp"
#include "service_harness.hpp"
#include "test_paths.hpp"

namespace ldst::bench {
namespace {

using testing::ChildProcess;
using testing::Clock;
using namespace std::chrono_literals;

const std::string kTracker = "load-1";

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

using ldst::testing::ProcStatus;
using ldst::testing::ReadProcStatus;

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return NAN;
  const std::size_t k =
      std::min(values.size() - 1, static_cast<std::size_t>(p * static_cast<double>(values.size())));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

struct Flags {
  std::string mode;
  double base_hz = 1000, factor = 10, burst_s = 10, before_s = 5, after_s = 20;
  double minutes = 30, sample_s = 60, query_period_s = 10;
  long store_queue_max_rows = 200000, stream_queue_depth = 1024;
  long domain = 0;
};

/// The newest counters of each process kind's ProcessStatus.
class StatusBoard {
 public:
  explicit StatusBoard(const bus::Participant& p) : statuses_(p) {}
  std::uint64_t Get(const std::string& kind, const std::string& name) {
    statuses_.Poll();
    for (const auto& s : statuses_.samples()) {
      const std::string k = bus::FromFixed(s.process_kind);
      for (const ldst_Counter& c : bus::ViewSequence(s.counters))
        last_[k][bus::FromFixed(c.name)] = c.value;
    }
    statuses_.Clear();
    return last_[kind][name];
  }

 private:
  testing::Collector<ldst_ProcessStatus> statuses_;
  std::map<std::string, std::map<std::string, std::uint64_t>> last_;
};

/// A StreamTargetPositions client on its own thread: counts what it reads, and the drops the
/// gateway reports in the trailer ("ldst-dropped-positions") when the stream ends.
class StreamClient {
 public:
  StreamClient(std::shared_ptr<grpc::Channel> channel) : stub_(v1::TrackerApi::NewStub(channel)) {
    thread_ = std::thread([this] { Run(); });
  }
  ~StreamClient() { Stop(); }
  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (context_ != nullptr) context_->TryCancel();
      stopped_ = true;
    }
    if (thread_.joinable()) thread_.join();
  }
  std::uint64_t received() const { return received_.load(); }
  std::uint64_t dropped() const { return dropped_.load(); }
  bool open() const { return open_.load(); }

 private:
  void Run() {
    grpc::ClientContext context;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopped_) return;
      context_ = &context;
    }
    v1::StreamTargetPositionsRequest request;
    request.set_tracker("trackers/" + kTracker);
    auto reader = stub_->StreamTargetPositions(&context, request);
    reader->WaitForInitialMetadata();  // the gateway sends it as soon as the stream is open
    open_ = true;
    v1::TargetPosition p;
    while (reader->Read(&p)) received_.fetch_add(1, std::memory_order_relaxed);
    (void)reader->Finish();
    const auto& trailers = context.GetServerTrailingMetadata();
    if (auto it = trailers.find("ldst-dropped-positions"); it != trailers.end())
      dropped_ = std::stoull(std::string(it->second.data(), it->second.size()));
    std::lock_guard<std::mutex> lock(mutex_);
    context_ = nullptr;
  }
  std::unique_ptr<v1::TrackerApi::Stub> stub_;
  std::mutex mutex_;
  grpc::ClientContext* context_ = nullptr;
  bool stopped_ = false;
  std::atomic<bool> open_{false};
  std::atomic<std::uint64_t> received_{0}, dropped_{0};
  std::thread thread_;
};

/// The bench's side of the bus: the Observation writer and the TargetPosition receiver.
class Pipeline {
 public:
  Status Open(int domain) {
    auto participant = bus::Participant::Create(static_cast<dds_domainid_t>(domain));
    if (!participant.ok()) return participant.status();
    participant_.emplace(std::move(participant).value());
    observations_.emplace(testing::MakeWriter<ldst_Observation>(*participant_));
    positions_.emplace(*participant_);
    board_.emplace(*participant_);
    Observation o;
    o.tracker_id = kTracker;
    o.observer = {31.2, 121.5, 12.0};
    o.attitude = {0.5, 0.01, 0.002};
    o.range_m = 1000.0;
    o.target_id = "T1";
    o.sigma = {0.02, 1e-4, 1e-4, 1e-4, 0.1};
    return msg::ObservationToIdl(o, 0, &template_, msg::NowNs());
  }
  Status WaitForServices() {
    if (Status s = observations_->writer.WaitForReaders(2, 20s); !s.ok()) return s;
    return positions_->reader().WaitForWriters(1, 20s);
  }
  /// Room for `count` samples' publish and receipt times.
  void Reserve(std::size_t count) {
    publish_ns_.assign(count + 2, 0);
    receive_ns_.assign(count + 2, 0);
  }
  /// Publishes one observation (sequence = published + 1) now; false if the write failed.
  bool PublishOne() {
    ldst_Observation o = template_;
    o.sequence = ++published_;
    o.stamp_ns = msg::NowNs();
    if (o.sequence < publish_ns_.size()) publish_ns_[o.sequence] = SteadyNs();
    const bool ok = observations_->writer.Write(o).ok();
    if (!ok) ++write_errors_;
    return ok;
  }
  /// Takes the positions that arrived; records each one's receipt time.
  void Receive() {
    for (;;) {
      auto taken = positions_->reader().Take(4096);
      if (!taken.ok() || taken->empty()) return;
      const std::int64_t now = SteadyNs();
      for (const ldst_TargetPosition& p : *taken) {
        if (bus::ViewFixed(p.tracker_id) != kTracker) continue;
        if (p.observation_sequence >= receive_ns_.size()) continue;
        if (receive_ns_[p.observation_sequence] == 0) ++received_;
        receive_ns_[p.observation_sequence] = now;
      }
    }
  }
  /// Latency (us) of the samples published in [from_ns, to_ns) (steady clock) that arrived.
  std::vector<double> Latencies(std::int64_t from_ns, std::int64_t to_ns) const {
    std::vector<double> out;
    for (std::uint64_t s = 1; s <= published_ && s < publish_ns_.size(); ++s) {
      if (publish_ns_[s] < from_ns || publish_ns_[s] >= to_ns || receive_ns_[s] == 0) continue;
      out.push_back(static_cast<double>(receive_ns_[s] - publish_ns_[s]) * 1e-3);
    }
    return out;
  }
  StatusBoard& board() { return *board_; }
  std::uint64_t published() const { return published_; }
  std::uint64_t received() const { return received_.load(); }
  std::uint64_t write_errors() const { return write_errors_; }

 private:
  std::optional<bus::Participant> participant_;
  std::optional<testing::Endpoint<ldst_Observation>> observations_;
  std::optional<testing::Collector<ldst_TargetPosition>> positions_;
  std::optional<StatusBoard> board_;
  ldst_Observation template_{};
  std::vector<std::int64_t> publish_ns_, receive_ns_;
  std::uint64_t published_ = 0, write_errors_ = 0;
  std::atomic<std::uint64_t> received_{0};  ///< written by the receiver thread
};

/// The two services as child processes, with the gateway's gRPC channel.
struct Services {
  testing::TempDir dir;
  std::optional<ChildProcess> positioning, gateway;
  std::shared_ptr<grpc::Channel> channel;

  Status Start(int domain, const Flags& f) {
    testing::WriteFile(dir.File("gateway.json"),
                       fmt::format(R"({{"store": {{"queue_max_rows": {}}}, )"
                                   R"("streams": {{"queue_depth": {}}}}})",
                                   f.store_queue_max_rows, f.stream_queue_depth));
    testing::WriteFile(dir.File("positioning.json"), R"({"status_period_ms": 200})");
    const std::vector<std::string> common = {"--domain", std::to_string(domain), "--log-level",
                                             "warn"};
    std::vector<std::string> g = {"--config", dir.File("gateway.json"), "--listen", "127.0.0.1:0",
                                  "--db",     dir.File("gateway.db")};
    g.insert(g.end(), common.begin(), common.end());
    gateway.emplace(test_paths::kGateway, g, dir.File("gateway.log"));
    std::vector<std::string> p = {"--config", dir.File("positioning.json")};
    p.insert(p.end(), common.begin(), common.end());
    positioning.emplace(test_paths::kPositioning, p, dir.File("positioning.log"));
    if (!gateway->started() || !positioning->started())
      return {StatusCode::kUnavailable, "cannot start the services"};
    if (!gateway->WaitForLog("listening on 127.0.0.1:"))
      return {StatusCode::kUnavailable, "gateway did not listen:\n" + gateway->Stderr()};
    const std::string log = gateway->Stderr();
    const std::size_t at = log.find("listening on 127.0.0.1:") + 23;
    channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(std::stoi(log.substr(at))),
                                  grpc::InsecureChannelCredentials());
    return Status::Ok();
  }
  void Stop() {
    if (positioning) (void)positioning->Stop();
    if (gateway) (void)gateway->Stop(SIGTERM, 10000ms);
  }
};

/// Runs a QueryTargetPositions (first page of 100) every `period`; counts failures.
class Querier {
 public:
  Querier(std::shared_ptr<grpc::Channel> channel, std::chrono::milliseconds period)
      : stub_(v1::TrackerApi::NewStub(channel)) {
    thread_ = std::thread([this, period] {
      while (!stop_.load()) {
        v1::QueryTargetPositionsRequest q;
        q.set_tracker("trackers/" + kTracker);
        q.set_page_size(100);
        v1::QueryTargetPositionsResponse r;
        grpc::ClientContext c;
        c.set_deadline(std::chrono::system_clock::now() + 10s);
        const grpc::Status status = stub_->QueryTargetPositions(&c, q, &r);
        // NOT_FOUND: the tracker has not been seen yet (a query before the first position).
        (status.ok() || status.error_code() == grpc::StatusCode::NOT_FOUND ? ok_ : failed_)
            .fetch_add(1);
        for (auto waited = 0ms; waited < period && !stop_.load(); waited += 50ms)
          std::this_thread::sleep_for(50ms);
      }
    });
  }
  ~Querier() {
    stop_ = true;
    thread_.join();
  }
  std::uint64_t ok() const { return ok_.load(); }
  std::uint64_t failed() const { return failed_.load(); }

 private:
  std::unique_ptr<v1::TrackerApi::Stub> stub_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> ok_{0}, failed_{0};
  std::thread thread_;
};

/// Samples VmRSS and fds of the services every `period` on its own thread; keeps the peak.
class ProcSampler {
 public:
  ProcSampler(pid_t positioning, pid_t gateway, std::chrono::milliseconds period)
      : pids_{positioning, gateway} {
    thread_ = std::thread([this, period] {
      while (!stop_.load()) {
        Sample();
        std::this_thread::sleep_for(period);
      }
    });
  }
  ~ProcSampler() {
    stop_ = true;
    thread_.join();
  }
  /// Now, and the peak VmRSS since the last ResetPeak, per service (0 positioning, 1 gateway).
  ProcStatus Now(int i) const { return ReadProcStatus(pids_[i]); }
  long Peak(int i) const { return peak_[i].load(); }
  void ResetPeak() {
    for (int i = 0; i < 2; ++i) peak_[i] = ReadProcStatus(pids_[i]).rss_kb;
  }

 private:
  void Sample() {
    for (int i = 0; i < 2; ++i) {
      const long rss = ReadProcStatus(pids_[i]).rss_kb;
      long seen = peak_[i].load();
      while (rss > seen && !peak_[i].compare_exchange_weak(seen, rss)) {
      }
    }
  }
  pid_t pids_[2];
  std::atomic<long> peak_[2] = {0, 0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// Every queue's drops, from the counters of the services, the stream and this process, and
/// whether each published observation is accounted for.
struct Accounts {
  std::uint64_t published = 0, write_errors = 0, obs_in = 0, obs_gaps = 0, positions_out = 0;
  std::uint64_t bench_received = 0, gw_received = 0, gw_stored = 0, gw_duplicate = 0;
  std::uint64_t gw_store_dropped = 0, gw_store_failed = 0, gw_gap_records = 0, gw_rejected = 0;
  std::uint64_t stream_received = 0, stream_dropped = 0, stream_dropped_counter = 0;

  /// Prints the table; returns the number of identities that do not hold (silent drops).
  int Report() const {
    int silent = 0;
    auto line = [&](const char* queue, const char* limit, std::uint64_t drops, const char* by,
                    bool holds) {
      std::printf("  %-44s %-26s drops %8" PRIu64 "  counted by %s%s\n", queue, limit, drops, by,
                  holds ? "" : "   <-- NOT ACCOUNTED");
      if (!holds) ++silent;
    };
    std::printf("queues (published %" PRIu64 " observations):\n", published);
    line("bench Observation writer (the ingest writer)", "replay window/tracker, 100 ms",
         write_errors, "write errors (and positioning's sequence_gaps)", true);
    line("positioning Observation reader history", "keep last 1000/tracker", obs_gaps,
         "positioning sequence_gaps", published == obs_in + obs_gaps);
    line("bench TargetPosition reader history", "keep last 1000/tracker",
         positions_out - std::min(positions_out, bench_received), "bench (sequence per sample)",
         bench_received <= positions_out);
    const std::uint64_t gw_missing = positions_out - std::min(positions_out, gw_received);
    line("gateway TargetPosition reader history", "replay window/tracker", gw_missing,
         "gateway position_gaps records", gw_missing == 0 || gw_gap_records > 0);
    line(
        "gateway store queue", "store.queue_max_rows", gw_store_dropped, "positions_store_dropped",
        gw_received == gw_rejected + gw_stored + gw_duplicate + gw_store_dropped + gw_store_failed);
    line("gateway stream queue (this client)", "streams.queue_depth", stream_dropped,
         "stream_positions_dropped (and the trailer ldst-dropped-positions)",
         stream_received + stream_dropped == gw_received - gw_rejected);
    return silent;
  }
};

/// Waits (at most 10 s) until the stream client has read nothing new for 1 s: what the gateway
/// still had queued for it is then delivered, so received + dropped is the whole count.
void DrainStream(const StreamClient& stream) {
  std::uint64_t last = stream.received();
  auto changed = Clock::now();
  const auto deadline = Clock::now() + 10s;
  while (Clock::now() < deadline && Clock::now() - changed < 1s) {
    std::this_thread::sleep_for(50ms);
    if (stream.received() != last) {
      last = stream.received();
      changed = Clock::now();
    }
  }
}

Accounts Collect(Pipeline& pipe, const StreamClient& stream) {
  StatusBoard& b = pipe.board();
  std::this_thread::sleep_for(2500ms);  // two status periods of each service
  Accounts a;
  a.published = pipe.published();
  a.write_errors = pipe.write_errors();
  a.bench_received = pipe.received();
  a.obs_in = b.Get("positioning", "observations_in");
  a.obs_gaps = b.Get("positioning", "sequence_gaps");
  a.positions_out = b.Get("positioning", "positions_out");
  a.gw_received = b.Get("gateway", "positions_received");
  a.gw_stored = b.Get("gateway", "positions_stored");
  a.gw_duplicate = b.Get("gateway", "positions_duplicate");
  a.gw_store_dropped = b.Get("gateway", "positions_store_dropped");
  a.gw_store_failed = b.Get("gateway", "positions_store_failed");
  a.gw_gap_records = b.Get("gateway", "position_gaps");
  a.gw_rejected = b.Get("gateway", "positions_rejected");
  a.stream_dropped_counter = b.Get("gateway", "stream_positions_dropped");
  a.stream_received = stream.received();
  // One client: the gateway's counter is its drops (the trailer does not reach a client that
  // cancels, as this one does at the end).
  a.stream_dropped = a.stream_dropped_counter;
  return a;
}

/// Publishes at `rate_hz(t)` (t = seconds since start) until `seconds`, one sample at a time at
/// its due time; calls `each_second(t)` once per second.
void Publish(Pipeline& pipe, double seconds, const std::function<double(double)>& rate_hz,
             const std::function<void(double)>& each_second = {}) {
  const auto start = Clock::now();
  double due_s = 0.0;
  double next_tick_s = 1.0;
  while (due_s < seconds) {
    std::this_thread::sleep_until(start +
                                  std::chrono::nanoseconds(static_cast<std::int64_t>(due_s * 1e9)));
    pipe.PublishOne();
    due_s += 1.0 / rate_hz(due_s);
    if (each_second && due_s >= next_tick_s) {
      each_second(next_tick_s);
      next_tick_s += 1.0;
    }
  }
}

/// p99 latency (us) per 100 ms bin of publish time over [from, to) (steady ns), and lost counts.
struct Bin {
  double start_s = 0, p99_us = NAN;
  std::size_t received = 0;
};
std::vector<Bin> Bins(const Pipeline& pipe, std::int64_t from_ns, std::int64_t to_ns,
                      std::int64_t origin_ns) {
  std::vector<Bin> bins;
  for (std::int64_t t = from_ns; t < to_ns; t += 100'000'000) {
    Bin b;
    b.start_s = static_cast<double>(t - origin_ns) * 1e-9;
    std::vector<double> l = pipe.Latencies(t, std::min(to_ns, t + 100'000'000));
    b.received = l.size();
    b.p99_us = Percentile(std::move(l), 0.99);
    bins.push_back(b);
  }
  return bins;
}

int RunBurst(const Flags& f, Pipeline& pipe, Services& services) {
  const double burst_hz = f.base_hz * f.factor;
  const double total_s = f.before_s + f.burst_s + f.after_s;
  pipe.Reserve(
      static_cast<std::size_t>(f.base_hz * (f.before_s + f.after_s) + burst_hz * f.burst_s) + 16);
  StreamClient stream(services.channel);
  testing::WaitUntil([&] { return stream.open(); }, 10s, 10ms);
  Querier querier(services.channel,
                  std::chrono::milliseconds(static_cast<long>(f.query_period_s * 1000)));
  ProcSampler sampler(services.positioning->pid(), services.gateway->pid(), 100ms);
  std::atomic<bool> stop{false};
  std::thread receiver([&] {
    while (!stop.load()) {
      pipe.Receive();
      std::this_thread::sleep_for(100us);
    }
  });
  ProcStatus before[2], after[2];
  long peak[2] = {0, 0};
  const std::int64_t origin = SteadyNs();
  std::int64_t burst_start = 0, burst_end = 0;
  Publish(pipe, total_s, [&](double t) {
    if (t >= f.before_s && burst_start == 0) {
      burst_start = SteadyNs();
      for (int i = 0; i < 2; ++i) before[i] = sampler.Now(i);
      sampler.ResetPeak();
    }
    if (t >= f.before_s + f.burst_s && burst_end == 0) burst_end = SteadyNs();
    return t >= f.before_s && t < f.before_s + f.burst_s ? burst_hz : f.base_hz;
  });
  const std::int64_t end = SteadyNs();
  for (int i = 0; i < 2; ++i) {
    after[i] = sampler.Now(i);
    peak[i] = sampler.Peak(i);
  }
  std::this_thread::sleep_for(2s);  // drain
  stop = true;
  receiver.join();
  DrainStream(stream);
  const Accounts accounts = Collect(pipe, stream);
  stream.Stop();

  const std::vector<double> base = pipe.Latencies(origin + 1'000'000'000, burst_start);
  const std::vector<double> during = pipe.Latencies(burst_start, burst_end);
  const double base_p99 = Percentile(base, 0.99);
  const double normal_us = 2 * base_p99 + 1000;
  const std::vector<Bin> bins = Bins(pipe, burst_end, end, burst_end);
  double recovered_s = NAN;
  for (std::size_t i = bins.size(); i-- > 0;) {
    const bool normal = bins[i].received > 0 && bins[i].p99_us <= normal_us;
    if (!normal) break;
    recovered_s = bins[i].start_s;
  }
  std::printf(
      "\n==== burst: %.0f Hz for %.1f s, then %.0f Hz for %.1f s, then %.0f Hz for %.1f s (one "
      "tracker) ====\n",
      f.base_hz, f.before_s, burst_hz, f.burst_s, f.base_hz, f.after_s);
  std::printf(
      "latency publish -> TargetPosition receipt: before p50 %.0f us p99 %.0f us; during p50 %.0f "
      "us p99 %.0f us max %.0f us\n",
      Percentile(base, 0.5), base_p99, Percentile(during, 0.5), Percentile(during, 0.99),
      Percentile(during, 1.0));
  if (std::isnan(recovered_s)) {
    std::printf(
        "latency back to normal (p99 per 100 ms <= %.0f us): NOT within %.1f s after the burst\n",
        normal_us, f.after_s);
  } else {
    std::printf(
        "latency back to normal (p99 per 100 ms <= %.0f us) %.1f s after the burst ended, and "
        "stayed\n",
        normal_us, recovered_s);
  }
  const char* names[2] = {"ldst-positioning", "ldst-gateway"};
  for (int i = 0; i < 2; ++i) {
    std::printf("VmRSS %-17s before %7ld kB  peak %7ld kB  after %7ld kB  (fds %ld -> %ld)\n",
                names[i], before[i].rss_kb, peak[i], after[i].rss_kb, before[i].fds, after[i].fds);
  }
  std::printf("queries during the run: %" PRIu64 " ok, %" PRIu64
              " failed; stream client received %" PRIu64 "\n",
              querier.ok(), querier.failed(), accounts.stream_received);
  const int silent = accounts.Report();
  std::printf("silent drops: %s\n", silent == 0 ? "none (every drop counted)" : "YES");
  std::fflush(stdout);
  return silent == 0 && querier.failed() == 0 ? kExitOk : kExitFailed;
}

int RunSoak(const Flags& f, Pipeline& pipe, Services& services) {
  const double total_s = f.minutes * 60.0;
  pipe.Reserve(static_cast<std::size_t>(f.base_hz * total_s) + 16);
  StreamClient stream(services.channel);
  testing::WaitUntil([&] { return stream.open(); }, 10s, 10ms);
  Querier querier(services.channel,
                  std::chrono::milliseconds(static_cast<long>(f.query_period_s * 1000)));
  std::atomic<bool> stop{false};
  std::thread receiver([&] {
    while (!stop.load()) {
      pipe.Receive();
      std::this_thread::sleep_for(200us);
    }
  });
  const pid_t pids[2] = {services.positioning->pid(), services.gateway->pid()};
  std::vector<std::pair<ProcStatus, ProcStatus>> samples;
  auto sample = [&](double t) {
    samples.push_back({ReadProcStatus(pids[0]), ReadProcStatus(pids[1])});
    const auto& [p, g] = samples.back();
    std::printf(
        "soak t=%6.0f s  positioning VmRSS %7ld kB fds %4ld | gateway VmRSS %7ld kB fds %4ld | "
        "published %" PRIu64 " received %" PRIu64 " stream %" PRIu64 " queries %" PRIu64 "\n",
        t, p.rss_kb, p.fds, g.rss_kb, g.fds, pipe.published(), pipe.received(), stream.received(),
        querier.ok());
    std::fflush(stdout);
  };
  sample(0);
  Publish(
      pipe, total_s, [&](double) { return f.base_hz; },
      [&](double t) {
        if (std::fmod(t, f.sample_s) < 0.5) sample(t);
      });
  std::this_thread::sleep_for(2s);
  stop = true;
  receiver.join();
  DrainStream(stream);
  const Accounts accounts = Collect(pipe, stream);
  stream.Stop();
  std::printf("\n==== soak: %.0f Hz for %.1f min, a stream client, a query every %.0f s ====\n",
              f.base_hz, f.minutes, f.query_period_s);
  // Growth from the first sample after warm-up (the second) to the last.
  const auto& first = samples.size() > 2 ? samples[1] : samples.front();
  const auto& last = samples.back();
  const double hours =
      std::max(1e-9, (f.minutes - (samples.size() > 2 ? f.sample_s / 60 : 0)) / 60);
  std::printf("growth positioning: VmRSS %+ld kB (%+.0f kB/h), fds %+ld\n",
              last.first.rss_kb - first.first.rss_kb,
              static_cast<double>(last.first.rss_kb - first.first.rss_kb) / hours,
              last.first.fds - first.first.fds);
  std::printf(
      "growth gateway:     VmRSS %+ld kB (%+.0f kB/h), fds %+ld  (the SQLite store grows with the "
      "rows kept)\n",
      last.second.rss_kb - first.second.rss_kb,
      static_cast<double>(last.second.rss_kb - first.second.rss_kb) / hours,
      last.second.fds - first.second.fds);
  std::printf("queries: %" PRIu64 " ok, %" PRIu64 " failed\n", querier.ok(), querier.failed());
  const int silent = accounts.Report();
  std::printf("silent drops: %s\n", silent == 0 ? "none (every drop counted)" : "YES");
  std::fflush(stdout);
  return silent == 0 && querier.failed() == 0 ? kExitOk : kExitFailed;
}

void AddFlags(CLI::App& app, Flags* f) {
  app.add_option("mode", f->mode, "burst | soak")
      ->required()
      ->check(CLI::IsMember({"burst", "soak"}));
  app.add_option("--base-hz", f->base_hz, "normal rate, observations/s (one tracker)")
      ->check(CLI::Range(1.0, 20000.0));
  app.add_option("--factor", f->factor, "burst: rate multiple")->check(CLI::Range(1.0, 100.0));
  app.add_option("--burst-s", f->burst_s, "burst: length, s")->check(CLI::Range(0.1, 600.0));
  app.add_option("--before-s", f->before_s, "burst: base rate before, s (>= 2)")
      ->check(CLI::Range(2.0, 600.0));
  app.add_option("--after-s", f->after_s, "burst: base rate after, s")
      ->check(CLI::Range(1.0, 600.0));
  app.add_option("--minutes", f->minutes, "soak: length, minutes")->check(CLI::Range(0.5, 1440.0));
  app.add_option("--sample-s", f->sample_s, "soak: VmRSS/fd sampling period, s")
      ->check(CLI::Range(1.0, 3600.0));
  app.add_option("--query-period-s", f->query_period_s, "a position query every this many s")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--store-queue-max-rows", f->store_queue_max_rows, "gateway store.queue_max_rows");
  app.add_option("--stream-queue-depth", f->stream_queue_depth, "gateway streams.queue_depth");
  app.add_option("--domain", f->domain, "DDS domain id (0 = a random free one)");
}

int Main(int argc, char** argv) {
  CLI::App app("Load through ldst-positioning and ldst-gateway: a burst, or a soak.", "load_bench");
  cli::Configure(app);
  Flags f;
  AddFlags(app, &f);
  if (std::optional<int> code = cli::ParseMain(app, argc, argv)) return *code;
  ::prctl(PR_SET_TIMERSLACK, 1UL);
  const int domain = f.domain > 0 ? static_cast<int>(f.domain) : testing::RandomDomain();
  std::printf("load_bench %s: domain %d, CYCLONEDDS_URI=%s, %u cores\n", f.mode.c_str(), domain,
              std::getenv("CYCLONEDDS_URI"), std::thread::hardware_concurrency());
  Services services;
  Pipeline pipe;
  Status s = services.Start(domain, f);
  if (s.ok()) s = pipe.Open(domain);
  if (s.ok()) s = pipe.WaitForServices();
  if (!s.ok()) {
    std::cerr << "load_bench: " << s.ToString() << "\n";
    return kExitFailed;
  }
  std::this_thread::sleep_for(500ms);
  const int code = f.mode == "burst" ? RunBurst(f, pipe, services) : RunSoak(f, pipe, services);
  services.Stop();
  return code;
}

}  // namespace
}  // namespace ldst::bench

int main(int argc, char** argv) { return ldst::bench::Main(argc, argv); }
