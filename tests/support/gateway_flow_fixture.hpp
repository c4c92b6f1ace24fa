#pragma once
// The GatewayFlow fixture: the gateway with the real services (ldst-calibration,
// ldst-positioning, ldst-ingest running the paper:12 simulator) as processes on a random
// loopback DDS domain per test. Used by gateway_flow_test and gateway_restart_test.
#include <algorithm>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "gateway_test_support.hpp"
#include "reference_point_request.hpp"
#include "sim/scenario.hpp"
#include "sim/simulator.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {

class GatewayFlow : public ::testing::Test {
 protected:
  void SetUp() override { domain_ = RandomDomain(); }
  void TearDown() override {
    for (auto& [name, p] : services_) {
      if (p && p->running()) {
        EXPECT_EQ(p->Stop(), 0) << name << " exit code; stderr:\n" << p->Stderr();
      }
    }
    if (gateway_.process) {
      const int code = gateway_.Stop();
      EXPECT_EQ(code, 0) << "gateway exit code; stderr:\n" << gateway_.process->Stderr();
    }
  }

  void StartGatewayProcess() {
    gateway_ =
        StartGateway(dir_.path(), domain_, dir_ / "gateway.db", {"--activate-timeout-ms", "10000"});
    ASSERT_NE(gateway_.port, 0);
  }
  void StopGatewayProcess(int sig = SIGTERM) {
    const int code = gateway_.process->Stop(sig);
    if (sig == SIGTERM) {
      EXPECT_EQ(code, 0) << gateway_.process->Stderr();
    }
    gateway_ = GatewayHandle();
  }
  ChildProcess& StartService(const std::string& name, const std::string& binary,
                             std::vector<std::string> args) {
    args.insert(args.end(), {"--domain", std::to_string(domain_), "--log-level", "debug"});
    static int started = 0;
    auto& slot = services_[name];
    slot =
        ChildProcess::Start(binary, args, dir_ / (name + "-" + std::to_string(++started)), false);
    EXPECT_TRUE(slot != nullptr);
    return *slot;
  }
  /// Starts ldst-calibration and waits for its first heartbeat (it is then serving and has its
  /// signal handling in place).
  void StartCalibration() {
    ChildProcess& p = StartService("calibration", test_paths::kCalibration,
                                   {"--db", (dir_ / "calibration.db").string()});
    WaitForHeartbeat(p);
  }
  void WaitForHeartbeat(ChildProcess& p) {
    if (!bus_) {
      bus_ = std::make_unique<TestBus>(domain_);
      status_topic_.emplace(bus_->Topic<ldst_ProcessStatus>());
      status_reader_.emplace(
          bus::Reader<ldst_ProcessStatus>::Create(bus_->participant, *status_topic_).value());
    }
    const std::string suffix = "/" + std::to_string(p.pid());
    ASSERT_TRUE(Eventually(
        [&] {
          for (const auto& s : Drain(*status_reader_)) {
            const std::string id = bus::FromFixed(s.process_id);
            if (id.size() >= suffix.size() &&
                id.compare(id.size() - suffix.size(), suffix.size(), suffix) == 0)
              return true;
          }
          return false;
        },
        15s))
        << p.name() << " sent no ProcessStatus; stderr:\n"
        << p.Stderr();
  }
  void StopService(const std::string& name) {
    auto& p = services_[name];
    ASSERT_TRUE(p != nullptr);
    EXPECT_EQ(p->Stop(), 0) << name << ":\n" << p->Stderr();
    p.reset();
  }
  /// Runs the paper:12 session; `speed` as ldst-ingest --speed. The session starts once every
  /// Observation reader has matched: those of the running gateway, positioning and calibration,
  /// and the test's own (each match is its own discovery, so one may come later than another).
  ChildProcess& StartIngest(const std::string& speed) {
    const auto running = [this](const std::string& name) {
      const auto it = services_.find(name);
      return it != services_.end() && it->second != nullptr ? 1 : 0;
    };
    const int readers =
        std::max(1, test_observation_readers_ + (gateway_.process != nullptr ? 1 : 0) +
                        running("positioning") + running("calibration"));
    return StartService(
        "ingest", test_paths::kIngest,
        {"--tracker", "tracker-1", "--source", "sim", "--scenario", "paper:12", "--seed", "1",
         "--speed", speed, "--exit-when-done", "--wait-for-readers", std::to_string(readers)});
  }
  v1::TrackerApi::Stub& api() { return *gateway_.stub; }

  /// The scenario's reference points, created through the API (the calibration service learns
  /// them from the catalog the gateway publishes).
  void CreateScenarioReferences() {
    const sim::Scenario scenario = sim::PaperScenario(12).value();
    const sim::SimulatedRun run = sim::Simulate(scenario, 1).value();
    ASSERT_FALSE(run.references.empty());
    for (const ReferencePoint& r : run.references) {
      const v1::CreateReferencePointRequest request = ReferencePointRequest(r);
      v1::ReferencePoint created;
      const grpc::Status status = api().CreateReferencePoint(Ctx().get(), request, &created);
      ASSERT_TRUE(status.ok()) << status.error_message();
    }
  }

  /// CreateCalibrationRun (accepted whether or not the calibration service is matched yet).
  grpc::Status CreateRun(const v1::CreateCalibrationRunRequest& request, v1::CalibrationRun* run) {
    const grpc::Status status = api().CreateCalibrationRun(Ctx().get(), request, run);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return status;
  }
  static v1::CreateCalibrationRunRequest CollectRequest(const std::string& tracker,
                                                        std::uint32_t count,
                                                        std::int64_t timeout_ms) {
    v1::CreateCalibrationRunRequest request;
    request.set_parent("trackers/" + tracker);
    request.mutable_calibration_run()->set_model(v1::ATTITUDE_MODEL_PAPER);
    request.mutable_calibration_run()->mutable_collect()->set_count(count);
    request.mutable_calibration_run()->mutable_collect()->mutable_timeout()->set_seconds(
        timeout_ms / 1000);
    request.mutable_calibration_run()->mutable_collect()->mutable_timeout()->set_nanos(
        static_cast<std::int32_t>(timeout_ms % 1000) * 1000000);
    return request;
  }
  /// A window run over every stored sighting (up to an hour from now).
  static v1::CreateCalibrationRunRequest WindowRequest(const std::string& tracker,
                                                       v1::AttitudeModel model,
                                                       std::vector<std::string> params = {}) {
    v1::CreateCalibrationRunRequest request;
    request.set_parent("trackers/" + tracker);
    request.mutable_calibration_run()->set_model(model);
    for (const std::string& p : params) request.mutable_calibration_run()->add_params(p);
    *request.mutable_calibration_run()->mutable_window()->mutable_end_time() =
        TimeOf(NowNs() + 3600'000'000'000LL);
    return request;
  }

  /// Every state WatchCalibrationRun streams, until it ends.
  std::vector<v1::CalibrationRun> Watch(const std::string& name,
                                        std::chrono::milliseconds timeout = 30s,
                                        grpc::Status* end = nullptr) {
    auto context = Ctx(timeout);
    v1::WatchCalibrationRunRequest request;
    request.set_name(name);
    auto reader = api().WatchCalibrationRun(context.get(), request);
    std::vector<v1::CalibrationRun> states;
    v1::CalibrationRun run;
    while (reader->Read(&run)) states.push_back(run);
    const grpc::Status status = reader->Finish();
    if (end != nullptr) *end = status;
    EXPECT_TRUE(status.ok()) << status.error_message();
    return states;
  }

  v1::Calibration Current(const std::string& tracker) {
    v1::GetCalibrationRequest request;
    request.set_name("trackers/" + tracker + "/calibrations/current");
    v1::Calibration calibration;
    const grpc::Status status = api().GetCalibration(Ctx().get(), request, &calibration);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return calibration;
  }

  /// Every stored position of `tracker`, all pages (stamps up to an hour ahead: the simulator's
  /// run ahead of the wall clock at --speed > 1).
  std::vector<v1::TargetPosition> StoredPositions(const std::string& tracker) {
    std::vector<v1::TargetPosition> out;
    v1::QueryTargetPositionsRequest q;
    q.set_tracker("trackers/" + tracker);
    q.set_page_size(1000);
    *q.mutable_end_time() = TimeOf(NowNs() + 3600'000'000'000LL);
    for (;;) {
      v1::QueryTargetPositionsResponse page;
      const grpc::Status status = api().QueryTargetPositions(Ctx().get(), q, &page);
      EXPECT_TRUE(status.ok()) << status.error_message();
      if (!status.ok()) break;
      out.insert(out.end(), page.target_positions().begin(), page.target_positions().end());
      if (page.next_page_token().empty()) break;
      q.set_page_token(page.next_page_token());
    }
    return out;
  }

  /// Waits for the calibration service to have stored the whole session's reference sightings.
  void FeedWholeSession() {
    ChildProcess& ingest = StartIngest("max");
    ASSERT_EQ(ingest.Wait(30s), 0) << ingest.Stderr();
    services_["ingest"].reset();
  }

  TempDir dir_;
  int domain_ = 0;
  int test_observation_readers_ = 0;  ///< Observation readers of the test itself (StartIngest)
  std::unique_ptr<TestBus> bus_;
  std::optional<bus::Topic<ldst_ProcessStatus>> status_topic_;
  std::optional<bus::Reader<ldst_ProcessStatus>> status_reader_;
  GatewayHandle gateway_;
  std::map<std::string, std::unique_ptr<ChildProcess>> services_;
};

}  // namespace ldst::gateway_test
