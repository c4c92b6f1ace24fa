// Calibration health end to end (issue 24): the real ldst-calibration and ldst-gateway on a
// loopback DDS domain. The tracker is calibrated through the API from a simulated session
// (sim/knock_scenario.hpp); its live reference sightings then go on the bus, undisturbed and then
// after a 0.25 deg knock of the LDS mount. GetTracker says degraded = false before the knock and
// degraded = true with ldst-calibration's reason after it, until that process stops sending
// heartbeats.

#include <thread>

#include "gateway_flow_fixture.hpp"
#include "messages/messages.hpp"
#include "sim/knock_scenario.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {
namespace {

TEST_F(GatewayFlow, KnockedMountShowsTheTrackerDegraded) {
  StartGatewayProcess();
  StartCalibration();
  const std::string tracker = "knocked-" + std::to_string(::getpid());
  sim::KnockSettings settings = sim::DefaultKnockSettings(Param::kGamma, 0.25);
  settings.base.tracker_id = tracker;
  settings.before_s = 20.0;
  settings.after_s = 10.0;
  const sim::KnockRun run = sim::SimulateKnock(settings, 9).value();
  for (const ReferencePoint& r : run.references) {
    v1::ReferencePoint created;
    const grpc::Status status =
        api().CreateReferencePoint(Ctx().get(), ReferencePointRequest(r), &created);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }

  // The calibration service has the catalog (the gateway publishes it) before any sighting.
  ASSERT_TRUE(Eventually([&] {
    for (const auto& s : Drain(*status_reader_)) {
      if (bus::ViewFixed(s.process_kind) != "calibration") continue;
      for (const ldst_Counter& c : bus::ViewSequence(s.counters))
        if (bus::ViewFixed(c.name) == "catalog_updates" && c.value >= run.references.size())
          return true;
    }
    return false;
  })) << services_["calibration"]->Stderr();

  TestBus bus(domain_);
  auto topic = bus.Topic<ldst_Observation>();
  auto writer = bus::Writer<ldst_Observation>::Create(bus.participant, topic).value();
  ASSERT_TRUE(writer.WaitForReaders(2, 15s).ok());  // the gateway's and the calibration's
  const std::int64_t start_ns = NowNs() - 600'000'000'000LL;
  std::uint64_t sequence = 0;
  auto publish = [&](const std::vector<Observation>& all, std::size_t first, std::size_t end) {
    for (std::size_t i = first; i < end; ++i) {
      ldst_Observation idl;
      ASSERT_TRUE(msg::ObservationToIdl(all[i], ++sequence, &idl,
                                        start_ns + std::llround(all[i].stamp_s * 1e9))
                      .ok());
      ASSERT_TRUE(writer.Write(idl).ok());
    }
    ASSERT_TRUE(writer.WaitForAcks(15s).ok());
  };
  publish(run.calibration, 0, run.calibration.size());
  v1::CalibrationRun created;
  ASSERT_TRUE(CreateRun(WindowRequest(tracker, v1::ATTITUDE_MODEL_TILT), &created).ok());
  const std::vector<v1::CalibrationRun> states = Watch(created.name(), 30s);
  ASSERT_FALSE(states.empty());
  ASSERT_EQ(states.back().state(), v1::CalibrationRun::SUCCEEDED)
      << states.back().error_message() << "\n"
      << services_["calibration"]->Stderr();

  v1::GetTrackerRequest get;
  get.set_name("trackers/" + tracker);
  v1::Tracker t;
  publish(run.live, 0, run.knock_index);
  ASSERT_TRUE(Eventually([&] {
    return api().GetTracker(Ctx().get(), get, &t).ok() && !t.current_calibration().empty();
  })) << t.DebugString();
  // Two heartbeats (the service's period is 1 s) after the undisturbed sightings: still healthy.
  std::this_thread::sleep_for(2500ms);
  ASSERT_TRUE(api().GetTracker(Ctx().get(), get, &t).ok());
  EXPECT_FALSE(t.degraded()) << t.DebugString();
  EXPECT_EQ(t.degraded_reasons_size(), 0);

  publish(run.live, run.knock_index, run.live.size());
  ASSERT_TRUE(Eventually([&] {
    return api().GetTracker(Ctx().get(), get, &t).ok() && t.degraded();
  })) << t.DebugString()
      << "\n"
      << services_["calibration"]->Stderr();
  ASSERT_EQ(t.degraded_reasons_size(), 1);
  EXPECT_EQ(t.degraded_reasons(0).rfind("calibration: calibration health:", 0), 0u)
      << t.degraded_reasons(0);
  EXPECT_NE(t.degraded_reasons(0).find(
                t.current_calibration().substr(t.current_calibration().rfind('/') + 1)),
            std::string::npos)
      << t.degraded_reasons(0) << " should name " << t.current_calibration();

  // The calibration service killed while it lists the tracker: without its heartbeats the
  // listing goes stale (kDegradedStaleNs, 10 s) and the tracker is no longer degraded.
  services_["calibration"]->Stop(SIGKILL);
  services_["calibration"].reset();
  ASSERT_TRUE(
      Eventually([&] { return api().GetTracker(Ctx().get(), get, &t).ok() && !t.degraded(); }, 20s))
      << t.DebugString();
  EXPECT_EQ(t.degraded_reasons_size(), 0);
}

}  // namespace
}  // namespace ldst::gateway_test
