// gateway::Store on a real SQLite file (positions, runs, gaps, audit records, a full disk), and
// the request helpers (page tokens, names, params). Schema and migrations:
// gateway_store_schema_test.cpp.
#include <functional>
#include <set>

#include <gtest/gtest.h>

#include "bus/strings.hpp"
#include "gateway/api_util.hpp"
#include "gateway/convert.hpp"
#include "store_test_fixture.hpp"

namespace ldst::gateway {
namespace {

TEST_F(StoreTest, KeysetPagesSplitEqualStampsWithoutDuplicatesOrGaps) {
  auto store = Open();
  // 7 positions share each stamp: page boundaries fall inside runs of equal stamps.
  for (std::uint64_t i = 0; i < 700; ++i)
    store->EnqueuePosition(P("t", i % 2 ? "A" : "B", 1000 + static_cast<std::int64_t>(i / 7), i));
  store->EnqueuePosition(P("other", "A", 1000, 9999));
  store->Flush();
  PositionQuery q;
  q.tracker_id = "t";
  int pages = 0;
  const std::vector<PositionRow> rows = All(*store, q, 50, &pages);
  ASSERT_EQ(rows.size(), 700u);
  EXPECT_EQ(pages, 15);  // 14 full pages and an empty one
  std::set<std::uint64_t> seen;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    seen.insert(rows[i].position.observation_sequence);
    if (i > 0) {
      EXPECT_TRUE(rows[i - 1].position.stamp_ns < rows[i].position.stamp_ns ||
                  (rows[i - 1].position.stamp_ns == rows[i].position.stamp_ns &&
                   rows[i - 1].id < rows[i].id));
    }
  }
  EXPECT_EQ(seen.size(), 700u);
  EXPECT_DOUBLE_EQ(rows[0].position.cov_enu_m2(1, 1), 2.5);
  EXPECT_DOUBLE_EQ(rows[0].position.cov_enu_m2(0, 2), 0.5);
  EXPECT_DOUBLE_EQ(rows[0].position.cov_enu_m2(2, 0), 0.0);
  q.target_id = "A";
  q.start_ns = 1010;
  q.end_ns = 1020;  // [1010, 1020): stamps 1010..1019, 7 each, half of them target A
  const std::vector<PositionRow> range = All(*store, q, 4, &pages);
  EXPECT_EQ(range.size(), 35u);
  for (const auto& r : range) {
    EXPECT_EQ(r.position.target_id, "A");
    EXPECT_GE(r.position.stamp_ns, 1010);
    EXPECT_LT(r.position.stamp_ns, 1020);
  }
  EXPECT_EQ(store->StoredPositions("t"), 700u);
  EXPECT_EQ(store->StoredPositions("other"), 1u);
}

TEST_F(StoreTest, RetentionByRowsAndAgeKeepsCountsExact) {
  options_.retention.max_rows = 300;
  options_.retention.max_age_s = 3600;
  auto store = Open();
  const std::int64_t now = msg::NowNs();
  for (std::uint64_t i = 0; i < 100; ++i)
    store->EnqueuePosition(
        P("old", "X", now - 7200'000'000'000LL + static_cast<std::int64_t>(i), i));
  for (std::uint64_t i = 0; i < 500; ++i)
    store->EnqueuePosition(P(i % 2 ? "a" : "b", "X", now + static_cast<std::int64_t>(i), i));
  ASSERT_TRUE(store->PruneNow().ok());
  EXPECT_EQ(store->total_positions(), 300);
  EXPECT_EQ(store->StoredPositions("old"), 0u);
  EXPECT_EQ(store->StoredPositions("a") + store->StoredPositions("b"), 300u);
  PositionQuery q;
  q.tracker_id = "a";
  int pages = 0;
  const auto kept = All(*store, q, 1000, &pages);
  EXPECT_EQ(kept.size(), store->StoredPositions("a"));
  EXPECT_EQ(kept.front().position.observation_sequence, 201u);  // the oldest went first
  // Counts survive a reopen.
  store->Close();
  store.reset();
  options_.retention = {};
  store = Open();
  EXPECT_EQ(store->total_positions(), 300);
  EXPECT_EQ(store->StoredPositions("a"), kept.size());
}

TEST_F(StoreTest, QueueBoundDropsAndCounts) {
  options_.flush_rows = 10;
  options_.queue_max_rows = 10;
  options_.flush_interval_ms = 60000;
  auto store = Open();
  std::vector<PositionRecord> batch;
  for (std::uint64_t i = 0; i < 25; ++i) batch.push_back(P("q", "X", 1, i));
  const std::size_t accepted = store->EnqueuePositions(&batch);
  EXPECT_LE(accepted, 10u);
  EXPECT_EQ(batch.size(), 25u - accepted);  // the dropped ones stay with the caller
  EXPECT_EQ(counters_.Value("positions_store_dropped"), 25u - accepted);
  store->Flush();
  EXPECT_EQ(store->total_positions(), static_cast<std::int64_t>(accepted));
}

TEST_F(StoreTest, EachPositionIsStoredOnce) {
  {
    auto store = Open();
    std::vector<PositionRecord> batch;
    for (std::uint64_t i = 1; i <= 50; ++i) batch.push_back(P("t", "A", 1000 + i, i));
    std::vector<PositionRecord> replay = batch;
    PositionRecord recalibrated = batch[0];  // the same observation with another calibration
    recalibrated.calibration_id = "cal-2";
    recalibrated.calibration_version = 2;
    replay.push_back(recalibrated);
    store->EnqueuePositions(&batch);
    store->Flush();
    store->EnqueuePositions(&replay);  // a replay after a restart: the same rows again
    store->Flush();
    EXPECT_EQ(store->StoredPositions("t"), 51u);
    EXPECT_EQ(store->total_positions(), 51);
    EXPECT_EQ(counters_.Value("positions_stored"), 51u);
    EXPECT_EQ(counters_.Value("positions_duplicate"), 50u);
  }
}

TEST_F(StoreTest, AuditRecordsArePagedNewestFirstAndAVersion2FileIsMigrated) {
  {
    auto store = Open();
    for (int i = 0; i < 5; ++i) {
      AuditRecordRow row;
      row.identity = "user-" + std::to_string(i);
      row.identity_source = "token";
      row.role = "admin";
      row.method = "DeleteReferencePoint";
      row.resource = "referencePoints/R" + std::to_string(i);
      row.status_code = i == 3 ? 7 : 0;
      row.status_message = i == 3 ? "denied" : "";
      ASSERT_TRUE(store->AppendAuditRecord(&row).ok());
      EXPECT_GT(row.id, 0);
      EXPECT_GT(row.time_ns, 0);  // filled in
    }
    EXPECT_EQ(counters_.Value("audit_records"), 5u);
    const std::vector<AuditRecordRow> first = store->ListAuditRecords(0, 2).value();
    ASSERT_EQ(first.size(), 2u);
    EXPECT_EQ(first[0].identity, "user-4");
    EXPECT_EQ(first[1].identity, "user-3");
    EXPECT_EQ(first[1].status_code, 7);
    EXPECT_EQ(first[1].status_message, "denied");
    const std::vector<AuditRecordRow> rest = store->ListAuditRecords(first[1].id, 10).value();
    ASSERT_EQ(rest.size(), 3u);
    EXPECT_EQ(rest[0].identity, "user-2");
    EXPECT_EQ(rest[2].resource, "referencePoints/R0");
  }
  // Version 2: no audit, network run or pending gap table.
  options_.path = (dir_ / "v2.db").string();
  WriteV5File(
      "DROP TABLE audit_records; DROP TABLE network_calibration_runs; DROP TABLE pending_gaps; "
      "PRAGMA user_version = 2");
  auto store = Open();
  ASSERT_NE(store, nullptr);
  EXPECT_TRUE(store->ListAuditRecords(0, 10).value().empty());
  AuditRecordRow row;
  row.method = "CreateReferencePoint";
  ASSERT_TRUE(store->AppendAuditRecord(&row).ok());
  EXPECT_EQ(store->ListAuditRecords(0, 10).value().size(), 1u);
}

TEST_F(StoreTest, NetworkRunsAreStoredApartListedNewestFirstAndAVersion3FileIsMigrated) {
  // A version-3 file (no network run or pending gap table), its runs deleted.
  WriteV5File(
      "DELETE FROM calibration_runs; DROP TABLE network_calibration_runs; DROP TABLE "
      "pending_gaps; PRAGMA user_version = 3");
  auto store = Open();
  ASSERT_NE(store, nullptr);
  for (int i = 0; i < 3; ++i) {
    RunRow row;
    row.run_id = "netrun-" + std::to_string(i);
    row.kind = RunKind::kNetwork;
    row.trackers = {"a", "b", "c" + std::to_string(i)};
    row.collect_count = 40;
    row.create_ns = row.update_ns = 1000 + i;
    ASSERT_TRUE(store->InsertRun(&row).ok());
  }
  RunRow single;
  single.run_id = "run-single";
  single.tracker_id = "a";
  ASSERT_TRUE(store->InsertRun(&single).ok());
  RunRow done = store->GetRun("netrun-1", RunKind::kNetwork).value().value();
  EXPECT_EQ(done.trackers, (std::vector<std::string>{"a", "b", "c1"}));
  EXPECT_TRUE(done.tracker_id.empty());
  done.state = RunState::kSucceeded;
  v1::NetworkCalibrationRun result;
  result.set_report("ok");
  result.add_results()->set_calibration_version(3);
  done.network_result_pb = result.SerializeAsString();
  ASSERT_TRUE(store->UpdateRun(done).ok());
  EXPECT_FALSE(store->GetRun("netrun-1").value().has_value());  // not a single run
  EXPECT_FALSE(store->GetRun("run-single", RunKind::kNetwork).value().has_value());
  const std::vector<RunRow> first = store->ListNetworkRuns(0, 2).value();
  ASSERT_EQ(first.size(), 2u);
  EXPECT_EQ(first[0].run_id, "netrun-2");
  EXPECT_EQ(first[1].state, RunState::kSucceeded);
  EXPECT_EQ(first[1].network_result_pb, done.network_result_pb);
  EXPECT_EQ(ToNetworkProto(first[1]).results(0).calibration_version(), 3);
  EXPECT_EQ(store->ListNetworkRuns(first[1].seq, 10).value().size(), 1u);
  EXPECT_EQ(store->ListRuns("", 0, 10).value().size(), 1u);  // the single run only
  EXPECT_EQ(store->ActiveRuns().value().size(), 3u);         // 2 network + 1 single
}

TEST_F(StoreTest, AGapPastTheReplayIsRecordedOnceWithItsSpan) {
  auto store = Open();
  const auto now = GapDetector::Clock::now();
  auto chain = [&](GapDetector& gaps, std::uint64_t first, std::uint64_t last,
                   std::uint64_t previous) {
    QueueChain(*store, gaps, first, last, previous, now);
  };
  {
    GapDetector gaps(std::chrono::milliseconds(0));
    chain(gaps, 1, 10, 0);  // the publisher's first position: no predecessor
    EXPECT_TRUE(gaps.Check(*store, now).value().empty());
  }
  {  // A gateway restart whose replay starts at 21: 11..20 were never stored.
    GapDetector gaps(std::chrono::milliseconds(0));
    chain(gaps, 21, 30, 20);
    const std::vector<PositionGapRow> found = gaps.Check(*store, now).value();
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].tracker_id, "t");
    EXPECT_EQ(found[0].start_ns, 10000);
    EXPECT_EQ(found[0].end_ns, 21000);
    EXPECT_EQ(found[0].last_stored_sequence, 10u);
    EXPECT_EQ(found[0].next_sequence, 21u);
    EXPECT_EQ(found[0].lost_sequence, 20u);
    EXPECT_TRUE(gaps.Check(*store, now).value().empty());  // recorded once
  }
  {  // A restart within the window: the replay's first predecessor is stored, no gap.
    GapDetector gaps(std::chrono::milliseconds(0));
    chain(gaps, 31, 40, 30);
    EXPECT_TRUE(gaps.Check(*store, now).value().empty());
  }
  {  // A predecessor that arrives late (another target's take) is no gap either.
    GapDetector gaps(std::chrono::hours(1));
    chain(gaps, 42, 45, 41);
    chain(gaps, 41, 41, 40);
    EXPECT_TRUE(gaps.Check(*store, now + std::chrono::hours(2)).value().empty());
  }
  EXPECT_EQ(store->Gaps("t"), 1u);
  EXPECT_EQ(counters_.Value("position_gaps"), 1u);
  const std::vector<PositionGapRow> listed = store->ListGaps("", 0, 10).value();
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0].lost_sequence, 20u);
  EXPECT_TRUE(store->ListGaps("t", listed[0].id, 10).value().empty());
  store->Close();
  store.reset();
  EXPECT_EQ(Open()->Gaps("t"), 1u);  // counted again at open
  // Nothing is left pending: each predecessor came, was found stored, or became the gap.
  EXPECT_TRUE(Open()->LoadPendingGaps().value().empty());
}

TEST_F(StoreTest, AGapPendingWhenTheGatewayIsKilledIsRecordedAfterItsRestart) {
  const auto now = GapDetector::Clock::now();
  auto store = Open();
  auto queue = [&](GapDetector& gaps, std::uint64_t first, std::uint64_t last,
                   std::uint64_t previous) {
    QueueChain(*store, gaps, first, last, previous, now);
  };
  {  // 11 never arrives; the gateway dies before the settle time is up (no Check).
    GapDetector gaps(std::chrono::hours(1));
    queue(gaps, 1, 10, 0);
    queue(gaps, 12, 20, 11);
    // A predecessor that arrives later in the same run leaves no pending row behind.
    queue(gaps, 32, 35, 31);
    queue(gaps, 31, 31, 30);
    EXPECT_TRUE(gaps.Check(*store, now).value().empty());  // 11 not due yet
  }
  // Pending when killed: 11 (named by 12), and 30 (named by 31; 21..29 were never sent here,
  // so 30 is lost too). A row of a position that was never stored itself (killed before the
  // writer took it): the replay after the restart bounds that hole, not this row.
  ASSERT_TRUE(store->SavePendingGaps({PendingGapRow{"t", 40, 41, 41000}}).ok());
  const auto pending = [&] {
    Result<std::vector<PendingGapRow>> rows = store->LoadPendingGaps();
    EXPECT_TRUE(rows.ok()) << rows.status().ToString();
    std::set<std::uint64_t> lost;
    if (rows.ok())
      for (const PendingGapRow& row : *rows) lost.insert(row.lost_sequence);
    return lost;
  };
  EXPECT_EQ(pending(), (std::set<std::uint64_t>{11, 30, 40}));
  store->Close();
  store = Open();  // the restart
  ASSERT_NE(store, nullptr);
  GapDetector gaps(std::chrono::milliseconds(0));
  ASSERT_TRUE(gaps.Load(*store, now).ok());
  const std::vector<PositionGapRow> found = gaps.Check(*store, now).value();
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].lost_sequence, 11u);
  EXPECT_EQ(found[0].last_stored_sequence, 10u);
  EXPECT_EQ(found[0].next_sequence, 12u);
  EXPECT_EQ(found[0].start_ns, 10000);
  EXPECT_EQ(found[0].end_ns, 12000);
  EXPECT_EQ(found[1].lost_sequence, 30u);
  EXPECT_EQ(found[1].last_stored_sequence, 20u);
  EXPECT_EQ(found[1].next_sequence, 31u);
  EXPECT_TRUE(pending().empty());
  EXPECT_TRUE(gaps.Check(*store, now).value().empty());  // recorded once
  EXPECT_EQ(store->Gaps("t"), 2u);
}

TEST_F(StoreTest, DiskFullIsSetByEveryWriteThatFailsOnItAndClearedByTheNextThatSucceeds) {
  RunRow run;
  run.run_id = "run-1";
  run.tracker_id = "t";
  {
    auto store = Open();
    ASSERT_TRUE(store->InsertRun(&run).ok());
  }
  // The file capped a few pages above what it holds now: a big row cannot fit.
  options_.max_pages = FileInt("PRAGMA page_count") + 4;
  auto store = Open();
  ASSERT_NE(store, nullptr);
  const std::string big(256 * 1024, 'x');
  msg::PublishedCalibration calibration;
  calibration.calibration.tracker_id = "t";
  calibration.calibration.calibration_id = "cal-big";
  calibration.report_json = big;
  AuditRecordRow audit;
  audit.status_message = big;
  RunRow big_run = run;
  big_run.result_json = big;
  RunRow new_run;
  new_run.run_id = "run-2";
  new_run.tracker_id = "t";
  new_run.error_message = big;
  PositionGapRow gap;
  gap.tracker_id = big;
  const std::vector<std::pair<std::string, std::function<bool()>>> failing = {
      {"InsertReferencePoint",
       [&] {
         return store->InsertReferencePoint({big, 1, 2, 3, 0.5, 42}).ok();
       }},
      {"RecordCalibration", [&] { return store->RecordCalibration(calibration, 1).ok(); }},
      {"InsertRun", [&] { return store->InsertRun(&new_run).ok(); }},
      {"UpdateRun", [&] { return store->UpdateRun(big_run).ok(); }},
      {"AppendAuditRecord", [&] { return store->AppendAuditRecord(&audit).ok(); }},
      {"RecordGap", [&] { return store->RecordGap(&gap).ok(); }},
      {"SavePendingGaps",
       [&] {
         return store->SavePendingGaps({{big, 1, 2, 3}}).ok();
       }},
      {"a position batch",
       [&] {
         std::vector<PositionRecord> batch;
         for (std::uint64_t i = 0; i < 4000; ++i) batch.push_back(P("t", "A", 1000, i));
         store->EnqueuePositions(&batch);
         store->Flush();
         return store->StoredPositions("t") > 0;
       }},
  };
  int turn = 0;
  for (const auto& [what, write] : failing) {
    EXPECT_FALSE(write()) << what << " fitted";
    EXPECT_TRUE(store->disk_full()) << what;
    // Reads go on; a write that fits clears the flag, whichever write it is.
    EXPECT_TRUE(store->GetRun("run-1").value().has_value());
    run.state = turn++ % 2 ? RunState::kCollecting : RunState::kRunning;
    ASSERT_TRUE(store->UpdateRun(run).ok()) << what;
    EXPECT_FALSE(store->disk_full()) << "after " << what << " and a successful UpdateRun";
  }
  EXPECT_EQ(counters_.Value("positions_store_failed"), 4000u);
  // Every other write that succeeds clears it too.
  const std::vector<std::pair<std::string, std::function<bool()>>> fitting = {
      {"DeleteReferencePoint", [&] { return store->DeleteReferencePoint("none").ok(); }},
      {"DropPendingGaps",
       [&] {
         return store->DropPendingGaps({{"t", 1}}).ok();
       }},
  };
  for (const auto& [what, write] : fitting) {
    ASSERT_FALSE(store->InsertReferencePoint({big, 1, 2, 3, 0.5, 42}).ok());
    ASSERT_TRUE(store->disk_full());
    EXPECT_TRUE(write()) << what;
    EXPECT_FALSE(store->disk_full()) << what;
  }
  // A failure of another kind is no full disk.
  ASSERT_FALSE(store->InsertReferencePoint({big, 1, 2, 3, 0.5, 42}).ok());
  ASSERT_TRUE(store->disk_full());
  RunRow missing;
  missing.run_id = "run-missing";
  missing.tracker_id = "t";
  EXPECT_EQ(store->UpdateRun(missing).code(), StatusCode::kNotFound);
  EXPECT_FALSE(store->disk_full());
}

TEST(ApiUtil, PageTokensAreBoundToListAndFilters) {
  const std::string token = EncodePageToken("targetPositions", "t1|T", {"5", "7", "odd\x1fkey"});
  auto keys = DecodePageToken(token, "targetPositions", "t1|T", 3);
  ASSERT_TRUE(keys.ok()) << keys.status().ToString();
  EXPECT_EQ((*keys)[2], "odd\x1fkey");
  for (const auto& [kind, filter] :
       {std::pair{"calibrations", "t1|T"}, std::pair{"targetPositions", "t2|T"}}) {
    auto bad = DecodePageToken(token, kind, filter, 3);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.status().message().find("page_token"), std::string::npos);
  }
  EXPECT_FALSE(DecodePageToken("%%%", "targetPositions", "t1|T", 3).ok());
  EXPECT_FALSE(
      DecodePageToken(token.substr(0, token.size() / 2), "targetPositions", "t1|T", 3).ok());
  EXPECT_TRUE(DecodePageToken("", "x", "", 2).value().empty());
  EXPECT_FALSE(TokenInt("12a").ok());
  EXPECT_EQ(TokenInt("-12").value(), -12);
}

TEST(ApiUtil, NamesAndParamsNameTheField) {
  EXPECT_EQ(ParseTrackerName("parent", "trackers/t-1").value(), "t-1");
  EXPECT_EQ(ParseTrackerName("parent", "trackers/-", true).value(), "");
  EXPECT_FALSE(ParseTrackerName("parent", "trackers/-").ok());
  EXPECT_FALSE(ParseTrackerName("parent", "trackers/a/b").ok());
  EXPECT_FALSE(ParseTrackerName("parent", "trackers/" + std::string(64, 'x')).ok());
  const auto child =
      ParseTrackerChild("name", "trackers/t/calibrationRuns/run-1", "calibrationRuns").value();
  EXPECT_EQ(child.tracker, "t");
  EXPECT_EQ(child.child, "run-1");
  for (const char* bad : {"trackers/t/calibrationRuns/", "trackers//calibrationRuns/x",
                          "trackers/t/calibrations/x", "trackers/t/calibrationRuns/x/y"}) {
    auto parsed = ParseTrackerChild("name", bad, "calibrationRuns");
    ASSERT_FALSE(parsed.ok()) << bad;
    EXPECT_EQ(parsed.status().message().rfind("name:", 0), 0u) << parsed.status().message();
  }
  EXPECT_EQ(ParseParamList("p", {"psi_e_rad,alpha_rad"}, AttitudeModel::kTilt).value(),
            (std::vector<std::string>{"psi_e_rad", "alpha_rad"}));
  EXPECT_EQ(
      ParseParamList("p", {"+range_bias_m", "-psi_n_rad"}, AttitudeModel::kTilt).value().size(),
      2u);
  // Errors name the field, and the item when one item is wrong ("calibration_run.params[1]").
  for (const std::vector<std::string>& bad :
       std::vector<std::vector<std::string>>{{"nope_rad"},
                                             {"psi_e_rad", "+alpha_rad"},
                                             {"psi_e_rad,"},
                                             {"alpha_rad", "alpha_rad"},
                                             {"-psi_e_rad", "-psi_u_rad", "-alpha_rad"}}) {
    auto parsed = ParseParamList("calibration_run.params", bad, AttitudeModel::kPaper);
    ASSERT_FALSE(parsed.ok());
    EXPECT_EQ(parsed.status().message().rfind("calibration_run.params", 0), 0u)
        << parsed.status().message();
  }
  EXPECT_FALSE(PageSize(-1).ok());
  EXPECT_EQ(PageSize(0).value(), kDefaultPageSize);
  EXPECT_EQ(PageSize(5000).value(), kMaxPageSize);
}

}  // namespace
}  // namespace ldst::gateway
