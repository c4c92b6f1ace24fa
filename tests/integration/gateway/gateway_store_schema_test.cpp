// gateway::Store's file: acknowledged rows survive a reopen, a newer schema is refused, and the
// files of schemas 1, 4 and 5 (a real one: tests/data/gateway/store_v5.sql) are migrated to 7; a
// file of schema 6 has its network results turned into protobuf.
#include <set>

#include <gtest/gtest.h>

#include "gateway/convert.hpp"
#include "store_test_fixture.hpp"

namespace ldst::gateway {
namespace {

TEST_F(StoreTest, RowsAreCommittedOnReturnAndSchemaVersionIsChecked) {
  {
    auto store = Open();
    ASSERT_TRUE(store->InsertReferencePoint({"R1", 1, 2, 3, 0.5, 42}).value());
    EXPECT_FALSE(store->InsertReferencePoint({"R1", 9, 9, 9, 9, 9}).value());
    RunRow run;
    run.run_id = "run-1";
    run.tracker_id = "t";
    run.params = {"+range_bias_m"};
    run.collect_count = 5;
    ASSERT_TRUE(store->InsertRun(&run).ok());
    EXPECT_GT(run.seq, 0);
    EXPECT_FALSE(store->InsertRun(&run).ok());  // same id
    msg::PublishedCalibration c;
    c.calibration.tracker_id = "t";
    c.calibration.calibration_id = "cal-1";
    c.calibration.values(3) = 0.25;
    c.version = 4;
    c.report_json = "{}";
    EXPECT_TRUE(store->RecordCalibration(c, 1).value());
    EXPECT_FALSE(store->RecordCalibration(c, 2).value());  // seen again: ignored
    // No Close(): what was acknowledged is in the file already.
  }
  {
    auto store = Open();
    const auto point = store->GetReferencePoint("R1").value();
    ASSERT_TRUE(point.has_value());
    EXPECT_DOUBLE_EQ(point->sigma_m, 0.5);
    const auto run = store->GetRun("run-1").value();
    ASSERT_TRUE(run.has_value());
    EXPECT_EQ(run->params, std::vector<std::string>{"+range_bias_m"});
    EXPECT_EQ(run->state, RunState::kPending);
    EXPECT_EQ(store->ActiveRuns().value().size(), 1u);
    const auto calibration = store->GetCalibration("t", "cal-1").value();
    ASSERT_TRUE(calibration.has_value());
    EXPECT_EQ(calibration->published.version, 4);
    EXPECT_DOUBLE_EQ(calibration->published.calibration.values(3), 0.25);
    const auto trackers = store->LoadTrackers().value();
    ASSERT_EQ(trackers.size(), 1u);
    EXPECT_EQ(trackers[0].current_calibration_id, "cal-1");
    EXPECT_EQ(trackers[0].current_version, 4);
  }
  {
    auto db = sqlite::Database::Open(options_.path).value();
    ASSERT_TRUE(db.Exec("PRAGMA user_version = 99").ok());
  }
  Result<std::unique_ptr<Store>> future = Store::Open(options_, &counters_, nullptr);
  ASSERT_FALSE(future.ok());
  EXPECT_EQ(future.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(future.status().message().find("schema version 99"), std::string::npos);
}

TEST_F(StoreTest, AVersion1FileIsMigratedItsDuplicatePositionsDropped) {
  // Version 1: no unique index, no gap, audit, network run or pending gap table, no
  // application_id; with a duplicate of position 3 in it.
  WriteV5File(
      "DROP INDEX positions_once; DROP TABLE position_gaps; DROP TABLE audit_records; DROP TABLE "
      "network_calibration_runs; DROP TABLE pending_gaps; INSERT INTO target_positions "
      "(tracker_id, target_id, stamp_ns, lat_deg, lon_deg, height_m, ecef_x_m, ecef_y_m, "
      "ecef_z_m, cov_enu_m2, calibration_id, calibration_version, flags, observation_sequence) "
      "SELECT tracker_id, target_id, stamp_ns, lat_deg, lon_deg, height_m, ecef_x_m, ecef_y_m, "
      "ecef_z_m, cov_enu_m2, calibration_id, calibration_version, flags, observation_sequence "
      "FROM target_positions WHERE observation_sequence = 3; PRAGMA application_id = 0; "
      "PRAGMA user_version = 1");
  ASSERT_EQ(FileInt("SELECT count(*) FROM target_positions"), 7);
  auto store = Open();
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(store->StoredPositions("t1"), 6u);  // the duplicate went
  EXPECT_EQ(store->Gaps("t1"), 0u);
  EXPECT_EQ(store->ListRuns("", 0, 10).value().size(), 4u);
  EXPECT_TRUE(store->ListNetworkRuns(0, 10).value().empty());
  PositionQuery query;
  query.tracker_id = "t1";
  query.target_id = "A";
  PositionRecord again = store->QueryPositions(query).value().at(1).position;
  ASSERT_EQ(again.observation_sequence, 3u);
  std::vector<PositionRecord> replay{again};
  store->EnqueuePositions(&replay);
  store->Flush();
  EXPECT_EQ(store->StoredPositions("t1"), 6u);
  store.reset();
  EXPECT_EQ(FileInt("PRAGMA user_version"), 7);
  EXPECT_EQ(FileInt("PRAGMA application_id"), 0x4C445347);
}

TEST_F(StoreTest, AVersion5FileIsMigratedToOneRunTableWithEveryRowKept) {
  WriteV5File();
  {
    auto store = Open();
    ASSERT_NE(store, nullptr);
    // The single runs keep their seq (so their page tokens still hold), newest first.
    const std::vector<RunRow> single = store->ListRuns("", 0, 10).value();
    ASSERT_EQ(single.size(), 4u);
    std::vector<std::string> ids;
    for (const RunRow& r : single) ids.push_back(r.run_id + "@" + std::to_string(r.seq));
    EXPECT_EQ(ids, (std::vector<std::string>{"run-a4@4", "run-a3@3", "run-a2@2", "run-a1@1"}));
    const RunRow& a1 = single[3];
    EXPECT_EQ(a1.tracker_id, "t1");
    EXPECT_TRUE(a1.trackers.empty());
    EXPECT_EQ(a1.state, RunState::kSucceeded);
    EXPECT_EQ(a1.calibration_id, "cal-1");
    EXPECT_EQ(a1.result_json, "{\"calibrationId\": \"cal-1\"}");
    EXPECT_EQ(a1.params, (std::vector<std::string>{"+range_bias_m", "-psi_n_rad"}));
    EXPECT_EQ(a1.collect_count, 40u);
    EXPECT_EQ(a1.timeout_ms, 60000u);
    EXPECT_EQ(a1.sightings_collected, 12u);
    EXPECT_EQ(a1.sightings_needed, 40u);
    EXPECT_EQ(a1.create_ns, 1700000001000000000);
    EXPECT_EQ(a1.update_ns, 1700000001000000005);
    EXPECT_EQ(single[1].state, RunState::kFailed);
    EXPECT_EQ(single[1].error_code, 4);
    EXPECT_EQ(single[1].error_message, "deadline: 12 of 40 sightings");
    EXPECT_EQ(store->ListRuns("t1", 0, 10).value().size(), 2u);
    // The network runs follow them, in their order, with their trackers.
    const std::vector<RunRow> network = store->ListNetworkRuns(0, 10).value();
    ASSERT_EQ(network.size(), 2u);
    EXPECT_EQ(network[0].run_id, "netrun-b2");
    EXPECT_EQ(network[0].trackers, (std::vector<std::string>{"t1", "t2", "t3"}));
    EXPECT_TRUE(network[0].tracker_id.empty());
    EXPECT_EQ(network[0].state, RunState::kSucceeded);
    // Its result JSON became the protobuf the gateway serves (schema 7).
    EXPECT_TRUE(network[0].result_json.empty());
    EXPECT_EQ(ToNetworkProto(network[0]).report(), "ok");
    EXPECT_EQ(network[1].run_id, "netrun-b1");
    EXPECT_EQ(network[1].trackers, (std::vector<std::string>{"t1", "t2"}));
    EXPECT_GT(network[1].seq, 4);
    EXPECT_GT(network[0].seq, network[1].seq);
    EXPECT_EQ(store->ListNetworkRuns(network[0].seq, 10).value().size(), 1u);
    EXPECT_TRUE(store->GetRun("netrun-b1", RunKind::kNetwork).value().has_value());
    EXPECT_FALSE(store->GetRun("netrun-b1").value().has_value());
    EXPECT_FALSE(store->GetRun("run-a2", RunKind::kNetwork).value().has_value());
    const std::vector<RunRow> active_runs = store->ActiveRuns().value();
    std::set<std::string> active;
    for (const RunRow& r : active_runs) active.insert(r.run_id);
    EXPECT_EQ(active, (std::set<std::string>{"run-a2", "netrun-b1", "run-a4"}));
    // A migrated run goes on: updated, and a new one after it.
    RunRow b1 = store->GetRun("netrun-b1", RunKind::kNetwork).value().value();
    b1.state = RunState::kSucceeded;
    ASSERT_TRUE(store->UpdateRun(b1).ok());
    RunRow next;
    next.run_id = "run-new";
    next.tracker_id = "t2";
    ASSERT_TRUE(store->InsertRun(&next).ok());
    EXPECT_GT(next.seq, network[0].seq);
    // Everything else as it was.
    EXPECT_EQ(store->ListReferencePoints("", 10).value().size(), 2u);
    EXPECT_DOUBLE_EQ(store->GetReferencePoint("R1").value()->height_m, 520.25);
    const CalibrationRow cal = store->GetCalibration("t1", "cal-1").value().value();
    EXPECT_EQ(cal.published.version, 2);
    EXPECT_DOUBLE_EQ(cal.published.calibration.values(3), 0.25);
    EXPECT_DOUBLE_EQ(cal.published.calibration.covariance(3, 3), 1e-4);
    const std::vector<TrackerRow> trackers = store->LoadTrackers().value();
    ASSERT_EQ(trackers.size(), 1u);
    EXPECT_EQ(trackers[0].last_seen_ns, 1700000010000009000);
    EXPECT_EQ(trackers[0].current_version, 2);
    EXPECT_EQ(store->StoredPositions("t1"), 6u);
    PositionQuery positions;
    positions.tracker_id = "t1";
    EXPECT_DOUBLE_EQ(store->QueryPositions(positions).value().at(0).position.cov_enu_m2(1, 1), 2.5);
    EXPECT_EQ(store->Gaps("t1"), 1u);
    EXPECT_EQ(store->LoadPendingGaps().value().size(), 1u);
    const std::vector<AuditRecordRow> audit = store->ListAuditRecords(0, 10).value();
    ASSERT_EQ(audit.size(), 2u);
    EXPECT_EQ(audit[0].status_code, 5);
  }
  EXPECT_EQ(FileInt("PRAGMA user_version"), 7);
  EXPECT_EQ(FileInt("SELECT count(*) FROM sqlite_master WHERE name IN "
                    "('network_calibration_runs', 'calibration_runs_v5')"),
            0);
  EXPECT_EQ(FileInt("SELECT count(*) FROM calibration_runs"), 7);
  auto again = Open();  // a version-7 file opens as it is
  ASSERT_NE(again, nullptr);
  EXPECT_EQ(again->ListRuns("", 0, 10).value().size(), 5u);
  EXPECT_EQ(again->ListNetworkRuns(0, 10).value().size(), 2u);
}

TEST_F(StoreTest, AVersion4FileGainsThePendingGapTableAndKeepsItsNetworkRuns) {
  WriteV5File("DROP TABLE pending_gaps; PRAGMA user_version = 4");
  auto store = Open();
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(store->ListNetworkRuns(0, 10).value().size(), 2u);
  EXPECT_EQ(store->ListRuns("", 0, 10).value().size(), 4u);
  EXPECT_TRUE(store->LoadPendingGaps().value().empty());
  ASSERT_TRUE(store->SavePendingGaps({PendingGapRow{"t1", 7, 8, 8000}}).ok());
  EXPECT_EQ(store->LoadPendingGaps().value().size(), 1u);
  store.reset();
  EXPECT_EQ(FileInt("PRAGMA user_version"), 7);
}

TEST_F(StoreTest, AVersion6FileHasItsNetworkResultJsonTurnedIntoTheServedProtobuf) {
  // A version-6 file: version 7's calibration_runs without result_pb, a network run's result as
  // the JSON of a v1.NetworkCalibrationRun (what the gateway of schema 6 wrote), one broken.
  WriteV5File();
  ASSERT_NE(Open(), nullptr);
  {
    sqlite::Database db = sqlite::Database::Open(options_.path).value();
    const Status downgraded = db.Exec(
        "ALTER TABLE calibration_runs DROP COLUMN result_pb; UPDATE calibration_runs SET "
        "result_json = '{\"results\": [{\"tracker\": \"trackers/t1\", \"calibrationVersion\": "
        "\"4\"}], \"targets\": [{\"targetId\": \"T9\", \"sightings\": 12}], \"report\": "
        "\"network ok\", \"undetermined\": [\"psi_u_rad\"]}' WHERE run_id = 'netrun-b2'; "
        "UPDATE calibration_runs SET result_json = '{not json' WHERE run_id = 'netrun-b1'; "
        "PRAGMA user_version = 6");
    ASSERT_TRUE(downgraded.ok()) << downgraded.ToString();
  }
  auto store = Open();
  ASSERT_NE(store, nullptr);
  const RunRow b2 = store->GetRun("netrun-b2", RunKind::kNetwork).value().value();
  EXPECT_TRUE(b2.result_json.empty());
  const v1::NetworkCalibrationRun served = ToNetworkProto(b2);
  ASSERT_EQ(served.results_size(), 1);
  EXPECT_EQ(served.results(0).tracker(), "trackers/t1");
  EXPECT_EQ(served.results(0).calibration_version(), 4);
  ASSERT_EQ(served.targets_size(), 1);
  EXPECT_EQ(served.targets(0).target_id(), "T9");
  EXPECT_EQ(served.targets(0).sightings(), 12u);
  EXPECT_EQ(served.report(), "network ok");
  ASSERT_EQ(served.undetermined_size(), 1);
  EXPECT_EQ(served.name(), "networkCalibrationRuns/netrun-b2");
  // A result that did not parse was served as none, and is none after.
  const RunRow b1 = store->GetRun("netrun-b1", RunKind::kNetwork).value().value();
  EXPECT_TRUE(b1.network_result_pb.empty());
  EXPECT_EQ(ToNetworkProto(b1).results_size(), 0);
  // The single runs keep their result JSON.
  EXPECT_EQ(store->GetRun("run-a1").value().value().result_json, "{\"calibrationId\": \"cal-1\"}");
  store.reset();
  EXPECT_EQ(FileInt("PRAGMA user_version"), 7);
}
}  // namespace
}  // namespace ldst::gateway
