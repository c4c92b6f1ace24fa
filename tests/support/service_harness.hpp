#pragma once
// Test support shared by the positioning, calibration and bus end-to-end tests: real service
// processes on loopback DDS, each test on its own random domain id.
//
//   ChildProcess   child_process.hpp (the services' stdout and stderr in one log file)
//   TempDir        temp_dir.hpp
//   Collector<T>   a reader that keeps everything it took; WaitFor(pred, timeout) polls
//   Endpoint<T>    a topic and writer (MakeWriter)
//   WaitUntil      bounded polling (every wait in these tests is <= 20 s)
//
// CYCLONEDDS_URI: bus_test_env.hpp (included below) points it at the loopback-only
// configuration during static initialisation, before any participant exists; children inherit it.

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <sys/prctl.h>
#include <sys/wait.h>

#include "bus/bus.hpp"
#include "bus_test_env.hpp"
#include "child_process.hpp"
#include "temp_dir.hpp"
#include "test_domain.hpp"

namespace ldst::testing {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

/// The longest any single wait in these tests may take.
inline constexpr std::chrono::milliseconds kMaxWait{20000};

/// A DDS domain id no other process on this host holds, new per call (test_domain.hpp).
inline int RandomDomain() { return bus::testing::ClaimTestDomain(); }

/// Polls `done` every `step` until it is true or `timeout` passed; returns its last value.
inline bool WaitUntil(const std::function<bool()>& done,
                      std::chrono::milliseconds timeout = kMaxWait,
                      std::chrono::milliseconds step = 2ms) {
  const auto deadline = Clock::now() + std::min(timeout, kMaxWait);
  for (;;) {
    if (done()) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(step);
  }
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

/// A reader of the topic's default name and profile, with everything it received in arrival
/// order. Not movable (hold it in a std::optional).
template <bus::BusType T>
class Collector {
 public:
  using Sample = typename bus::Reader<T>::Sample;
  explicit Collector(const bus::Participant& participant)
      : topic_(Check(bus::Topic<T>::Create(participant))),
        reader_(Check(bus::Reader<T>::Create(participant, topic_))) {}
  /// With `replay`: the replay reader (common/bus/qos.hpp), which keeps the site's replay window
  /// per tracker, so a burst faster than Poll() is not overwritten in the reader's history (a
  /// live reader keeps kLiveDepth per tracker), and which also receives what the writer still
  /// holds from before it matched.
  Collector(const bus::Participant& participant, bool replay)
      : topic_(Check(bus::Topic<T>::Create(participant))),
        reader_(Check(replay ? bus::Reader<T>::CreateReplay(participant, topic_)
                             : bus::Reader<T>::Create(participant, topic_))) {}
  Collector(const Collector&) = delete;
  Collector& operator=(const Collector&) = delete;

  bus::Reader<T>& reader() { return reader_; }

  /// Takes what is available now; returns how many were new.
  std::size_t Poll() {
    std::size_t added = 0;
    for (;;) {
      auto taken = reader_.Take(1024);
      if (!taken.ok() || taken->empty()) return added;
      added += taken->size();
      for (auto& s : *taken) samples_.push_back(std::move(s));
    }
  }
  /// Polls until `done(samples())` holds or `timeout` passed.
  bool WaitFor(const std::function<bool(const std::vector<Sample>&)>& done,
               std::chrono::milliseconds timeout = kMaxWait) {
    return WaitUntil(
        [&] {
          Poll();
          return done(samples_);
        },
        timeout, 1ms);
  }
  bool WaitForCount(std::size_t n, std::chrono::milliseconds timeout = kMaxWait) {
    return WaitFor([n](const std::vector<Sample>& s) { return s.size() >= n; }, timeout);
  }
  std::vector<Sample>& samples() { return samples_; }
  void Clear() { samples_.clear(); }

 private:
  template <typename R>
  static R Check(Result<R> made) {
    if (!made.ok()) throw std::runtime_error(made.status().ToString());
    return std::move(made).value();
  }
  bus::Topic<T> topic_;
  bus::Reader<T> reader_;
  std::vector<Sample> samples_;
};

/// Participants other than our own seen in `participant`'s domain within `window`.
inline int ForeignParticipants(const bus::Participant& participant,
                               std::chrono::milliseconds window) {
  const dds_entity_t reader =
      dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr);
  if (reader < 0) return 0;
  int alive = 0;
  const auto deadline = Clock::now() + window;
  while (Clock::now() < deadline && alive <= 1) {
    std::this_thread::sleep_for(20ms);
    void* samples[64] = {};
    dds_sample_info_t infos[64];
    const dds_return_t n = dds_read(reader, samples, infos, 64, 64);
    alive = 0;
    for (dds_return_t i = 0; i < n; ++i) {
      if (infos[i].valid_data && infos[i].instance_state == DDS_IST_ALIVE) ++alive;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
  }
  dds_delete(reader);
  return std::max(0, alive - 1);  // the domain's builtin topic lists our own participant too
}

/// Joins a random domain (RandomDomain) in which no other participant shows up within 300 ms
/// (other test runs on this host pick random domains too), trying up to 8 ids; returns it.
inline int JoinTestDomain(std::optional<bus::Participant>* participant) {
  int domain = 0;
  for (int attempt = 0; attempt < 8; ++attempt) {
    participant->reset();
    domain = RandomDomain();
    auto joined = bus::Participant::Create(static_cast<dds_domainid_t>(domain));
    if (!joined.ok()) throw std::runtime_error(joined.status().ToString());
    participant->emplace(std::move(joined).value());
    if (ForeignParticipants(**participant, 300ms) == 0) return domain;
  }
  return domain;  // crowded host: go on with the last one
}

/// A topic with one writer in a test's participant.
template <bus::BusType T>
struct Endpoint {
  bus::Topic<T> topic;
  bus::Writer<T> writer;
};

template <bus::BusType T>
Endpoint<T> MakeWriter(const bus::Participant& participant) {
  auto topic = bus::Topic<T>::Create(participant);
  if (!topic.ok()) throw std::runtime_error(topic.status().ToString());
  auto writer = bus::Writer<T>::Create(participant, *topic);
  if (!writer.ok()) throw std::runtime_error(writer.status().ToString());
  return Endpoint<T>{std::move(topic).value(), std::move(writer).value()};
}

/// The value of counter `name` in the newest ProcessStatus of `process_kind` (nullopt if none).
template <typename StatusSamples>
std::optional<std::uint64_t> CounterValue(const StatusSamples& statuses,
                                          const std::string& process_kind,
                                          const std::string& name) {
  for (auto it = statuses.rbegin(); it != statuses.rend(); ++it) {
    if (bus::ViewFixed(it->process_kind) != process_kind) continue;
    for (const ldst_Counter& c : bus::ViewSequence(it->counters)) {
      if (bus::ViewFixed(c.name) == name) return c.value;
    }
    return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace ldst::testing
