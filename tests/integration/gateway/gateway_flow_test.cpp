// The gateway with the real services: ldst-calibration, ldst-positioning and ldst-ingest (the
// paper:12 simulator) as processes on a random loopback DDS domain per test.
#include <atomic>
#include <set>

#include "gateway_flow_fixture.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {
namespace {

using grpc::StatusCode;

TEST_F(GatewayFlow, CollectRunCalibratesAndPositionsCarryTheCalibration) {
  StartGatewayProcess();
  StartCalibration();
  WaitForHeartbeat(StartService("positioning", test_paths::kPositioning, {}));
  CreateScenarioReferences();

  v1::CalibrationRun run;
  ASSERT_TRUE(CreateRun(CollectRequest("tracker-1", 50, 30000), &run).ok());
  EXPECT_EQ(run.state(), v1::CalibrationRun::PENDING);
  EXPECT_EQ(run.sightings_needed(), 50u);
  ASSERT_EQ(run.name().rfind("trackers/tracker-1/calibrationRuns/run-", 0), 0u) << run.name();

  // The gateway refuses a second run for the tracker while this one is in progress.
  v1::CalibrationRun second;
  EXPECT_GRPC_ERROR(
      api().CreateCalibrationRun(Ctx().get(), CollectRequest("tracker-1", 10, 5000), &second),
      StatusCode::ABORTED, run.name());

  std::vector<v1::CalibrationRun> states;
  std::thread watcher([&] { states = Watch(run.name(), 40s); });
  StartIngest("10");  // the 100 s session in 10 s; the 50th reference sighting at ~2.4 s
  watcher.join();
  ASSERT_FALSE(states.empty());
  const v1::CalibrationRun& final_state = states.back();
  ASSERT_EQ(final_state.state(), v1::CalibrationRun::SUCCEEDED)
      << final_state.error_message() << "\n"
      << services_["calibration"]->Stderr();
  bool saw_collecting = false;
  for (const auto& s : states)
    saw_collecting |= s.state() == v1::CalibrationRun::COLLECTING && s.sightings_collected() > 0;
  EXPECT_TRUE(saw_collecting) << "progress replies should show COLLECTING with a count";
  EXPECT_FALSE(final_state.calibration().empty());
  EXPECT_GT(final_state.observability().rank(), 0);
  EXPECT_GE(final_state.observability().sightings_used(), 50u);

  // The calibration service's republished set is the current one.
  v1::Calibration current;
  ASSERT_TRUE(Eventually([&] {
    current = Current("tracker-1");
    return current.name() == final_state.calibration();
  })) << current.name()
      << " vs " << final_state.calibration();
  EXPECT_TRUE(current.active());
  EXPECT_GE(current.version(), 1);
  EXPECT_EQ(current.model(), v1::ATTITUDE_MODEL_PAPER);
  EXPECT_EQ(current.parameters_size(), 14);
  EXPECT_EQ(current.covariance_size(), 14 * 14);
  EXPECT_EQ(std::set<std::string>(current.estimated().begin(), current.estimated().end()),
            (std::set<std::string>{"psi_e_rad", "psi_u_rad", "alpha_rad"}));
  EXPECT_GT(current.observability().rank(), 0);

  // Positions computed after it carry it.
  ChildProcess& ingest = *services_["ingest"];
  ASSERT_EQ(ingest.Wait(30s), 0) << ingest.Stderr();
  v1::QueryTargetPositionsRequest query;
  query.set_tracker("trackers/tracker-1");
  query.set_page_size(1000);
  // At --speed 10 the session's stamps run ahead of the clock; an unset end_time means "now".
  *query.mutable_end_time() = TimeOf(NowNs() + 3600'000'000'000LL);
  std::size_t total = 0, calibrated = 0;
  ASSERT_TRUE(Eventually(
      [&] {
        total = calibrated = 0;
        v1::QueryTargetPositionsRequest q = query;
        for (;;) {
          v1::QueryTargetPositionsResponse page;
          if (!api().QueryTargetPositions(Ctx().get(), q, &page).ok()) return false;
          for (const auto& p : page.target_positions()) {
            ++total;
            if (p.calibration() == current.name() && p.calibration_version() == current.version())
              ++calibrated;
          }
          if (page.next_page_token().empty()) break;
          q.set_page_token(page.next_page_token());
        }
        return total >= 1000 && calibrated > 100;
      },
      15s))
      << total << " positions, " << calibrated << " with " << current.name();

  v1::GetTrackerRequest get;
  get.set_name("trackers/tracker-1");
  v1::Tracker tracker;
  ASSERT_TRUE(api().GetTracker(Ctx().get(), get, &tracker).ok());
  EXPECT_EQ(tracker.current_calibration(), current.name());
  EXPECT_EQ(tracker.target_positions_stored(), total);

  v1::ListCalibrationRunsRequest list;
  list.set_parent("trackers/tracker-1");
  v1::ListCalibrationRunsResponse runs;
  ASSERT_TRUE(api().ListCalibrationRuns(Ctx().get(), list, &runs).ok());
  ASSERT_EQ(runs.calibration_runs_size(), 1);
  EXPECT_EQ(runs.calibration_runs(0).state(), v1::CalibrationRun::SUCCEEDED);
}

TEST_F(GatewayFlow, ServiceErrorsFailTheRunWithTheirCode) {
  StartGatewayProcess();
  StartCalibration();

  // Collect mode that times out: FAILED_PRECONDITION from the service. CreateCalibrationRun
  // itself succeeds (the run was accepted); the failure is the run's state.
  v1::CalibrationRun run;
  ASSERT_TRUE(CreateRun(CollectRequest("lonely", 10, 300), &run).ok());
  std::vector<v1::CalibrationRun> states = Watch(run.name());
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back().state(), v1::CalibrationRun::FAILED);
  EXPECT_EQ(states.back().error_code(), static_cast<int>(StatusCode::FAILED_PRECONDITION))
      << states.back().error_message();
  EXPECT_NE(states.back().error_message().find("timed out"), std::string::npos)
      << states.back().error_message();

  // A window without sightings: FAILED_PRECONDITION too.
  v1::CreateCalibrationRunRequest window = WindowRequest("lonely", v1::ATTITUDE_MODEL_TILT);
  window.mutable_calibration_run()->mutable_window()->mutable_start_time()->set_seconds(1000);
  *window.mutable_calibration_run()->mutable_window()->mutable_end_time() =
      TimeOf(2000'000'000'000LL);
  ASSERT_TRUE(CreateRun(window, &run).ok());
  states = Watch(run.name());
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back().state(), v1::CalibrationRun::FAILED);
  EXPECT_EQ(states.back().error_code(), static_cast<int>(StatusCode::FAILED_PRECONDITION))
      << states.back().error_message();
  v1::GetCalibrationRunRequest get;
  get.set_name(run.name());
  v1::CalibrationRun stored;
  ASSERT_TRUE(api().GetCalibrationRun(Ctx().get(), get, &stored).ok());
  EXPECT_EQ(stored.state(), v1::CalibrationRun::FAILED);
  EXPECT_EQ(stored.error_message(), states.back().error_message());

  // Another requester's run is in progress in the service: its ABORTED reply fails the run.
  TestBus bus(domain_);
  auto request_topic = bus.Topic<ldst_CalibrationRequest>();
  auto reply_topic = bus.Topic<ldst_CalibrationReply>();
  auto writer =
      bus::Writer<ldst_CalibrationRequest>::Create(bus.participant, request_topic).value();
  auto replies = bus::Reader<ldst_CalibrationReply>::Create(bus.participant, reply_topic).value();
  ASSERT_TRUE(writer.WaitForReaders(1, 10s).ok());  // the calibration service
  // and its replies (a live reader: a PROGRESS sent before the match is not seen; that
  // happened once in build-asan, where discovery is slower)
  ASSERT_TRUE(replies.WaitForWriters(1, 10s).ok());
  bus::Owned<ldst_CalibrationRequest> other;
  (void)bus::CopyToFixed(other.request_id, "test-busy-1");
  (void)bus::CopyToFixed(other.tracker_id, "busy");
  other.model = ldst_ATTITUDE_MODEL_PAPER;
  (void)bus::AssignDds(other.params, "{}");
  other.collect_count = 1000;
  other.timeout_ms = 20000;
  other.created_ns = NowNs();
  ASSERT_TRUE(writer.Write(other).ok());
  ASSERT_TRUE(Eventually([&] {
    for (const auto& r : Drain(replies))
      if (bus::FromFixed(r.request_id) == "test-busy-1" &&
          r.kind == ldst_CALIBRATION_REPLY_PROGRESS)
        return true;
    return false;
  })) << "the service should report the other run's progress";
  ASSERT_TRUE(CreateRun(CollectRequest("busy", 10, 5000), &run).ok());
  states = Watch(run.name());
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back().state(), v1::CalibrationRun::FAILED);
  EXPECT_EQ(states.back().error_code(), static_cast<int>(StatusCode::ABORTED))
      << states.back().error_message();

  // Without the service: accepted, then FAILED with UNAVAILABLE once its timeout passed.
  StopService("calibration");
  ASSERT_TRUE(
      api().CreateCalibrationRun(Ctx().get(), CollectRequest("lonely", 10, 300), &run).ok());
  states = Watch(run.name());
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back().state(), v1::CalibrationRun::FAILED);
  EXPECT_EQ(states.back().error_code(), static_cast<int>(StatusCode::UNAVAILABLE))
      << states.back().error_message();
}

TEST_F(GatewayFlow, GatewayAndCalibrationRestartsAgreeOnTheCurrentCalibration) {
  StartGatewayProcess();
  StartCalibration();
  CreateScenarioReferences();
  FeedWholeSession();

  // Two window runs: A (paper), then B (paper with range bias): B is current.
  v1::CalibrationRun run;
  ASSERT_TRUE(CreateRun(WindowRequest("tracker-1", v1::ATTITUDE_MODEL_PAPER), &run).ok());
  auto states = Watch(run.name());
  ASSERT_EQ(states.back().state(), v1::CalibrationRun::SUCCEEDED) << states.back().error_message();
  const std::string a = states.back().calibration();
  ASSERT_TRUE(Eventually([&] { return Current("tracker-1").name() == a; }));
  ASSERT_TRUE(
      CreateRun(WindowRequest("tracker-1", v1::ATTITUDE_MODEL_PAPER, {"+range_bias_m"}), &run)
          .ok());
  states = Watch(run.name());
  ASSERT_EQ(states.back().state(), v1::CalibrationRun::SUCCEEDED) << states.back().error_message();
  const std::string b = states.back().calibration();
  ASSERT_NE(a, b);
  ASSERT_TRUE(Eventually([&] { return Current("tracker-1").name() == b; }));
  const std::int64_t b_version = Current("tracker-1").version();

  // Roll back to A: it comes back as current under a new version.
  v1::ActivateCalibrationRequest activate;
  activate.set_name(a);
  v1::Calibration activated;
  const grpc::Status status = api().ActivateCalibration(Ctx(15s).get(), activate, &activated);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(activated.name(), a);
  EXPECT_TRUE(activated.active());
  EXPECT_GT(activated.version(), b_version);
  const std::int64_t a_version = activated.version();

  // History, newest first, over pages of one.
  std::vector<std::pair<std::string, std::int64_t>> history;
  v1::ListCalibrationsRequest list;
  list.set_parent("trackers/tracker-1");
  list.set_page_size(1);
  for (;;) {
    v1::ListCalibrationsResponse page;
    ASSERT_TRUE(api().ListCalibrations(Ctx().get(), list, &page).ok());
    for (const auto& c : page.calibrations()) history.emplace_back(c.name(), c.version());
    if (page.next_page_token().empty()) break;
    list.set_page_token(page.next_page_token());
  }
  ASSERT_EQ(history.size(), 3u);
  EXPECT_EQ(history[0], std::make_pair(a, a_version));
  EXPECT_EQ(history[1], std::make_pair(b, b_version));
  EXPECT_EQ(history[2].first, a);

  auto agree = [&](const char* when) {
    v1::Calibration current;
    EXPECT_TRUE(Eventually([&] {
      current = Current("tracker-1");
      return current.name() == a && current.version() == a_version;
    })) << when
        << ": " << current.name() << " v" << current.version();
  };
  // The gateway restarts: its store and the transient-local topic agree.
  StopGatewayProcess();
  StartGatewayProcess();
  agree("after a gateway restart");
  // The calibration service restarts and republishes its current set.
  StopService("calibration");
  StartCalibration();
  agree("after a calibration restart");
  // Both down, the service first up again, then the gateway (which learns it from the topic
  // and its own store).
  StopGatewayProcess(SIGKILL);
  StopService("calibration");
  StartCalibration();
  StartGatewayProcess();
  agree("after both restarted");
  v1::GetTrackerRequest get;
  get.set_name("trackers/tracker-1");
  v1::Tracker tracker;
  ASSERT_TRUE(api().GetTracker(Ctx().get(), get, &tracker).ok());
  EXPECT_EQ(tracker.current_calibration(), a);
  EXPECT_EQ(tracker.current_calibration_version(), a_version);

  // Activation without a calibration service: UNAVAILABLE.
  StopService("calibration");
  activate.set_name(b);
  ASSERT_TRUE(Eventually([&] {
    return api().ActivateCalibration(Ctx().get(), activate, &activated).error_code() ==
           StatusCode::UNAVAILABLE;
  }));
}

TEST_F(GatewayFlow, RunInProgressSurvivesAGatewayRestart) {
  StartGatewayProcess();
  StartCalibration();
  CreateScenarioReferences();
  v1::CalibrationRun run;
  ASSERT_TRUE(CreateRun(CollectRequest("tracker-1", 30, 30000), &run).ok());
  // Killed right after acknowledging: the run row was committed.
  StopGatewayProcess(SIGKILL);
  StartGatewayProcess();
  v1::GetCalibrationRunRequest get;
  get.set_name(run.name());
  v1::CalibrationRun stored;
  ASSERT_TRUE(api().GetCalibrationRun(Ctx().get(), get, &stored).ok());
  EXPECT_TRUE(stored.state() == v1::CalibrationRun::PENDING ||
              stored.state() == v1::CalibrationRun::COLLECTING)
      << stored.DebugString();
  std::vector<v1::CalibrationRun> states;
  std::thread watcher([&] { states = Watch(run.name(), 40s); });
  StartIngest("10");
  watcher.join();
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back().state(), v1::CalibrationRun::SUCCEEDED) << states.back().error_message();
  ChildProcess& ingest = *services_["ingest"];
  EXPECT_EQ(ingest.Stop(), 0);
  services_["ingest"].reset();
}

}  // namespace
}  // namespace ldst::gateway_test
