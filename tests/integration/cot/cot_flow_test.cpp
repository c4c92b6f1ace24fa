// ldst-cot on the real network on loopback DDS: ldst-ingest (paper:12 simulator) ->
// ldst-positioning -> ldst-gateway, and ldst-cot sending to this test's UDP and TCP receivers on
// 127.0.0.1. Every received event must validate against tests/data/cot/event.xsd (libxml2,
// xmlSchemaValidateDoc) and carry the numbers the gateway's gRPC API answers for the same
// position (matched by tracker and stamp), or, for a tracker's own event, the observer pose of
// the Observation with that stamp (the test's own live reader). Also: the per-uid rate limit
// holds, and the TCP output reconnects after the receiver restarts.
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <Eigen/Eigenvalues>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include "cot_schema.hpp"
#include "gateway_flow_fixture.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {
namespace {

constexpr std::int64_t kMinIntervalMs = 500;

struct ReceivedEvent {
  std::string xml;
  bool tcp = false;
  int tcp_epoch = 0;  ///< which listener (0 before the restart, 1 after) took it
};

/// A UDP socket and a TCP listener on 127.0.0.1 (ephemeral ports), read by a thread of their
/// own. The TCP side can be shut down (listener and connections closed) and reopened on the
/// same port: a TAK server restarting.
class CotReceiver {
 public:
  CotReceiver() {
    udp_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    const int big = 4 << 20;
    ::setsockopt(udp_, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
    udp_port_ = Bind(udp_, 0);
    OpenTcp();
    thread_ = std::thread([this] { Loop(); });
  }
  ~CotReceiver() {
    stop_ = true;
    thread_.join();
    CloseTcp();
    ::close(udp_);
  }
  int udp_port() const { return udp_port_; }
  int tcp_port() const { return tcp_port_; }

  void CloseTcp() {
    std::lock_guard lock(mutex_);
    for (auto& [fd, buffer] : connections_) ::close(fd);
    connections_.clear();
    if (listener_ >= 0) ::close(listener_);
    listener_ = -1;
  }
  /// Listens again on the same port (the first call picks it).
  void OpenTcp() {
    std::lock_guard lock(mutex_);
    listener_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(listener_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    const int port = Bind(listener_, tcp_port_);
    if (tcp_port_ != 0) ++epoch_;
    tcp_port_ = port;
    ::listen(listener_, 4);
  }
  std::vector<ReceivedEvent> Events() {
    std::lock_guard lock(mutex_);
    return events_;
  }
  int accepted() {
    std::lock_guard lock(mutex_);
    return accepted_;
  }

 private:
  static int Bind(int fd, int port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return 0;
    socklen_t length = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &length);
    return ntohs(a.sin_port);
  }
  void Loop() {
    char chunk[65536];
    while (!stop_) {
      std::unique_lock lock(mutex_);
      std::vector<pollfd> fds{{udp_, POLLIN, 0}};
      if (listener_ >= 0) fds.push_back({listener_, POLLIN, 0});
      for (auto& [fd, buffer] : connections_) fds.push_back({fd, POLLIN, 0});
      lock.unlock();
      if (::poll(fds.data(), fds.size(), 20) <= 0) continue;
      lock.lock();
      for (const pollfd& p : fds) {
        if ((p.revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
        if (p.fd == udp_) {
          const ssize_t n = ::recv(udp_, chunk, sizeof chunk, MSG_DONTWAIT);
          if (n > 0) events_.push_back({std::string(chunk, static_cast<std::size_t>(n)), false, 0});
        } else if (p.fd == listener_) {
          const int fd = ::accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC);
          if (fd >= 0) {
            connections_[fd] = "";
            ++accepted_;
          }
        } else if (auto c = connections_.find(p.fd); c != connections_.end()) {
          const ssize_t n = ::recv(p.fd, chunk, sizeof chunk, MSG_DONTWAIT);
          if (n <= 0) {
            ::close(p.fd);
            connections_.erase(c);
            continue;
          }
          c->second.append(chunk, static_cast<std::size_t>(n));
          // Events follow one another on the stream, each ending in "</event>\n".
          for (std::size_t end; (end = c->second.find("</event>\n")) != std::string::npos;) {
            events_.push_back({c->second.substr(0, end + 8), true, epoch_});
            c->second.erase(0, end + 9);
          }
        }
      }
    }
  }

  int udp_ = -1;
  int udp_port_ = 0;
  int listener_ = -1;
  int tcp_port_ = 0;
  int epoch_ = 0;
  int accepted_ = 0;
  std::map<int, std::string> connections_;
  std::vector<ReceivedEvent> events_;
  std::mutex mutex_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// The radius of the smallest circle holding the 1-sigma ellipse of the horizontal block,
/// computed here with Eigen's eigen-solver (independently of ldst-cot's closed form).
double ExpectedCe(const v1::TargetPosition& p) {
  Eigen::Matrix2d h;
  h << p.covariance_enu_m2(0), p.covariance_enu_m2(1), p.covariance_enu_m2(3),
      p.covariance_enu_m2(4);
  return std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(h).eigenvalues().maxCoeff());
}

/// "YYYY-MM-DDThh:mm:ss.mmmZ" -> ms since the epoch (-1 if malformed).
std::int64_t ParseCotTimeMs(const std::string& text) {
  std::tm t{};
  int ms = 0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3dZ", &t.tm_year, &t.tm_mon, &t.tm_mday,
                  &t.tm_hour, &t.tm_min, &t.tm_sec, &ms) != 7)
    return -1;
  t.tm_year -= 1900;
  t.tm_mon -= 1;
  return static_cast<std::int64_t>(::timegm(&t)) * 1000 + ms;
}

class CotFlow : public GatewayFlow {
 protected:
  ChildProcess& StartCot(const CotReceiver& receiver) {
    const std::string config = (dir_ / "cot.json").string();
    std::ofstream(config) << "{\"min_interval_ms\": " << kMinIntervalMs
                          << ", \"stale_s\": 30, \"status_period_ms\": 200,"
                          << " \"udp\": [{\"host\": \"127.0.0.1\", \"port\": "
                          << receiver.udp_port()
                          << "}], \"tcp\": [{\"host\": \"127.0.0.1\", \"port\": "
                          << receiver.tcp_port()
                          << ", \"reconnect_initial_s\": 0.1, \"reconnect_max_s\": 0.4}]}\n";
    ChildProcess& cot = StartService("cot", test_paths::kCot, {"--config", config});
    WaitForHeartbeat(cot);
    return cot;
  }
  /// Runs the paper:12 session for `tracker` at --speed 10 once every Observation reader matched
  /// (gateway, positioning, ldst-cot, this test's).
  ChildProcess& StartSession(const std::string& tracker) {
    return StartService(
        "ingest-" + tracker, test_paths::kIngest,
        {"--tracker", tracker, "--source", "sim", "--scenario", "paper:12", "--seed", "1",
         "--speed", "10", "--exit-when-done", "--wait-for-readers", "4"});
  }
  /// The newest value of a counter in ldst-cot's ProcessStatus (0 before any).
  std::uint64_t CotCounter(const std::string& name) {
    for (const auto& s : Drain(*status_reader_)) {
      if (bus::ViewFixed(s.process_kind) != "cot") continue;
      for (const ldst_Counter& c : bus::ViewSequence(s.counters))
        cot_counters_[bus::FromFixed(c.name)] = c.value;
    }
    return cot_counters_[name];
  }
  /// Takes what the test's Observation reader holds, by (tracker, stamp).
  void DrainObservations() {
    for (const auto& o : Drain(*observation_reader_))
      observations_[{bus::FromFixed(o.tracker_id), o.stamp_ns}] = o;
  }

  std::map<std::string, std::uint64_t> cot_counters_;
  std::optional<bus::Topic<ldst_Observation>> observation_topic_;
  std::optional<bus::Reader<ldst_Observation>> observation_reader_;
  std::map<std::pair<std::string, std::int64_t>, ldst_Observation> observations_;
};

TEST_F(CotFlow, EventsValidateCarryTheApiNumbersAreRateLimitedAndTcpReconnects) {
  testing::CotSchema schema;
  ASSERT_EQ(schema.error(), "");
  CotReceiver receiver;
  ASSERT_NE(receiver.udp_port(), 0);
  ASSERT_NE(receiver.tcp_port(), 0);

  StartGatewayProcess();
  WaitForHeartbeat(StartService("positioning", test_paths::kPositioning, {}));
  ChildProcess& cot = StartCot(receiver);
  observation_topic_.emplace(bus_->Topic<ldst_Observation>());
  observation_reader_.emplace(
      bus::Reader<ldst_Observation>::Create(bus_->participant, *observation_topic_).value());
  // ldst-cot hears positioning's TargetPosition writer and has connected to the TCP receiver.
  ASSERT_TRUE(Eventually(
      [&] { return cot.Stderr().find("\"position_writers\":1") != std::string::npos; }, 15s))
      << cot.Stderr();
  ASSERT_TRUE(Eventually([&] { return receiver.accepted() == 1; }, 10s)) << cot.Stderr();

  // Phase 1: tracker-1's session.
  ChildProcess& first = StartSession("tracker-1");
  while (first.running()) {
    DrainObservations();
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_EQ(first.Wait(30s), 0) << first.Stderr();
  DrainObservations();
  ASSERT_TRUE(Eventually(
      [&] {
        return CotCounter("positions_in") > 0 &&
               CotCounter("positions_in") == StoredPositions("tracker-1").size();
      },
      15s))
      << "positions_in " << CotCounter("positions_in") << "\n"
      << cot.Stderr();

  // Phase 2: the TCP receiver restarts (down for 1 s) while tracker-2's session runs.
  receiver.CloseTcp();
  ChildProcess& second = StartSession("tracker-2");
  const auto down_until = std::chrono::steady_clock::now() + 1s;
  while (std::chrono::steady_clock::now() < down_until) {
    DrainObservations();
    std::this_thread::sleep_for(20ms);
  }
  receiver.OpenTcp();
  while (second.running()) {
    DrainObservations();
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_EQ(second.Wait(30s), 0) << second.Stderr();
  DrainObservations();
  std::size_t stored = 0;
  ASSERT_TRUE(Eventually(
      [&] {
        stored = StoredPositions("tracker-1").size() + StoredPositions("tracker-2").size();
        return CotCounter("positions_in") == stored;
      },
      15s))
      << "positions_in " << CotCounter("positions_in") << " of " << stored;
  // Everything ldst-cot sent has arrived (loopback UDP with a 4 MiB receive buffer).
  ASSERT_TRUE(Eventually(
      [&] {
        std::size_t udp = 0;
        for (const auto& e : receiver.Events()) udp += e.tcp ? 0 : 1;
        return CotCounter("cot_events_sent_udp") > 0 && udp == CotCounter("cot_events_sent_udp");
      },
      10s))
      << "sent_udp " << CotCounter("cot_events_sent_udp");

  // The API's positions by (tracker, stamp).
  std::map<std::pair<std::string, std::int64_t>, v1::TargetPosition> api;
  for (const std::string tracker : {"tracker-1", "tracker-2"}) {
    for (const v1::TargetPosition& p : StoredPositions(tracker)) {
      const std::int64_t stamp =
          p.time().seconds() * 1'000'000'000LL + static_cast<std::int64_t>(p.time().nanos());
      api[{tracker, stamp}] = p;
    }
  }

  std::size_t targets = 0, trackers = 0, tcp_before = 0, tcp_after = 0;
  std::map<std::string, std::int64_t> last_stamp;  // per uid, UDP stream
  double max_ce_error = 0, max_le_error = 0;
  for (const ReceivedEvent& received : receiver.Events()) {
    testing::ParsedCotEvent e;
    const std::string invalid = schema.Validate(received.xml, &e);
    ASSERT_EQ(invalid, "") << received.xml;
    if (received.tcp) {
      (received.tcp_epoch == 0 ? tcp_before : tcp_after) += 1;
      continue;  // the same events as UDP (checked by count below)
    }
    const std::string tracker = e.ldst["tracker"];
    const std::int64_t stamp = std::stoll(e.ldst["stamp_ns"]);
    const std::string& uid = e.event["uid"];
    // time = start = the stamp (ms, truncated), stale = time + 30 s.
    EXPECT_EQ(ParseCotTimeMs(e.event["time"]), stamp / 1'000'000) << received.xml;
    EXPECT_EQ(e.event["start"], e.event["time"]);
    EXPECT_EQ(ParseCotTimeMs(e.event["stale"]) - ParseCotTimeMs(e.event["time"]), 30'000);
    // The rate limit: events of one uid at least min_interval_ms apart, in their stamps.
    if (auto last = last_stamp.find(uid); last != last_stamp.end()) {
      EXPECT_GE(stamp - last->second, kMinIntervalMs * 1'000'000) << uid;
    }
    last_stamp[uid] = stamp;
    const double lat = std::stod(e.point["lat"]), lon = std::stod(e.point["lon"]),
                 hae = std::stod(e.point["hae"]), ce = std::stod(e.point["ce"]),
                 le = std::stod(e.point["le"]);
    if (e.event["how"] == "m-c") {
      ++targets;
      EXPECT_EQ(e.event["type"], "a-u-G");
      const auto found = api.find({tracker, stamp});
      ASSERT_NE(found, api.end()) << "no API position of " << tracker << " at " << stamp;
      const v1::TargetPosition& p = found->second;
      EXPECT_EQ(uid, "ldst.default." + tracker + "." +
                         (p.target_id().empty() ? "unknown" : p.target_id()));
      EXPECT_NEAR(lat, p.lat_deg(), 1e-9);
      EXPECT_NEAR(lon, p.lon_deg(), 1e-9);
      EXPECT_NEAR(hae, p.height_m(), 1e-3);
      ASSERT_EQ(p.covariance_enu_m2_size(), 9);
      EXPECT_NEAR(ce, ExpectedCe(p), 1e-3) << received.xml;
      EXPECT_NEAR(le, p.sigma_up_m(), 1e-3) << received.xml;
      max_ce_error = std::max(max_ce_error, std::abs(ce - ExpectedCe(p)));
      max_le_error = std::max(max_le_error, std::abs(le - p.sigma_up_m()));
      EXPECT_EQ(e.ldst["calibrated"], (p.flags() & 0x1) != 0 ? "true" : "false");
      EXPECT_EQ(e.ldst["calibration_version"], std::to_string(p.calibration_version()));
      EXPECT_EQ(e.contact["callsign"],
                tracker + "/" + (p.target_id().empty() ? "unknown" : p.target_id()));
    } else {
      ++trackers;
      EXPECT_EQ(e.event["how"], "m-g");
      EXPECT_EQ(e.event["type"], "a-f-G-E-S");
      EXPECT_EQ(uid, "ldst.default." + tracker);
      const auto found = observations_.find({tracker, stamp});
      ASSERT_NE(found, observations_.end()) << "no Observation of " << tracker << " at " << stamp;
      EXPECT_NEAR(lat, found->second.lat_deg, 1e-9);
      EXPECT_NEAR(lon, found->second.lon_deg, 1e-9);
      EXPECT_NEAR(hae, found->second.height_m, 1e-3);
      EXPECT_NEAR(ce, found->second.sigma_position_m, 1e-3);
      EXPECT_NEAR(le, found->second.sigma_position_m, 1e-3);
      EXPECT_EQ(e.contact["callsign"], tracker);
    }
  }
  EXPECT_GT(targets, 10u);
  EXPECT_GT(trackers, 10u);
  // The limit refused some (sightings come faster than one per 500 ms of stamps).
  EXPECT_GT(CotCounter("cot_rate_limited"), 0u);
  EXPECT_EQ(CotCounter("cot_events"), targets + trackers);
  // TCP: events before the restart and after the reconnect; the counters say so too.
  EXPECT_GT(tcp_before, 0u);
  EXPECT_GT(tcp_after, 0u) << cot.Stderr();
  EXPECT_EQ(receiver.accepted(), 2);
  EXPECT_EQ(CotCounter("cot_tcp_connects"), 2u);
  EXPECT_GE(CotCounter("cot_tcp_disconnects"), 1u);
  EXPECT_EQ(CotCounter("cot_events_sent_tcp"), tcp_before + tcp_after);
  EXPECT_EQ(CotCounter("cot_events_sent_tcp") + CotCounter("cot_tcp_dropped"),
            CotCounter("cot_events"));
  std::cout << "cot_figures: positions_in=" << CotCounter("positions_in")
            << " observations_in=" << CotCounter("observations_in")
            << " events=" << targets + trackers << " (targets " << targets << ", trackers "
            << trackers << ") rate_limited=" << CotCounter("cot_rate_limited")
            << " tcp_before=" << tcp_before << " tcp_after=" << tcp_after
            << " tcp_dropped=" << CotCounter("cot_tcp_dropped")
            << " max_ce_error_m=" << max_ce_error << " max_le_error_m=" << max_le_error << "\n";
}

}  // namespace
}  // namespace ldst::gateway_test
