// Tracker partitions (bus/tracker_partition.hpp): their names, which tracker a writer's
// partitions bind it to, sites that could collide refused, and over real DDS on loopback: a
// per-tracker topic's reader gets the site's and every tracker partition's writers of its own
// site only, each sample with the tracker its writer is bound to.

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "bus/bus.hpp"
#include "bus_test_env.hpp"

namespace ldst::bus {
namespace {

using namespace std::chrono_literals;
using testing::UniqueTopic;

TEST(TrackerPartition, NamesAndPattern) {
  EXPECT_EQ(TrackerPartition("site-1", "T1"), "site-1.trk.T1");
  EXPECT_EQ(TrackerPartition("", "T1"), "trk.T1");
  EXPECT_EQ(TrackerPartitionPattern("site-1"), "site-1.trk.*");
  EXPECT_EQ(TrackerPartitionPattern(""), "trk.*");
  EXPECT_EQ(TrackerPartitionFor("a.b", "tracker-1.x").value(), "a.b.trk.tracker-1.x");
  EXPECT_EQ(TrackerPartitionFor("s", "").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(TrackerPartitionFor("s", "T*").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(TrackerPartitionFor("s", std::string(64, 'x')).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_TRUE(TrackerPartitionFor("s", std::string(63, 'x')).ok());
  EXPECT_EQ(TrackerPartitionFor("a.trk", "T").status().code(), StatusCode::kInvalidArgument);
  const Status bad = ValidateTrackerId("a b");
  EXPECT_NE(bad.message().find("tracker_id"), std::string::npos) << bad.message();
}

TEST(TrackerPartition, ASiteHasNoTrkElement) {
  for (const char* bad : {"trk", "trk.a", "a.trk", "a.trk.b"}) {
    EXPECT_EQ(ValidateSite(bad).code(), StatusCode::kInvalidArgument) << bad;
  }
  for (const char* good : {"", "trkx", "my-trk", "a.trks.b", "xtrk.a"}) {
    EXPECT_TRUE(ValidateSite(good).ok()) << good;
  }
}

TEST(TrackerPartition, WhichTrackerAWritersPartitionsBindItTo) {
  using V = std::vector<std::string>;
  EXPECT_EQ(TrackerOfPartitions("s", V{"s"}).value(), "");  // the site's: unbound
  EXPECT_EQ(TrackerOfPartitions("", V{""}).value(), "");
  EXPECT_EQ(TrackerOfPartitions("", V{}).value(), "");
  EXPECT_EQ(TrackerOfPartitions("s", V{"s.trk.T1"}).value(), "T1");
  EXPECT_EQ(TrackerOfPartitions("", V{"trk.a.trk.b"}).value(), "a.trk.b");
  for (const V& bad : {V{"s.trk.*"}, V{"s.trk."}, V{"s.trk.T1", "s.trk.T2"}, V{"s", "s.trk.T1"},
                       V{"other.trk.T1"}, V{"trk.T1"}, V{"*"}, V{""}, V{"s.trk.a b"}}) {
    const Result<std::string> r = TrackerOfPartitions("s", bad);
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << (bad.empty() ? "" : bad[0]);
  }
}

Participant Join(const std::string& site) {
  Result<Participant> p = Participant::Create(DDS_DOMAIN_DEFAULT, site);
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  return std::move(p).value();
}

ldst_Observation Labelled(const char* tracker) {
  ldst_Observation o{};
  EXPECT_TRUE(CopyToFixed(o.tracker_id, tracker).ok());
  return o;
}

TEST(TrackerPartition, ReadersGetEveryTrackerOfTheirSiteWithItsBinding) {
  const std::string name = UniqueTopic("TrackerObservation");
  Participant site = Join("site-1");
  Participant other = Join("site-2");
  Participant none = Join("");
  auto topic = Topic<ldst_Observation>::Create(site, name);
  auto other_topic = Topic<ldst_Observation>::Create(other, name);
  auto none_topic = Topic<ldst_Observation>::Create(none, name);
  ASSERT_TRUE(topic.ok() && other_topic.ok() && none_topic.ok());
  auto t1 = Writer<ldst_Observation>::Create(site, *topic, "T1");
  auto t2 = Writer<ldst_Observation>::Create(site, *topic, "T2");
  auto unbound = Writer<ldst_Observation>::Create(site, *topic);
  auto foreign = Writer<ldst_Observation>::Create(other, *other_topic, "T1");
  auto reader = Reader<ldst_Observation>::Create(site, *topic);
  auto unsited = Reader<ldst_Observation>::Create(none, *none_topic);
  ASSERT_TRUE(t1.ok() && t2.ok() && unbound.ok() && foreign.ok() && reader.ok() && unsited.ok());
  ASSERT_TRUE(reader->WaitForWriters(3, 10s).ok());
  ASSERT_TRUE(t1->Write(Labelled("T1")).ok());
  ASSERT_TRUE(t2->Write(Labelled("T1")).ok());  // T1's id from T2's partition
  ASSERT_TRUE(unbound->Write(Labelled("T9")).ok());
  ASSERT_TRUE(foreign->Write(Labelled("T1")).ok());

  WriterTrackers writers(site.site());
  std::vector<std::string> bindings;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (bindings.size() < 3 && std::chrono::steady_clock::now() < deadline) {
    auto taken = reader->TakeFromWriters(&writers);
    ASSERT_TRUE(taken.ok()) << taken.status().ToString();
    for (const auto& [sample, tracker] : *taken) {
      ASSERT_TRUE(tracker.ok()) << tracker.status().ToString();
      bindings.push_back(std::string(ViewFixed(sample.tracker_id)) + "@" + *tracker);
    }
    std::this_thread::sleep_for(5ms);
  }
  std::sort(bindings.begin(), bindings.end());
  EXPECT_EQ(bindings, (std::vector<std::string>{"T1@T1", "T1@T2", "T9@"}));
  EXPECT_EQ(writers.cached(), 3u);
  // Another site's tracker partition, and the unsited pattern "trk.*", match nothing here.
  EXPECT_EQ(reader->MatchedWriters().value(), 3u);
  EXPECT_EQ(unsited->MatchedWriters().value(), 0u);
  EXPECT_TRUE(unsited->Take().value().empty());
}

}  // namespace
}  // namespace ldst::bus
