// bus_bench: observations per second and latency through the real ldst-positioning process on
// loopback DDS, printed beside ddsperf's raw figures on the same machine in the same run, so the
// service's overhead reads as a ratio. Not a timed test: it prints its figures (and whether the
// aims were met) and exits 0 unless something could not run at all.
//
//   this process (the "ingest")         ldst-positioning           this process (subscriber)
//   Observation writer  --- DDS --->   take batch, locate, write  --- DDS --->  TargetPosition
//   reader
//
// Stamps the harness controls: every Observation's publish time (steady clock) is recorded by
// (tracker, sequence); the TargetPosition carries observation_sequence, and its receipt time on
// the same clock gives publish-to-receipt latency. Loss = published sequences never received;
// where each was lost is counted hop by hop from the service's ProcessStatus counters (deltas
// over the phase): publisher (dds_write failed here), DDS (the service reader's SAMPLE_LOST /
// SAMPLE_REJECTED: observations_lost_in_dds, observations_rejected_by_reader), service queue
// (written, not lost in DDS, never taken: observations_in fell short, i.e. the reader's keep-last
// history overwrote them while the service was behind), service logic (taken, no position:
// observations_in - positions_out) and after the service (positions_out - received here).
//
// After the summary every figure is printed once more as one line, for tables and the CI ratio
// stage: "figure NAME VALUE UNIT", and where a peer from the same run exists "; peer NAME VALUE
// UNIT; ratio R" (R = VALUE / peer): the pipeline rates against ddsperf's raw one-hop rate, the
// service CPU per observation against the positioning kernel with covariance (timed in this
// process after the phases, as core_bench BM_LocateTargetWithCovariance), the latencies against
// ddsperf's round trip at the same rate.
//
//   bus_bench [--duration-s 30] [--throughput-rates 100000] [--trackers 10] [--rates 1000,10000]
//             [--latency-s 10] [--ddsperf-s 10] [--domain N] [--service-prefix "valgrind ..."]
//
// The harness writer uses Cyclone write batching (samples due together go out packed, flushed
// before every sleep), as ldst-positioning does per taken batch.
//
// Phases: (1) throughput: each of --throughput-rates observations/s spread over --trackers
// trackers for --duration-s; (2) latency at each of --rates (one tracker) for --latency-s; (3)
// ddsperf pub/sub (200-byte samples, as fast as it goes) and ping/pong at 1 kHz and 10 kHz,
// --ddsperf-s each.

#include <time.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <sys/prctl.h>

#include "base/exit_codes.hpp"
#include "cli/command_line.hpp"
#include "messages/messages.hpp"
#include "model/parameters.hpp"
#include "model/positioning.hpp"
#include "service_harness.hpp"
#include "sim/simulator.hpp"
#include "test_paths.hpp"

namespace ldst::bench {
namespace {

using testing::ChildProcess;
using testing::Clock;
using namespace std::chrono_literals;

/// Rates up to this are paced sample by sample; above it, per 1 ms tick.
constexpr double kPerSamplePacingHz = 20000;

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

double Percentile(std::vector<double>& values, double p) {
  if (values.empty()) return NAN;
  const std::size_t k =
      std::min(values.size() - 1, static_cast<std::size_t>(p * static_cast<double>(values.size())));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

struct PhaseResult {
  std::string name;
  double target_rate_hz = 0;
  double seconds = 0;
  int trackers = 0;
  std::uint64_t published = 0, write_errors = 0, received = 0, duplicates = 0, missing = 0;
  std::uint64_t service_gaps = 0;  ///< sequence gaps the service saw (lost before positioning)
  double published_rate = 0, received_rate = 0;
  double p50_us = NAN, p99_us = NAN, max_us = NAN;
  double max_latency_at_s = NAN;  ///< publish time (from the phase start) of the slowest sample
  double first_missing_at_s = NAN, last_missing_at_s = NAN;  ///< publish times of lost samples
  // Where the missing ones were lost, hop by hop (each from counters, not from the gaps):
  std::uint64_t lost_publisher = 0;  ///< dds_write failed in this process (write_errors)
  std::uint64_t lost_dds = 0;        ///< the service's reader: SAMPLE_LOST + SAMPLE_REJECTED totals
  /// Written, not lost in DDS, never taken by the service: its reader's keep-last history
  /// overwrote them (the service fell behind by more than the depth).
  std::uint64_t lost_service_queue = 0;
  std::uint64_t lost_service_logic = 0;  ///< taken, no position out (rejected, write failed)
  std::uint64_t lost_after_service = 0;  ///< positions out, not received here (hop 2)
  std::uint64_t service_in = 0, service_out = 0;  ///< observations_in / positions_out
  double service_cpu_us_per_obs = NAN;  ///< ldst-positioning user+system CPU per observation
  double service_obs_per_take = NAN;    ///< observations per non-empty take of the service
  double harness_cpu_us_per_obs = NAN;  ///< this process (publish + receive) CPU per observation
};

/// User + system CPU seconds of a process so far (/proc/<pid>/stat), NaN if unreadable.
double CpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  if (close == std::string::npos) return NAN;
  std::stringstream fields(text.substr(close + 2));
  std::string field;
  double utime = NAN, stime = NAN;
  for (int i = 3; fields >> field; ++i) {  // field 3 is the state
    if (i == 14) utime = std::strtod(field.c_str(), nullptr);
    if (i == 15) {
      stime = std::strtod(field.c_str(), nullptr);
      break;
    }
  }
  return (utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

/// The harness's side of the bus: the Observation writer, the TargetPosition reader on its own
/// thread, the ProcessStatus reader.
class Harness {
 public:
  Status Open(int domain, bool write_batch) {
    auto participant = bus::Participant::Create(static_cast<dds_domainid_t>(domain));
    if (!participant.ok()) return participant.status();
    participant_.emplace(std::move(participant).value());
    // The "ingest" writer batches (Cyclone write batching, this writer only) and is flushed
    // whenever the publisher goes to sleep.
    if (write_batch) dds_write_set_batch(true);
    observations_.emplace(testing::MakeWriter<ldst_Observation>(*participant_));
    if (write_batch) dds_write_set_batch(false);
    positions_.emplace(*participant_);
    statuses_.emplace(*participant_);
    auto guard = bus::GuardCondition::Create(*participant_);
    if (!guard.ok()) return guard.status();
    stop_.emplace(std::move(guard).value());

    // Target sightings of the paper's scenario, cycled as the payload.
    auto scenario = sim::PaperScenario(12);
    auto run = sim::Simulate(*scenario, 1);
    if (!run.ok()) return run.status();
    for (const Observation& o : run->observations) {
      if (o.reference_id) continue;
      sightings_.push_back(o);
      ldst_Observation idl;
      if (Status s = msg::ObservationToIdl(o, 0, &idl, msg::NowNs()); !s.ok()) return s;
      templates_.push_back(idl);
    }
    return Status::Ok();
  }

  Status WaitForService() {
    if (Status s = observations_->writer.WaitForReaders(1, 20s); !s.ok()) return s;
    return positions_->reader().WaitForWriters(1, 20s);
  }

  /// Publishes rate_hz observations/s over `trackers` trackers for `seconds`, paced per 1 ms.
  PhaseResult Run(const std::string& name, double rate_hz, double seconds, int trackers,
                  int targets, pid_t service_pid) {
    PhaseResult r;
    const double cpu_before = CpuSeconds(service_pid);
    const double own_cpu_before = CpuSeconds(::getpid());
    r.name = name;
    r.target_rate_hz = rate_hz;
    r.trackers = trackers;
    const auto total = static_cast<std::uint64_t>(rate_hz * seconds);
    const std::uint64_t per_tracker = total / static_cast<std::uint64_t>(trackers) + 2;
    publish_ns_.assign(static_cast<std::size_t>(trackers),
                       std::vector<std::int64_t>(per_tracker + 1, 0));
    receive_ns_.assign(static_cast<std::size_t>(trackers),
                       std::vector<std::int64_t>(per_tracker + 1, 0));
    received_.store(0);
    duplicates_.store(0);
    prefix_ = "bench-" + name + "-";
    std::vector<std::string> ids;
    for (int t = 0; t < trackers; ++t) ids.push_back(prefix_ + std::to_string(t));
    std::vector<std::string> target_ids;
    for (int k = 0; k < targets; ++k) target_ids.push_back("T" + std::to_string(k));

    stop_->Reset();
    std::thread receiver([this] { Receive(); });
    const std::uint64_t gaps_before = ServiceCounter("sequence_gaps");
    const std::uint64_t takes_before = ServiceCounter("take_batches");
    const std::uint64_t in_before = ServiceCounter("observations_in");
    const std::uint64_t out_before = ServiceCounter("positions_out");
    const std::uint64_t dds_lost_before = ServiceCounter("observations_lost_in_dds") +
                                          ServiceCounter("observations_rejected_by_reader");
    std::vector<std::uint64_t> sequence(static_cast<std::size_t>(trackers), 0);
    const auto start = Clock::now();
    std::uint64_t n = 0;
    auto publish_one = [&] {
      const auto t = static_cast<std::size_t>(n % static_cast<std::uint64_t>(trackers));
      ldst_Observation o = templates_[n % templates_.size()];
      (void)bus::CopyToFixed(o.tracker_id, ids[t]);
      (void)bus::CopyToFixed(o.target_id, target_ids[(n / static_cast<std::uint64_t>(trackers)) %
                                                     static_cast<std::uint64_t>(targets)]);
      o.sequence = ++sequence[t];
      o.stamp_ns = msg::NowNs();
      publish_ns_[t][o.sequence] = SteadyNs();
      if (!observations_->writer.Write(o).ok()) ++r.write_errors;
      ++n;
    };
    const dds_entity_t writer = observations_->writer.handle();
    if (rate_hz <= kPerSamplePacingHz) {
      // One sample at a time, each at its due time (as a sensor would deliver them).
      const double period_ns = 1e9 / rate_hz;
      while (n < total) {
        std::this_thread::sleep_until(start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                                  period_ns * static_cast<double>(n))));
        publish_one();
        dds_write_flush(writer);
      }
    } else {
      // The samples due in each 1 ms tick, packed, then sleep to the next tick.
      for (std::uint64_t tick = 1; n < total; ++tick) {
        const auto due = static_cast<std::uint64_t>(std::min<double>(
            static_cast<double>(total), rate_hz * 1e-3 * static_cast<double>(tick)));
        while (n < due) publish_one();
        dds_write_flush(writer);
        std::this_thread::sleep_until(start + std::chrono::milliseconds(tick));
      }
    }
    const double publish_s = std::chrono::duration<double>(Clock::now() - start).count();
    r.published = n;
    // Drain: until everything arrived or nothing new for 1 s (at most 5 s).
    std::uint64_t last = received_.load();
    auto last_change = Clock::now();
    const auto drain_deadline = Clock::now() + 5s;
    while (received_.load() < n && Clock::now() < drain_deadline &&
           Clock::now() - last_change < 1s) {
      std::this_thread::sleep_for(10ms);
      if (received_.load() != last) {
        last = received_.load();
        last_change = Clock::now();
      }
    }
    (void)stop_->Trigger();
    receiver.join();
    std::this_thread::sleep_for(1200ms);  // one ProcessStatus period
    r.service_gaps = ServiceCounter("sequence_gaps") - gaps_before;
    r.service_in = ServiceCounter("observations_in") - in_before;
    r.service_out = ServiceCounter("positions_out") - out_before;
    r.lost_publisher = r.write_errors;
    r.lost_dds = ServiceCounter("observations_lost_in_dds") +
                 ServiceCounter("observations_rejected_by_reader") - dds_lost_before;
    const std::uint64_t written = n - r.write_errors;
    r.lost_service_queue =
        written > r.service_in + r.lost_dds ? written - r.service_in - r.lost_dds : 0;
    r.service_obs_per_take =
        static_cast<double>(n) / static_cast<double>(std::max<std::uint64_t>(
                                     1, ServiceCounter("take_batches") - takes_before));
    r.harness_cpu_us_per_obs = (CpuSeconds(::getpid()) - own_cpu_before) * 1e6 /
                               static_cast<double>(std::max<std::uint64_t>(1, n));
    r.service_cpu_us_per_obs = (CpuSeconds(service_pid) - cpu_before) * 1e6 /
                               static_cast<double>(std::max<std::uint64_t>(1, n));

    std::vector<double> latencies_us;
    latencies_us.reserve(n);
    std::int64_t first_pub = INT64_MAX, last_recv = 0;
    const std::int64_t start_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(start.time_since_epoch()).count();
    double max_latency_us = NAN;
    for (std::size_t t = 0; t < publish_ns_.size(); ++t) {
      for (std::uint64_t s = 1; s <= sequence[t]; ++s) {
        first_pub = std::min(first_pub, publish_ns_[t][s]);
        const double at_s = static_cast<double>(publish_ns_[t][s] - start_ns) * 1e-9;
        if (receive_ns_[t][s] == 0) {
          ++r.missing;
          if (!(at_s >= r.first_missing_at_s)) r.first_missing_at_s = at_s;
          if (!(at_s <= r.last_missing_at_s)) r.last_missing_at_s = at_s;
          continue;
        }
        last_recv = std::max(last_recv, receive_ns_[t][s]);
        const double latency_us = static_cast<double>(receive_ns_[t][s] - publish_ns_[t][s]) * 1e-3;
        if (!(latency_us <= max_latency_us)) {
          max_latency_us = latency_us;
          r.max_latency_at_s = at_s;
        }
        latencies_us.push_back(latency_us);
      }
    }
    r.received = latencies_us.size();
    r.lost_service_logic = r.service_in > r.service_out ? r.service_in - r.service_out : 0;
    r.lost_after_service = r.service_out > r.received ? r.service_out - r.received : 0;
    r.duplicates = duplicates_.load();
    r.seconds = publish_s;
    r.published_rate = static_cast<double>(n) / publish_s;
    if (last_recv > first_pub)
      r.received_rate =
          static_cast<double>(r.received) / (static_cast<double>(last_recv - first_pub) * 1e-9);
    r.p50_us = Percentile(latencies_us, 0.50);
    r.p99_us = Percentile(latencies_us, 0.99);
    r.max_us = max_latency_us;
    return r;
  }

  /// The peer of the service's CPU per observation, measured here in this run: CPU per call of
  /// the positioning kernel with covariance (LocateTarget with the uncalibrated prior, what
  /// ldst-positioning runs per sighting; core_bench BM_LocateTargetWithCovariance), over the
  /// same sightings the harness publishes, about `cpu_s` of this thread's CPU time.
  double KernelCpuUsPerCall(double cpu_s) const {
    const TargetLocator locator;
    const ParamMatrix covariance = UncalibratedCovariance(UncalibratedPrior{});
    LocateOptions options;
    options.calibration_covariance = &covariance;
    const auto thread_cpu_s = [] {
      timespec ts{};
      ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
    };
    const double start = thread_cpu_s();
    std::uint64_t calls = 0, failed = 0;
    double used = 0;
    while (used < cpu_s) {
      for (int k = 0; k < 1000; ++k, ++calls) {
        Result<TargetFix> fix =
            LocateTarget(sightings_[calls % sightings_.size()], locator, options);
        failed += fix.ok() ? 0 : 1;
      }
      used = thread_cpu_s() - start;
    }
    return failed == calls ? NAN : used * 1e6 / static_cast<double>(calls);
  }

  /// SAMPLE_LOST + SAMPLE_REJECTED of this process's TargetPosition reader so far.
  std::uint64_t PositionReaderLosses() {
    Result<bus::ReaderLosses> l = positions_->reader().Losses();
    return l.ok() ? l->lost + l->rejected : 0;
  }

  /// The newest value of a counter of the positioning service's ProcessStatus.
  std::uint64_t ServiceCounter(const std::string& name) {
    for (;;) {
      auto taken = statuses_->reader().Take(64);
      if (!taken.ok() || taken->empty()) break;
      for (auto& s : *taken)
        if (bus::ViewFixed(s.process_kind) == "positioning") last_status_ = std::move(s);
    }
    for (const ldst_Counter& c : bus::ViewSequence(last_status_.counters))
      if (bus::ViewFixed(c.name) == name) return c.value;
    return 0;
  }

 private:
  void Receive() {
    auto cond = bus::ReadCondition::Create(positions_->reader());
    auto ws = bus::WaitSet::Create(*participant_);
    if (!cond.ok() || !ws.ok()) return;
    (void)ws->Attach(*cond, 1);
    (void)ws->Attach(*stop_, 0);
    for (;;) {
      auto woke = ws->Wait(100ms);
      if (!woke.ok()) return;
      for (;;) {
        auto taken = positions_->reader().Take(4096);
        if (!taken.ok() || taken->empty()) break;
        const std::int64_t now = SteadyNs();
        for (const ldst_TargetPosition& p : *taken) {
          const std::string_view tracker = bus::ViewFixed(p.tracker_id);
          if (tracker.substr(0, prefix_.size()) != prefix_) continue;
          std::size_t t = 0;
          const std::string_view index = tracker.substr(prefix_.size());
          if (std::from_chars(index.data(), index.data() + index.size(), t).ec != std::errc())
            continue;
          if (t >= receive_ns_.size() || p.observation_sequence >= receive_ns_[t].size()) continue;
          std::int64_t& slot = receive_ns_[t][p.observation_sequence];
          if (slot != 0) {
            duplicates_.fetch_add(1);
            continue;
          }
          slot = now;
          received_.fetch_add(1);
        }
      }
      if (auto stop = stop_->IsTriggered(); !stop.ok() || *stop) return;
    }
  }

  std::optional<bus::Participant> participant_;
  std::optional<testing::Endpoint<ldst_Observation>> observations_;
  std::optional<testing::Collector<ldst_TargetPosition>> positions_;  // taken by Receive()
  std::optional<testing::Collector<ldst_ProcessStatus>> statuses_;
  std::optional<bus::GuardCondition> stop_;
  std::vector<ldst_Observation> templates_;
  std::vector<Observation> sightings_;  ///< templates_ as sightings (KernelCpuUsPerCall)
  std::vector<std::vector<std::int64_t>> publish_ns_, receive_ns_;
  std::atomic<std::uint64_t> received_{0}, duplicates_{0};
  std::string prefix_;
  bus::Owned<ldst_ProcessStatus> last_status_;
};

// ---- ddsperf --------------------------------------------------------------------------------

std::string FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = dir + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

/// Values following `key` on each line of `text` that contains `must` ("rate 458.28 kS/s").
std::vector<double> Numbers(const std::string& text, const std::string& must,
                            const std::string& key) {
  std::vector<double> out;
  std::stringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.find(must) == std::string::npos) continue;
    const auto at = line.find(key);
    if (at == std::string::npos) continue;
    out.push_back(std::strtod(line.c_str() + at + key.size(), nullptr));
  }
  return out;
}

double Median(std::vector<double> v) { return Percentile(v, 0.5); }

struct DdsperfFigures {
  bool ran = false;
  double throughput_ks = NAN;  ///< kSamples/s, median of the per-second rates (first dropped)
  std::vector<std::string> latency_lines;
  std::map<long, std::pair<double, double>> round_trip_us;  ///< rate -> (p50, p99)
};

DdsperfFigures RunDdsperf(const std::string& ddsperf, int domain, int seconds,
                          const std::vector<double>& rates, testing::TempDir& dir) {
  DdsperfFigures f;
  const std::string d = std::to_string(seconds), dom = std::to_string(domain);
  {
    ChildProcess sub(ddsperf, {"-D", d, "-i", dom, "sub"}, dir.File("ddsperf-sub.log"));
    ChildProcess pub(ddsperf, {"-D", d, "-i", dom, "pub", "size", "200"},
                     dir.File("ddsperf-pub.log"));
    sub.Wait(std::chrono::milliseconds(seconds * 1000 + 10000));
    pub.Wait(5s);
    std::vector<double> rates_ks = Numbers(sub.Stderr(), "size 200 total", " rate ");
    if (rates_ks.size() > 1) rates_ks.erase(rates_ks.begin());
    f.throughput_ks = Median(rates_ks);
    f.ran = !rates_ks.empty();
  }
  for (double rate : rates) {
    ChildProcess pong(ddsperf, {"-D", d, "-i", dom, "pong", "waitset"},
                      dir.File("ddsperf-pong.log"));
    ChildProcess ping(ddsperf,
                      {"-D", d, "-i", dom, "ping", std::to_string(static_cast<long>(rate)) + "Hz",
                       "size", "200", "waitset"},
                      dir.File("ddsperf-ping.log"));
    ping.Wait(std::chrono::milliseconds(seconds * 1000 + 10000));
    pong.Wait(5s);
    const std::string log = ping.Stderr();
    const double p50 = Median(Numbers(log, " 50% ", " 50% ")),
                 p99 = Median(Numbers(log, " 99% ", " 99% "));
    char line[256];
    std::snprintf(line, sizeof line,
                  "ddsperf ping/pong %6.0f Hz, 200 B, round trip: p50 %7.1f us  p99 %7.1f us  "
                  "(median of per-second figures)",
                  rate, p50, p99);
    f.latency_lines.push_back(line);
    f.round_trip_us[static_cast<long>(rate)] = {p50, p99};
  }
  return f;
}

std::vector<double> ParseRates(const std::string& text) {
  std::vector<double> out;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(v > 0)) return {};
    out.push_back(v);
  }
  return out;
}

void Print(const PhaseResult& r) {
  std::printf("%-12s %8.0f/s x %2d trk %5.1f s: published %9" PRIu64 " (%9.0f/s) received %9" PRIu64
              " (%9.0f/s) missing %" PRIu64 " dup %" PRIu64 " service-gaps %" PRIu64
              " | latency p50 %8.1f us p99 %8.1f us max %8.1f us | service CPU %.2f us/obs, %.1f "
              "obs/take | harness CPU %.2f us/obs | slowest sample published at %.2f s, lost ones "
              "at %.2f..%.2f s\n",
              r.name.c_str(), r.target_rate_hz, r.trackers, r.seconds, r.published,
              r.published_rate, r.received, r.received_rate, r.missing, r.duplicates,
              r.service_gaps, r.p50_us, r.p99_us, r.max_us, r.service_cpu_us_per_obs,
              r.service_obs_per_take, r.harness_cpu_us_per_obs, r.max_latency_at_s,
              r.first_missing_at_s, r.last_missing_at_s);
  if (r.missing > 0) {
    std::printf("%-12s lost where: publisher %" PRIu64 ", DDS (hop 1) %" PRIu64
                ", service queue %" PRIu64 ", service logic %" PRIu64
                ", after the service (hop 2) %" PRIu64 " (service took %" PRIu64
                ", positioned %" PRIu64 ")\n",
                r.name.c_str(), r.lost_publisher, r.lost_dds, r.lost_service_queue,
                r.lost_service_logic, r.lost_after_service, r.service_in, r.service_out);
  }
}

/// One figure per line for tables and the CI ratio stage: "figure NAME VALUE UNIT", and when a
/// peer from the same run exists "; peer NAME VALUE UNIT; ratio R" (R = value / peer value).
void Figure(const std::string& name, double value, const char* unit, const std::string& peer = "",
            double peer_value = NAN, const char* peer_unit = "") {
  std::printf("figure %s %.6g %s", name.c_str(), value, unit);
  if (!peer.empty()) {
    std::printf("; peer %s %.6g %s; ratio %.3f", peer.c_str(), peer_value, peer_unit,
                value / peer_value);
  }
  std::printf("\n");
}

// The command line's values, defaults as --help shows them.
struct BenchFlags {
  double duration_s = 30;
  std::string throughput_rates = "100000";
  long trackers = 10;
  double warmup_s = 1;
  std::string rates = "1000,10000";
  double latency_s = 10;
  long ddsperf_s = 10;
  long domain = 0;
  std::string positioning = test_paths::kPositioning;
  std::string positioning_config;
  std::string service_prefix;
  long write_batch = 1;
};

void AddFlags(CLI::App& app, BenchFlags* f) {
  app.add_option("--duration-s", f->duration_s, "throughput phase length, seconds");
  app.add_option("--throughput-rates", f->throughput_rates,
                 "throughput phases, observations/s each (e.g. 100000,60000; \"\" = none)");
  app.add_option("--trackers", f->trackers,
                 "trackers in the throughput phase (the rate is spread over them)");
  app.add_option("--warmup-s", f->warmup_s,
                 "before each throughput phase: the same load, not counted");
  app.add_option("--rates", f->rates, "latency phases: observations/s, one tracker each");
  app.add_option("--latency-s", f->latency_s, "length of each latency phase, seconds");
  app.add_option("--ddsperf-s", f->ddsperf_s,
                 "length of each ddsperf run, seconds (0 = skip ddsperf)");
  app.add_option("--domain", f->domain, "DDS domain id (0 = a random one in [1, 200])");
  app.add_option("--positioning", f->positioning, "ldst-positioning binary");
  app.add_option("--service-prefix", f->service_prefix,
                 "words run before the ldst-positioning command, e.g. \"valgrind --tool=callgrind "
                 "--callgrind-out-file=/tmp/cg.%p\" (its instruction counts per observation)");
  app.add_option("--positioning-config", f->positioning_config,
                 "config file passed to ldst-positioning (e.g. write_batch false)");
  app.add_option("--write-batch", f->write_batch,
                 "1 = the harness writer packs the samples due together (Cyclone write batching)");
}

// DDS Security comparison (tests/bench/bus_bench_secure.py): LDST_BENCH_CYCLONEDDS_URI, when
// set, replaces the loopback configuration bus_test_env.hpp points CYCLONEDDS_URI at, for this
// process and the processes it starts (e.g. loopback.xml plus deploy/cyclonedds/secure.xml).
void ApplyBenchConfiguration() {
  if (const char* uri = std::getenv("LDST_BENCH_CYCLONEDDS_URI"); uri != nullptr && *uri != 0) {
    ::setenv("CYCLONEDDS_URI", uri, 1);
  }
}

int Main(int argc, char** argv) {
  CLI::App app(
      "Observations/s and publish-to-receipt latency through ldst-positioning on loopback DDS,\n"
      "beside ddsperf's raw figures.",
      "bus_bench");
  cli::Configure(app);
  BenchFlags f;
  AddFlags(app, &f);
  if (std::optional<int> code = cli::ParseMain(app, argc, argv)) return *code;
  const std::vector<double> rates = ParseRates(f.rates);
  const std::vector<double> throughput_rates =
      f.throughput_rates.empty() ? std::vector<double>{} : ParseRates(f.throughput_rates);
  if (rates.empty() || (!f.throughput_rates.empty() && throughput_rates.empty()) ||
      f.duration_s <= 0 || f.trackers < 1) {
    std::cerr << "bus_bench: bad --rates, --throughput-rates, --duration-s or --trackers\n";
    return kExitUsage;
  }
  ::prctl(PR_SET_TIMERSLACK, 1UL);  // sleep_until to the microsecond, not +50 us
  ApplyBenchConfiguration();
  const int domain = f.domain > 0 ? static_cast<int>(f.domain) : testing::RandomDomain();
  testing::TempDir dir;
  std::printf("bus_bench: domain %d, CYCLONEDDS_URI=%s, %u cores\n", domain,
              std::getenv("CYCLONEDDS_URI"), std::thread::hardware_concurrency());
  std::vector<std::string> service_args = {"--domain", std::to_string(domain), "--log-level",
                                           "warn"};
  if (!f.positioning_config.empty()) {
    service_args.insert(service_args.end(), {"--config", f.positioning_config});
  }
  // --service-prefix: the service runs under that command (valgrind keeps the pid, so the CPU
  // per observation is still the service's, under the tool).
  std::string program = f.positioning;
  if (!f.service_prefix.empty()) {
    std::stringstream words(f.service_prefix);
    std::vector<std::string> prefix{std::istream_iterator<std::string>(words),
                                    std::istream_iterator<std::string>()};
    program =
        prefix.front().find('/') == std::string::npos ? FindOnPath(prefix.front()) : prefix.front();
    prefix.push_back(f.positioning);
    service_args.insert(service_args.begin(), prefix.begin() + 1, prefix.end());
  }
  ChildProcess positioning(program, service_args, dir.File("positioning.log"));
  if (!positioning.started()) {
    std::cerr << "bus_bench: " << positioning.spawn_error() << "\n";
    return kExitFailed;
  }
  Harness harness;
  if (Status s = harness.Open(domain, f.write_batch != 0); !s.ok()) {
    std::cerr << "bus_bench: " << s.ToString() << "\n";
    return kExitFailed;
  }
  if (Status s = harness.WaitForService(); !s.ok()) {
    std::cerr << "bus_bench: ldst-positioning did not match: " << s.ToString() << "\n"
              << positioning.Stderr();
    return kExitFailed;
  }
  std::this_thread::sleep_for(300ms);
  std::vector<PhaseResult> results;
  for (double rate : throughput_rates) {
    // Warm-up at the phase's rate on its trackers and targets, not counted: the first high-rate
    // burst after start-up costs a one-off stall of ~0.2 s (buffers and queues growing to their
    // working size in three processes), which is not the sustained rate.
    if (f.warmup_s > 0) {
      (void)harness.Run("throughput-" + std::to_string(static_cast<long>(rate)), rate, f.warmup_s,
                        static_cast<int>(f.trackers), 16, positioning.pid());
    }
    results.push_back(harness.Run("throughput-" + std::to_string(static_cast<long>(rate)), rate,
                                  f.duration_s, static_cast<int>(f.trackers), 16,
                                  positioning.pid()));
    Print(results.back());
  }
  for (double rate : rates) {
    results.push_back(harness.Run("latency-" + std::to_string(static_cast<long>(rate)), rate,
                                  f.latency_s, 1, 4, positioning.pid()));
    Print(results.back());
  }
  const int code = positioning.Stop();
  if (code != 0)
    std::cerr << "bus_bench: ldst-positioning exited " << code << "\n" << positioning.Stderr();

  DdsperfFigures raw;
  const std::string ddsperf = FindOnPath("ddsperf");
  if (f.ddsperf_s > 0 && !ddsperf.empty()) {
    raw = RunDdsperf(ddsperf, domain, static_cast<int>(f.ddsperf_s), rates, dir);
  }

  std::printf("\n==== summary ====\n");
  const PhaseResult* lossless = nullptr;  // the highest received rate without loss
  const PhaseResult* fastest = nullptr;   // the highest received rate
  for (const PhaseResult& t : results) {
    if (t.name.rfind("throughput", 0) != 0) continue;
    std::printf("throughput at %.0f obs/s (%d trackers, %.1f s): received %.0f obs/s, %" PRIu64
                " of %" PRIu64 " missing (%" PRIu64 " lost before the service)\n",
                t.target_rate_hz, t.trackers, t.seconds, t.received_rate, t.missing, t.published,
                t.lost_publisher + t.lost_dds + t.lost_service_queue);
    if (fastest == nullptr || t.received_rate > fastest->received_rate) fastest = &t;
    if (t.missing == 0 && (lossless == nullptr || t.received_rate > lossless->received_rate)) {
      lossless = &t;
    }
  }
  if (fastest != nullptr) {
    std::printf(
        "pipeline throughput: %.0f obs/s without loss%s; aim >= 100000/s without loss: %s\n",
        lossless ? lossless->received_rate : 0.0, lossless ? "" : " (no phase was lossless)",
        lossless && lossless->received_rate >= 0.99 * 100000 ? "met" : "NOT met");
  }
  if (raw.ran) {
    std::printf("ddsperf pub/sub raw throughput (one hop, 200 B): %.0f samples/s",
                raw.throughput_ks * 1e3);
    if (fastest != nullptr) {
      std::printf("; pipeline (two hops plus positioning) / raw = %.3f at %.0f obs/s received",
                  fastest->received_rate / (raw.throughput_ks * 1e3), fastest->received_rate);
    }
    std::printf("\n");
  } else {
    std::printf("ddsperf: %s\n",
                ddsperf.empty() ? "not found on PATH (cyclonedds-tools)" : "skipped or no figures");
  }
  for (const PhaseResult& r : results) {
    if (r.name.rfind("latency", 0) != 0) continue;
    std::printf(
        "latency at %6.0f Hz (publish -> position receipt, two hops): p50 %7.1f us  p99 %7.1f us  "
        "max %8.1f us  missing %" PRIu64,
        r.target_rate_hz, r.p50_us, r.p99_us, r.max_us, r.missing);
    // Aims (issue 22): p50 <= 100 us; p99 <= 1 ms at 10 kHz and above, <= 2 ms below.
    const double p99_aim_us = r.target_rate_hz >= 10000 ? 1000 : 2000;
    std::printf("  aim p50 <= 100 us, p99 <= %.0f ms: %s", p99_aim_us * 1e-3,
                r.p50_us <= 100 && r.p99_us <= p99_aim_us ? "met" : "NOT met");
    if (auto it = raw.round_trip_us.find(static_cast<long>(r.target_rate_hz));
        it != raw.round_trip_us.end()) {
      std::printf("  (x%.1f / x%.1f ddsperf's round trip)", r.p50_us / it->second.first,
                  r.p99_us / it->second.second);
    }
    std::printf("\n");
  }
  for (const std::string& line : raw.latency_lines) std::printf("%s\n", line.c_str());

  // Every figure on a line of its own, with its peer from this run where one exists.
  const double kernel_us = harness.KernelCpuUsPerCall(0.5);
  const double raw_rate = raw.ran ? raw.throughput_ks * 1e3 : NAN;
  std::printf("\n==== figures (figure NAME VALUE UNIT; peer NAME VALUE UNIT; ratio) ====\n");
  Figure("ddsperf_raw_one_hop_200B_reliable", raw_rate, "samples/s");
  Figure("kernel_with_covariance_cpu", kernel_us, "us/call");
  for (const PhaseResult& t : results) {
    if (t.name.rfind("throughput", 0) != 0) continue;
    const std::string n = fmt::format("throughput_{:.0f}x{}trk", t.target_rate_hz, t.trackers);
    Figure(n + "_received", t.received_rate, "obs/s", "ddsperf_raw", raw_rate, "samples/s");
    Figure(n + "_missing", static_cast<double>(t.missing), "obs");
    Figure(n + "_lost_publisher", static_cast<double>(t.lost_publisher), "obs");
    Figure(n + "_lost_dds", static_cast<double>(t.lost_dds), "obs");
    Figure(n + "_lost_service_queue", static_cast<double>(t.lost_service_queue), "obs");
    Figure(n + "_lost_service_logic", static_cast<double>(t.lost_service_logic), "obs");
    Figure(n + "_lost_after_service", static_cast<double>(t.lost_after_service), "obs");
    Figure(n + "_service_cpu", t.service_cpu_us_per_obs, "us/obs", "kernel_with_covariance",
           kernel_us, "us/call");
    Figure(n + "_p99", t.p99_us, "us");
  }
  Figure("pipeline_lossless", lossless ? lossless->received_rate : 0.0, "obs/s", "ddsperf_raw",
         raw_rate, "samples/s");
  for (const PhaseResult& r : results) {
    if (r.name.rfind("latency", 0) != 0) continue;
    const std::string n = fmt::format("latency_{:.0f}Hz", r.target_rate_hz);
    const auto it = raw.round_trip_us.find(static_cast<long>(r.target_rate_hz));
    const bool peer = it != raw.round_trip_us.end();
    Figure(n + "_p50", r.p50_us, "us", peer ? "ddsperf_round_trip_p50" : "",
           peer ? it->second.first : NAN, "us");
    Figure(n + "_p99", r.p99_us, "us", peer ? "ddsperf_round_trip_p99" : "",
           peer ? it->second.second : NAN, "us");
    Figure(n + "_missing", static_cast<double>(r.missing), "obs");
    Figure(n + "_service_cpu", r.service_cpu_us_per_obs, "us/obs", "kernel_with_covariance",
           kernel_us, "us/call");
  }
  std::fflush(stdout);
  std::uint64_t received = 0;
  for (const PhaseResult& r : results) received += r.received;
  return received > 0 ? kExitOk : kExitFailed;
}

}  // namespace
}  // namespace ldst::bench

int main(int argc, char** argv) { return ldst::bench::Main(argc, argv); }
