// common/messages' check of an incoming Observation (the one every subscriber uses), the
// ObservationScreen around it, and common/service's per-tracker counter names.
#include "messages/messages.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "bus/strings.hpp"
#include "messages/observation_screen.hpp"
#include "service/counters.hpp"

namespace ldst {
namespace {

ldst_Observation Good() {
  ldst_Observation o{};
  EXPECT_TRUE(bus::CopyToFixed(o.tracker_id, "tracker-1").ok());
  o.stamp_ns = 1'700'000'000'123'456'789;
  o.lat_deg = 52.0;
  o.lon_deg = 4.5;
  o.height_m = 10.0;
  o.heading_rad = 0.5;
  o.range_m = 250.0;
  o.sigma_position_m = 0.2;
  o.sigma_range_m = 0.005;
  return o;
}

TEST(IncomingObservation, AGoodOneIsConvertedWithItsStamp) {
  Observation parsed;
  ASSERT_TRUE(msg::ValidateIncomingObservation(Good(), &parsed).ok());
  EXPECT_EQ(parsed.tracker_id, "tracker-1");
  EXPECT_DOUBLE_EQ(parsed.stamp_s, 1'700'000'000.123456789);
  EXPECT_EQ(parsed.range_m, 250.0);
}

TEST(IncomingObservation, EachProblemNamesItsField) {
  const struct {
    void (*spoil)(ldst_Observation&);
    const char* field;
  } cases[] = {
      {[](ldst_Observation& o) { o.tracker_id[0] = '\0'; }, "tracker_id: must not be empty"},
      {[](ldst_Observation& o) { o.stamp_ns = 0; }, "stamp_ns = 0: must be > 0"},
      {[](ldst_Observation& o) { o.stamp_ns = -5; }, "stamp_ns = -5: must be > 0"},
      {[](ldst_Observation& o) { o.lat_deg = 95.0; }, "lat_deg = 95:"},
      {[](ldst_Observation& o) { o.range_m = std::nan(""); }, "range_m = nan:"},
      {[](ldst_Observation& o) { o.sigma_range_m = -1.0; }, "sigma_range_m"},
      {[](ldst_Observation& o) { o.lon_deg = 180.5; }, "lon_deg = 180.5: must be in [-180, 180]"},
      {[](ldst_Observation& o) { o.lon_deg = -181.0; }, "lon_deg = -181:"},
      {[](ldst_Observation& o) { o.heading_rad = 6.3; }, "heading_rad = 6.3:"},
      {[](ldst_Observation& o) { o.roll_rad = -3.2; }, "roll_rad = -3.2:"},
      {[](ldst_Observation& o) { o.pitch_rad = std::nan(""); }, "pitch_rad = nan:"},
  };
  for (const auto& c : cases) {
    ldst_Observation o = Good();
    c.spoil(o);
    Observation parsed;
    const Status s = msg::ValidateIncomingObservation(o, &parsed);
    ASSERT_FALSE(s.ok()) << c.field;
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(s.message().find(c.field), std::string::npos) << s.message();
  }
}

TEST(IncomingObservation, TheDomainsEdgesAreAccepted) {
  for (auto set : {+[](ldst_Observation& o) { o.lon_deg = 180.0; },
                   +[](ldst_Observation& o) { o.lon_deg = -180.0; },
                   +[](ldst_Observation& o) { o.heading_rad = -6.28; },
                   +[](ldst_Observation& o) { o.roll_rad = 3.14159; }}) {
    ldst_Observation o = Good();
    set(o);
    Observation parsed;
    EXPECT_TRUE(msg::ValidateIncomingObservation(o, &parsed).ok());
  }
}

// ---- ObservationScreen: allow-list, clock and order ------------------------------------------

constexpr std::int64_t kNow = 1'700'000'100'000'000'000;  // 100 s after Good()'s stamp

ldst_Observation At(std::uint64_t sequence, std::int64_t stamp_ns,
                    const char* tracker = "tracker-1") {
  ldst_Observation o = Good();
  EXPECT_TRUE(bus::CopyToFixed(o.tracker_id, tracker).ok());
  o.sequence = sequence;
  o.stamp_ns = stamp_ns;
  return o;
}

TEST(ObservationScreen, TheWritersTrackerPartitionBindsTheTrackerId) {
  msg::ObservationScreen screen;
  Observation parsed;
  const std::int64_t t = Good().stamp_ns;
  // From tracker-2's partition with tracker-1's id: rejected, naming tracker_id, no state kept.
  msg::Screening other = screen.Check(At(5, t), &parsed, kNow, std::string("tracker-2"));
  EXPECT_EQ(other.field, "tracker_id");
  EXPECT_NE(other.status.message().find("tracker \"tracker-2\"'s partition"), std::string::npos)
      << other.status.message();
  EXPECT_EQ(screen.tracker_count(), 0u);
  // A writer whose partition is unknown (gone, or names no tracker): rejected too.
  const Result<std::string> unknown = NotFound("writer 0x1 is no longer matched");
  msg::Screening gone = screen.Check(At(5, t), &parsed, kNow, unknown);
  EXPECT_EQ(gone.field, "tracker_id");
  EXPECT_NE(gone.status.message().find("no longer matched"), std::string::npos);
  // Its own partition, and the site's (unbound): accepted, in order as before.
  EXPECT_TRUE(screen.Check(At(5, t), &parsed, kNow, std::string("tracker-1")).ok());
  EXPECT_TRUE(screen.Check(At(6, t + 1), &parsed, kNow, std::string()).ok());
  EXPECT_EQ(screen.Check(At(6, t + 1), &parsed, kNow, std::string("tracker-1")).field, "sequence");
}

TEST(ObservationScreen, OrderDuplicatesGapsAndRestarts) {
  msg::ObservationScreen screen;
  Observation parsed;
  const std::int64_t t = Good().stamp_ns;
  ASSERT_TRUE(screen.Check(At(1, t), &parsed, kNow).ok());
  ASSERT_TRUE(screen.Check(At(2, t + 10), &parsed, kNow).ok());
  // The same sample again, and the same sequence with another stamp: duplicates.
  msg::Screening dup = screen.Check(At(2, t + 10), &parsed, kNow);
  EXPECT_EQ(dup.field, "sequence");
  EXPECT_NE(dup.status.message().find("duplicate"), std::string::npos) << dup.status.message();
  EXPECT_EQ(screen.Check(At(2, t), &parsed, kNow).field, "sequence");
  // Sequence up, stamp down: the stamp goes backwards.
  msg::Screening back = screen.Check(At(3, t + 5), &parsed, kNow);
  EXPECT_EQ(back.field, "stamp_ns");
  EXPECT_NE(back.status.message().find("backwards"), std::string::npos);
  // A rejected sample changed nothing: 3 with a later stamp is next, no gap.
  msg::Screening next = screen.Check(At(3, t + 20), &parsed, kNow);
  ASSERT_TRUE(next.ok());
  EXPECT_EQ(next.skipped, 0u);
  // A jump: accepted, the gap counted.
  msg::Screening gap = screen.Check(At(10, t + 30), &parsed, kNow);
  ASSERT_TRUE(gap.ok());
  EXPECT_EQ(gap.skipped, 6u);
  // The writer restarted: sequence 1 again with a newer stamp.
  msg::Screening restart = screen.Check(At(1, t + 40), &parsed, kNow);
  ASSERT_TRUE(restart.ok());
  EXPECT_TRUE(restart.restarted);
  ASSERT_TRUE(screen.Check(At(2, t + 50), &parsed, kNow).ok());
  // A new session that stamps from its own start, before the last stamp: sequence 1 restarts.
  msg::Screening session = screen.Check(At(1, t - 1000), &parsed, kNow);
  ASSERT_TRUE(session.ok()) << session.status.message();
  EXPECT_TRUE(session.restarted);
  // Its first sample again is a duplicate.
  EXPECT_EQ(screen.Check(At(1, t - 1000), &parsed, kNow).field, "sequence");
  // Trackers are independent.
  EXPECT_TRUE(screen.Check(At(1, t, "tracker-2"), &parsed, kNow).ok());
  EXPECT_EQ(screen.tracker_count(), 2u);
}

TEST(ObservationScreen, StampsTooFarAheadOfTheClockAreRejected) {
  msg::ScreenOptions options;
  options.max_future_ns = 5'000'000'000;
  msg::ObservationScreen screen(options);
  Observation parsed;
  EXPECT_TRUE(screen.Check(At(1, kNow + 5'000'000'000), &parsed, kNow).ok());
  const msg::Screening ahead = screen.Check(At(2, kNow + 5'000'000'001), &parsed, kNow);
  EXPECT_EQ(ahead.field, "stamp_ns");
  EXPECT_NE(ahead.status.message().find("ahead of this host's clock"), std::string::npos)
      << ahead.status.message();
}

TEST(ObservationScreen, AllowListAndTrackerCap) {
  msg::ScreenOptions listed;
  listed.trackers = {"tracker-1"};
  msg::ObservationScreen screen(listed);
  Observation parsed;
  EXPECT_TRUE(screen.Check(At(1, Good().stamp_ns), &parsed, kNow).ok());
  const msg::Screening intruder = screen.Check(At(1, Good().stamp_ns, "intruder"), &parsed, kNow);
  EXPECT_EQ(intruder.field, "tracker_id");
  EXPECT_NE(intruder.status.message().find("not in the configured trackers"), std::string::npos);
  EXPECT_EQ(screen.tracker_count(), 1u);

  msg::ScreenOptions capped;
  capped.max_trackers = 2;
  msg::ObservationScreen open(capped);
  EXPECT_TRUE(open.Check(At(1, Good().stamp_ns, "a"), &parsed, kNow).ok());
  EXPECT_TRUE(open.Check(At(1, Good().stamp_ns, "b"), &parsed, kNow).ok());
  EXPECT_EQ(open.Check(At(1, Good().stamp_ns, "c"), &parsed, kNow).field, "tracker_id");
  EXPECT_TRUE(open.Check(At(2, Good().stamp_ns + 1, "a"), &parsed, kNow).ok());  // known: fine
  EXPECT_EQ(open.tracker_count(), 2u);
  // A bad field is named, and the tracker learns nothing from it.
  ldst_Observation bad = At(1, Good().stamp_ns, "tracker-1");
  bad.range_m = -1.0;
  msg::ObservationScreen fresh;
  EXPECT_EQ(fresh.Check(bad, &parsed, kNow).field, "range_m");
  EXPECT_EQ(fresh.tracker_count(), 0u);
}

TEST(TrackerCounterName, TrackerFirstAndBoundedToAnIdlId) {
  EXPECT_EQ(service::TrackerCounterName("tracker-1", "poses_in"), "tracker-1/poses_in");
  const std::string long_id(60, 't');
  EXPECT_EQ(service::TrackerCounterName(long_id, "ab"), long_id + "/ab");  // 63 bytes
  EXPECT_EQ(service::TrackerCounterName(long_id, "abc"), "");              // 64: too long
}

TEST(AttitudeModelOnTheBus, EachModelRoundTripsAndAnUnknownValueNamesTheField) {
  for (AttitudeModel m : {AttitudeModel::kPaper, AttitudeModel::kTilt, AttitudeModel::kEuler})
    EXPECT_EQ(msg::ModelFromIdl(msg::ModelToIdl(m), "model").value(), m) << AttitudeModelName(m);
  EXPECT_EQ(msg::ModelToIdl(AttitudeModel::kEuler), ldst_ATTITUDE_MODEL_EULER);
  const Result<AttitudeModel> bad = msg::ModelFromIdl(static_cast<ldst_AttitudeModel>(3), "model");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(),
            "model: unknown AttitudeModel value 3 (0 paper, 1 tilt, 2 euler)");
}

}  // namespace
}  // namespace ldst
