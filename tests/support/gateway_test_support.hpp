#pragma once
// Support for the gateway integration tests: real child processes (the gateway and the other
// services), their logs in a per-test temp dir, a per-test random DDS domain, gRPC stubs on
// 127.0.0.1 and helpers to publish/read DDS samples from the test process.
//
// Loopback-only DDS: bus_test_env.hpp sets CYCLONEDDS_URI before any participant exists; the
// child processes inherit it.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <sys/prctl.h>
#include <sys/wait.h>

#include "bus/bus.hpp"
#include "bus_test_env.hpp"
#include "child_process.hpp"
#include "ldst/v1/ldst.grpc.pb.h"
#include "temp_dir.hpp"
#include "test_domain.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using ldst::testing::ChildProcess;
using ldst::testing::TempDir;

/// A DDS domain id no other process on this host holds, new per call (test_domain.hpp).
inline int RandomDomain() { return bus::testing::ClaimTestDomain(); }

inline std::unique_ptr<grpc::ClientContext> Ctx(std::chrono::milliseconds timeout = 10s) {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + timeout);
  return context;
}

/// Polls `condition` every 20 ms until it holds or `timeout` passes.
inline bool Eventually(const std::function<bool()>& condition,
                       std::chrono::milliseconds timeout = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return condition();
}

/// Expects `status` to carry `code` and, when given, `text` in its message.
#define EXPECT_GRPC_ERROR(status_expr, code, text)                                             \
  do {                                                                                         \
    const ::grpc::Status expect_status__ = (status_expr);                                      \
    EXPECT_EQ(expect_status__.error_code(), (code)) << expect_status__.error_message();        \
    EXPECT_NE(expect_status__.error_message().find(text), std::string::npos)                   \
        << "message \"" << expect_status__.error_message() << "\" should contain \"" << (text) \
        << "\"";                                                                               \
  } while (0)

/// A running ldst-gateway with a stub on 127.0.0.1.
struct GatewayHandle {
  std::unique_ptr<ChildProcess> process;
  int port = 0;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::TrackerApi::Stub> stub;

  /// SIGTERM and the exit code.
  int Stop() {
    stub.reset();
    channel.reset();
    return process ? process->Stop() : -1;
  }
};

/// Starts the gateway (listen 127.0.0.1:0) and reads its port from "listening on ...".
inline GatewayHandle StartGateway(const fs::path& dir, int domain, const fs::path& db,
                                  std::vector<std::string> extra = {},
                                  const std::string& tag = "gateway") {
  GatewayHandle g;
  std::vector<std::string> args = {"--listen", "127.0.0.1:0",          "--db",        db.string(),
                                   "--domain", std::to_string(domain), "--log-level", "debug"};
  args.insert(args.end(), extra.begin(), extra.end());
  static int started = 0;
  g.process = ChildProcess::Start(test_paths::kGateway, args,
                                  dir / (tag + "-" + std::to_string(++started)), true);
  if (!g.process) return g;
  const std::string line = g.process->WaitForLine("listening on 127.0.0.1:", 20s);
  if (line.empty()) {
    ADD_FAILURE() << "gateway did not report its port; stderr:\n" << g.process->Stderr();
    return g;
  }
  g.port = std::stoi(line.substr(std::strlen("listening on 127.0.0.1:")));
  g.channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(g.port),
                                  grpc::InsecureChannelCredentials());
  g.stub = v1::TrackerApi::NewStub(g.channel);
  return g;
}

/// The test process's own DDS participant on the test's domain.
struct TestBus {
  explicit TestBus(int domain)
      : participant(bus::Participant::Create(static_cast<dds_domainid_t>(domain)).value()) {}
  template <typename T>
  bus::Topic<T> Topic() {
    return bus::Topic<T>::Create(participant).value();
  }
  bus::Participant participant;
};

inline std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

inline google::protobuf::Timestamp TimeOf(std::int64_t ns) {
  google::protobuf::Timestamp t;
  t.set_seconds(ns / 1000000000LL);
  t.set_nanos(static_cast<std::int32_t>(ns % 1000000000LL));
  return t;
}

inline ldst_TargetPosition MakePosition(const std::string& tracker, const std::string& target,
                                        std::int64_t stamp_ns, std::uint64_t sequence) {
  ldst_TargetPosition p{};
  (void)bus::CopyToFixed(p.tracker_id, tracker);
  (void)bus::CopyToFixed(p.target_id, target);
  p.stamp_ns = stamp_ns;
  p.lat_deg = 30.0 + 1e-6 * static_cast<double>(sequence);
  p.lon_deg = 120.0;
  p.height_m = 10.0;
  p.ecef_x_m = -2.0e6;
  p.ecef_y_m = 5.0e6;
  p.ecef_z_m = 3.0e6;
  p.cov_enu_m2[0] = 4.0;
  p.cov_enu_m2[4] = 9.0;
  p.cov_enu_m2[8] = 16.0;
  p.flags = ldst_TARGET_COVARIANCE_VALID | ldst_TARGET_SIMULATED;
  p.observation_sequence = sequence;
  return p;
}

/// Publishes positions reliably: waits for the gateway's reader, and for acknowledgements every
/// `ack_every` samples. The topic keeps the last 100 per (tracker, target) instance, so with
/// ack_every <= 50 x instances nothing is overwritten before it was delivered. (An ack round
/// trip takes up to ~100 ms: keep their number small.)
inline void PublishPositions(bus::Writer<ldst_TargetPosition>& writer,
                             const std::vector<ldst_TargetPosition>& positions,
                             std::size_t ack_every = 50) {
  ASSERT_TRUE(writer.WaitForReaders(1, 10s).ok())
      << "the gateway's TargetPosition reader did not match";
  for (std::size_t i = 0; i < positions.size(); ++i) {
    ASSERT_TRUE(writer.Write(positions[i]).ok());
    if (i % ack_every == ack_every - 1) {
      ASSERT_TRUE(writer.WaitForAcks(10s).ok());
    }
  }
  ASSERT_TRUE(writer.WaitForAcks(10s).ok());
}

/// Takes what a reader holds (empty on error).
template <typename T>
std::vector<typename bus::Reader<T>::Sample> Drain(bus::Reader<T>& reader) {
  Result<std::vector<typename bus::Reader<T>::Sample>> taken = reader.Take();
  if (!taken.ok()) return {};
  return std::move(taken).value();
}
template <typename T>
std::vector<bus::Received<T>> DrainWithInfo(bus::Reader<T>& reader) {
  Result<std::vector<bus::Received<T>>> taken = reader.TakeWithInfo();
  if (!taken.ok()) return {};
  return std::move(taken).value();
}

}  // namespace ldst::gateway_test
