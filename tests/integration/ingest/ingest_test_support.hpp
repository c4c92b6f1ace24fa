#pragma once
// Support for the ingest integration tests: a per-test DDS domain, readers that collect samples,
// and the latest ProcessStatus counters (the child process and the temp dir: tests/support).
// Every wait is bounded; every child is killed and reaped on the way out.

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "bus/bus.hpp"
#include "bus_test_env.hpp"
#include "child_process.hpp"
#include "temp_dir.hpp"
#include "test_domain.hpp"

namespace ldst::ingest::testing {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

/// This test process's DDS domain, claimed once (test_domain.hpp), so concurrent tests (ctest -j)
/// never share one.
inline int TestDomain() {
  static const int domain = bus::testing::ClaimTestDomain();
  return domain;
}

using ldst::testing::ChildProcess;
using ldst::testing::TempDir;

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The number after `"key":` in a JSON log line.
inline std::optional<long> JsonInt(const std::string& line, const std::string& key) {
  const std::string pattern = "\"" + key + "\":";
  const std::size_t at = line.find(pattern);
  if (at == std::string::npos) return std::nullopt;
  return std::strtol(line.c_str() + at + pattern.size(), nullptr, 10);
}

/// Waits until the ingest logged "readers_matched" with at least one reader for each of `keys`
/// ("pose_readers", "range_readers", "observation_readers"): from then on its writers know the
/// test's readers, so nothing sent to the ingest is published before they would get it.
inline bool WaitForIngestReaders(ChildProcess& ingest, const std::vector<std::string>& keys,
                                 std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    std::istringstream lines(ingest.Stderr());
    for (std::string line; std::getline(lines, line);) {
      if (line.find("\"readers_matched\"") == std::string::npos) continue;
      bool all = true;
      for (const std::string& key : keys) all = all && JsonInt(line, key).value_or(0) >= 1;
      if (all) return true;
    }
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(10ms);
  }
}

/// One reader of T on the test's participant, collecting everything it takes.
template <typename T>
class Collector {
 public:
  Collector(const bus::Participant& participant)
      : topic_(bus::Topic<T>::Create(participant)),
        reader_(topic_.ok() ? bus::Reader<T>::Create(participant, *topic_)
                            : Result<bus::Reader<T>>(topic_.status())) {
    EXPECT_TRUE(reader_.ok()) << reader_.status().message();
  }
  /// Takes what arrived.
  std::vector<bus::SampleOf<T>>& Poll() {
    if (reader_.ok()) {
      for (;;) {
        auto taken = reader_->Take();
        if (!taken.ok() || taken->empty()) break;
        for (auto& s : *taken) samples_.push_back(std::move(s));
      }
    }
    return samples_;
  }
  std::vector<bus::SampleOf<T>>& samples() { return samples_; }
  bool WaitForWriter(std::chrono::milliseconds timeout) {
    return reader_.ok() && reader_->WaitForWriters(1, timeout).ok();
  }

 private:
  Result<bus::Topic<T>> topic_;
  Result<bus::Reader<T>> reader_;
  std::vector<bus::SampleOf<T>> samples_;
};

/// The latest ProcessStatus of one process_id, as counters by name.
class StatusWatch {
 public:
  StatusWatch(const bus::Participant& participant, std::string process_id)
      : collector_(participant), process_id_(std::move(process_id)) {}
  /// Takes new reports; returns the counters of the newest one of our process.
  const std::map<std::string, std::uint64_t>& Poll() {
    for (auto& s : collector_.Poll()) {
      if (bus::FromFixed(s.process_id) != process_id_) continue;
      counters_.clear();
      for (const ldst_Counter& c : bus::ViewSequence(s.counters)) {
        counters_[bus::FromFixed(c.name)] = c.value;
      }
      state_ = s.state;
      tracker_id_ = bus::FromFixed(s.tracker_id);
      ++reports_;
    }
    collector_.samples().clear();
    return counters_;
  }
  std::uint64_t Counter(const std::string& name) {
    Poll();
    auto it = counters_.find(name);
    return it == counters_.end() ? 0 : it->second;
  }
  /// Waits until counter `name` reaches at least `value`.
  bool WaitFor(const std::string& name, std::uint64_t value, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Counter(name) < value) {
      if (Clock::now() >= deadline) return false;
      std::this_thread::sleep_for(20ms);
    }
    return true;
  }
  int state() const { return state_; }
  int reports() const { return reports_; }
  const std::string& tracker_id() const { return tracker_id_; }

 private:
  Collector<ldst_ProcessStatus> collector_;
  std::string process_id_;
  std::map<std::string, std::uint64_t> counters_;
  int state_ = -1;
  int reports_ = 0;
  std::string tracker_id_;
};

/// Polls `collectors` (anything with Poll()) until `done()` or the timeout.
template <typename Done, typename... Collectors>
bool PollUntil(std::chrono::milliseconds timeout, Done done, Collectors&... collectors) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    (collectors.Poll(), ...);
    if (done()) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(5ms);
  }
}

/// The samples of one tracker (anything with an Id tracker_id), in the order taken.
template <typename Sample>
std::vector<Sample> OfTracker(const std::vector<Sample>& all, const std::string& tracker) {
  std::vector<Sample> out;
  for (const Sample& s : all) {
    if (bus::FromFixed(s.tracker_id) == tracker) out.push_back(s);
  }
  return out;
}

/// "--domain <the test domain>" followed by `extra`.
inline std::vector<std::string> IngestArgs(std::vector<std::string> extra) {
  std::vector<std::string> args = {"--domain", std::to_string(TestDomain())};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

inline std::string ProcessId(const std::string& test) {
  return "it-" + test + "-" + std::to_string(::getpid());
}

}  // namespace ldst::ingest::testing
