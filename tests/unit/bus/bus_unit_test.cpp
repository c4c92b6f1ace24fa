// Unit tests of common/bus: one process, loopback-only configuration, unique topic names.

#include <chrono>
#include <csignal>
#include <cstring>
#include <iostream>
#include <map>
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

Participant MakeParticipant() {
  Result<Participant> p = Participant::Create();
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  return std::move(p).value();
}

ldst_Observation MakeObservation(const std::string& tracker, uint64_t seq) {
  ldst_Observation o{};
  EXPECT_TRUE(CopyToFixed(o.tracker_id, tracker).ok());
  EXPECT_TRUE(CopyToFixed(o.target_id, "target-" + tracker).ok());
  o.stamp_ns = 1'700'000'000'000'000'000 + static_cast<int64_t>(seq) * 100'000;
  o.lat_deg = 52.0 + 1e-6 * static_cast<double>(seq);
  o.lon_deg = 4.5;
  o.height_m = 12.25;
  o.heading_rad = 0.5;
  o.pitch_rad = -0.01;
  o.roll_rad = 0.02;
  o.range_m = 100.0 + static_cast<double>(seq);
  o.sigma_position_m = 0.2;
  o.sigma_heading_rad = 1e-3;
  o.sigma_pitch_rad = 2e-3;
  o.sigma_roll_rad = 3e-3;
  o.sigma_range_m = 0.005;
  o.sequence = seq;
  return o;
}

/// Takes from `reader` until `want` samples arrived or `timeout` passed.
template <BusType T>
std::vector<SampleOf<T>> TakeAtLeast(const Participant& participant, Reader<T>& reader,
                                     std::size_t want, std::chrono::milliseconds timeout) {
  std::vector<SampleOf<T>> got;
  auto cond = ReadCondition::Create(reader);
  auto ws = WaitSet::Create(participant);
  EXPECT_TRUE(cond.ok() && ws.ok());
  EXPECT_TRUE(ws->Attach(*cond, 1).ok());
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (got.size() < want && std::chrono::steady_clock::now() < deadline) {
    auto woke = ws->Wait(deadline - std::chrono::steady_clock::now());
    EXPECT_TRUE(woke.ok()) << woke.status().ToString();
    auto batch = reader.Take();
    EXPECT_TRUE(batch.ok()) << batch.status().ToString();
    if (!batch.ok()) break;
    for (auto& s : *batch) got.push_back(std::move(s));
  }
  return got;
}

// ---------------------------------------------------------------------------------------
TEST(BusStatus, MapsReturnCodes) {
  EXPECT_TRUE(FromDds(DDS_RETCODE_OK, "x").ok());
  EXPECT_TRUE(FromDds(42, "a count").ok());
  const Status bad = FromDds(DDS_RETCODE_BAD_PARAMETER, "dds_write");
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("dds_write"), std::string::npos);
  EXPECT_NE(bad.message().find(dds_strretcode(DDS_RETCODE_BAD_PARAMETER)), std::string::npos);
  EXPECT_EQ(FromDds(DDS_RETCODE_TIMEOUT, "w").code(), StatusCode::kUnavailable);
  EXPECT_EQ(FromDds(DDS_RETCODE_PRECONDITION_NOT_MET, "w").code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(FromDds(DDS_RETCODE_ERROR, "w").code(), StatusCode::kInternal);
}

TEST(BusQos, ProfilesByNameAndContents) {
  const QosProfile all[] = {QosProfile::kSensorData,      QosProfile::kObservations,
                            QosProfile::kTargetPositions, QosProfile::kCalibration,
                            QosProfile::kCatalog,         QosProfile::kRequests,
                            QosProfile::kStatus};
  for (QosProfile p : all) {
    Result<QosProfile> back = QosProfileFromName(QosProfileName(p));
    ASSERT_TRUE(back.ok()) << QosProfileName(p);
    EXPECT_EQ(*back, p);
    for (QosTarget t : {QosTarget::kTopic, QosTarget::kWriter, QosTarget::kReader}) {
      QosPtr q = MakeQos(p, t);
      ASSERT_NE(q, nullptr);
      dds_reliability_kind_t rel{};
      dds_duration_t blocking = 0;
      ASSERT_TRUE(dds_qget_reliability(q.get(), &rel, &blocking));
      EXPECT_EQ(rel, DDS_RELIABILITY_RELIABLE) << QosProfileName(p);
      dds_history_kind_t hist{};
      int32_t depth = 0;
      ASSERT_TRUE(dds_qget_history(q.get(), &hist, &depth));
      EXPECT_EQ(hist, DDS_HISTORY_KEEP_LAST);
    }
  }
  EXPECT_EQ(QosProfileFromName("kNoSuchProfile").status().code(), StatusCode::kNotFound);

  QosPtr cal = MakeQos(QosProfile::kCalibration, QosTarget::kWriter);
  dds_durability_kind_t dur{};
  ASSERT_TRUE(dds_qget_durability(cal.get(), &dur));
  EXPECT_EQ(dur, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_duration_t cleanup = 0;
  dds_history_kind_t ds_kind{};
  int32_t ds_depth = 0, ms = 0, mi = 0, mspi = 0;
  ASSERT_TRUE(
      dds_qget_durability_service(cal.get(), &cleanup, &ds_kind, &ds_depth, &ms, &mi, &mspi));
  EXPECT_EQ(ds_kind, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(ds_depth, 1);
  bool autodispose = true;
  ASSERT_TRUE(dds_qget_writer_data_lifecycle(cal.get(), &autodispose));
  EXPECT_FALSE(autodispose);

  QosPtr status = MakeQos(QosProfile::kStatus, QosTarget::kReader);
  dds_liveliness_kind_t lk{};
  dds_duration_t lease = 0, deadline = 0;
  ASSERT_TRUE(dds_qget_liveliness(status.get(), &lk, &lease));
  EXPECT_EQ(lk, DDS_LIVELINESS_AUTOMATIC);
  EXPECT_EQ(lease, DDS_SECS(5));
  ASSERT_TRUE(dds_qget_deadline(status.get(), &deadline));
  EXPECT_EQ(deadline, DDS_SECS(3));
}

TEST(BusStrings, FixedArrays) {
  ldst_Id id;
  std::memset(id, 'x', sizeof id);
  ASSERT_TRUE(CopyToFixed(id, "tracker-1").ok());
  EXPECT_EQ(FromFixed(id), "tracker-1");
  EXPECT_EQ(id[sizeof id - 1], '\0');
  EXPECT_TRUE(CopyToFixed(id, std::string(63, 'a')).ok());
  EXPECT_EQ(FromFixed(id).size(), 63u);
  const Status too_long = CopyToFixed(id, std::string(64, 'b'), "tracker_id");
  EXPECT_EQ(too_long.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(too_long.message().find("tracker_id"), std::string::npos);
  EXPECT_EQ(FromFixed(id), std::string(63, 'a'));  // unchanged on error
  EXPECT_EQ(CopyToFixed(id, std::string_view("a\0b", 3)).code(), StatusCode::kInvalidArgument);
  ldst_Token unterminated;
  std::memset(unterminated, 'z', sizeof unterminated);  // as if received corrupt
  EXPECT_EQ(ViewFixed(unterminated).size(), sizeof unterminated);
}

TEST(BusStrings, HeapStringsAndSequences) {
  EXPECT_EQ(FromDds(nullptr), "");
  Owned<ldst_ProcessStatus> st;
  ASSERT_TRUE(AssignDds(st.message, "first").ok());
  ASSERT_TRUE(AssignDds(st.message, "second, replacing the first").ok());
  EXPECT_EQ(FromDds(st.message), "second, replacing the first");
  std::vector<ldst_Counter> counters(3);
  for (std::size_t i = 0; i < counters.size(); ++i) {
    ASSERT_TRUE(CopyToFixed(counters[i].name, "c" + std::to_string(i)).ok());
    counters[i].value = i * 10;
  }
  ASSERT_TRUE(AssignSequence(st.counters, std::span<const ldst_Counter>(counters)).ok());
  ASSERT_TRUE(AssignSequence(st.counters, std::span<const ldst_Counter>(counters)).ok());
  ASSERT_EQ(ViewSequence(st.counters).size(), 3u);
  EXPECT_EQ(ViewSequence(st.counters)[2].value, 20u);
  Owned<ldst_ProcessStatus> moved(std::move(st));
  EXPECT_EQ(st.message, nullptr);  // NOLINT(bugprone-use-after-move): documented zeroing
  EXPECT_EQ(FromDds(moved.message), "second, replacing the first");
  // Freed by ~Owned (ASan/LSan verify).
}

// ---------------------------------------------------------------------------------------
TEST(BusErrors, InvalidDomainIdIsAStatus) {
  // Cyclone maps domain ids to UDP ports; ids beyond the port range cannot be joined.
  Result<Participant> p = Participant::Create(100000);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("dds_create_participant"), std::string::npos)
      << p.status().ToString();
}

TEST(BusErrors, BadArgumentsAreStatuses) {
  Participant participant = MakeParticipant();
  EXPECT_EQ(Topic<ldst_Observation>::Create(participant, "").status().code(),
            StatusCode::kInvalidArgument);
  auto topic = Topic<ldst_Observation>::Create(participant, UniqueTopic("Observation"));
  ASSERT_TRUE(topic.ok()) << topic.status().ToString();
  // A topic belongs to one participant: another participant cannot create a writer on it.
  // (Note: Cyclone 0.10 does accept a second type under the same topic name -- XTypes.)
  Participant stranger = MakeParticipant();
  auto foreign = Writer<ldst_Observation>::Create(stranger, *topic);
  EXPECT_FALSE(foreign.ok());
  if (!foreign.ok()) std::cout << "foreign writer: " << foreign.status().ToString() << "\n";
  auto reader = Reader<ldst_Observation>::Create(participant, *topic);
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ(reader->Take(0).status().code(), StatusCode::kInvalidArgument);
  auto ws = WaitSet::Create(participant);
  ASSERT_TRUE(ws.ok());
  EXPECT_FALSE(ws->Attach(static_cast<dds_entity_t>(12345), 1).ok());
  EXPECT_FALSE(ReadCondition::Create(static_cast<dds_entity_t>(12345)).ok());
  // No reader: waiting for one times out as kUnavailable.
  auto writer = Writer<ldst_Observation>::Create(participant, *topic);
  ASSERT_TRUE(writer.ok());
  auto other = Topic<ldst_Observation>::Create(participant, UniqueTopic("Lonely"));
  ASSERT_TRUE(other.ok());
  auto lonely = Writer<ldst_Observation>::Create(participant, *other);
  ASSERT_TRUE(lonely.ok());
  const auto t0 = std::chrono::steady_clock::now();
  const Status none = lonely->WaitForReaders(1, 100ms);
  EXPECT_EQ(none.code(), StatusCode::kUnavailable) << none.ToString();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
}

// ---------------------------------------------------------------------------------------
TEST(BusPubSub, WriteTakeRoundTrip) {
  Participant participant = MakeParticipant();
  auto topic = Topic<ldst_Observation>::Create(participant, UniqueTopic("Observation"));
  ASSERT_TRUE(topic.ok()) << topic.status().ToString();
  auto reader = Reader<ldst_Observation>::Create(participant, *topic);
  auto writer = Writer<ldst_Observation>::Create(participant, *topic);
  ASSERT_TRUE(reader.ok() && writer.ok());
  ASSERT_TRUE(writer->WaitForReaders(1, 5s).ok());
  const ldst_Observation sent = MakeObservation("trk-A", 7);
  ASSERT_TRUE(writer->Write(sent).ok());
  std::vector<ldst_Observation> got = TakeAtLeast(participant, *reader, 1, 5s);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(std::memcmp(&got[0], &sent, sizeof sent), 0);
  EXPECT_EQ(FromFixed(got[0].tracker_id), "trk-A");
  EXPECT_EQ(got[0].sequence, 7u);
  auto empty = reader->Take();
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->empty());
}

TEST(BusPubSub, KeyedTopicKeepsInstancesSeparate) {
  Participant participant = MakeParticipant();
  auto topic = Topic<ldst_Observation>::Create(participant, UniqueTopic("Observation"));
  auto reader = Reader<ldst_Observation>::Create(participant, *topic);
  auto writer = Writer<ldst_Observation>::Create(participant, *topic);
  ASSERT_TRUE(topic.ok() && reader.ok() && writer.ok());
  ASSERT_TRUE(writer->WaitForReaders(1, 5s).ok());
  for (uint64_t i = 0; i < 50; ++i) {
    ASSERT_TRUE(writer->Write(MakeObservation("trk-A", i)).ok());
    if (i < 30) {
      ASSERT_TRUE(writer->Write(MakeObservation("trk-B", 1000 + i)).ok());
    }
  }
  ASSERT_TRUE(writer->WaitForAcks(5s).ok());
  auto received = reader->TakeWithInfo(1000);
  ASSERT_TRUE(received.ok()) << received.status().ToString();
  std::map<std::string, std::vector<uint64_t>> seqs;
  std::map<std::string, dds_instance_handle_t> handles;
  for (const auto& r : *received) {
    ASSERT_TRUE(r.info.valid_data);
    const std::string tracker = FromFixed(r.data.tracker_id);
    EXPECT_EQ(FromFixed(r.data.target_id), "target-" + tracker);
    seqs[tracker].push_back(r.data.sequence);
    if (handles.count(tracker) == 0) handles[tracker] = r.info.instance_handle;
    EXPECT_EQ(handles[tracker], r.info.instance_handle);
  }
  ASSERT_EQ(seqs.size(), 2u);
  EXPECT_NE(handles["trk-A"], handles["trk-B"]);
  ASSERT_EQ(seqs["trk-A"].size(), 50u);
  ASSERT_EQ(seqs["trk-B"].size(), 30u);
  for (uint64_t i = 0; i < 50; ++i) EXPECT_EQ(seqs["trk-A"][i], i);
  for (uint64_t i = 0; i < 30; ++i) EXPECT_EQ(seqs["trk-B"][i], 1000 + i);
}

TEST(BusPubSub, ReadLeavesSamplesTakeRemoves) {
  Participant participant = MakeParticipant();
  auto topic = Topic<ldst_ReferencePoint>::Create(participant, UniqueTopic("ReferencePoint"));
  auto reader = Reader<ldst_ReferencePoint>::Create(participant, *topic);
  auto writer = Writer<ldst_ReferencePoint>::Create(participant, *topic);
  ASSERT_TRUE(topic.ok() && reader.ok() && writer.ok());
  ASSERT_TRUE(writer->WaitForReaders(1, 5s).ok());
  ldst_ReferencePoint rp{};
  ASSERT_TRUE(CopyToFixed(rp.reference_id, "RP1").ok());
  rp.lat_deg = 52.1;
  rp.sigma_m = 0.01;
  ASSERT_TRUE(writer->Write(rp).ok());
  rp.lat_deg = 52.2;  // keep-last 1 per key: replaces the first
  ASSERT_TRUE(writer->Write(rp).ok());
  ASSERT_TRUE(writer->WaitForAcks(5s).ok());
  auto first = reader->Read();
  auto second = reader->Read();
  ASSERT_TRUE(first.ok() && second.ok());
  ASSERT_EQ(first->size(), 1u);
  ASSERT_EQ(second->size(), 1u);
  EXPECT_DOUBLE_EQ((*first)[0].lat_deg, 52.2);
  // Dispose = deletion: TakeWithInfo sees the data plus the state change; Take would skip it.
  ASSERT_TRUE(writer->Dispose(rp).ok());
  ASSERT_TRUE(writer->WaitForAcks(5s).ok());
  auto taken = reader->TakeWithInfo();
  ASSERT_TRUE(taken.ok());
  ASSERT_FALSE(taken->empty());
  EXPECT_EQ(taken->back().info.instance_state, DDS_IST_NOT_ALIVE_DISPOSED);
  EXPECT_EQ(FromFixed(taken->back().data.reference_id), "RP1");
  auto after = reader->Take();
  ASSERT_TRUE(after.ok());
  EXPECT_TRUE(after->empty());
}

ldst_CalibrationParameters MakeCalibration(const std::string& tracker, int64_t version) {
  ldst_CalibrationParameters c{};
  EXPECT_TRUE(CopyToFixed(c.tracker_id, tracker).ok());
  EXPECT_TRUE(CopyToFixed(c.calibration_id, "cal-" + tracker + "-" + std::to_string(version)).ok());
  EXPECT_TRUE(CopyToFixed(c.model, "tilt").ok());
  c.version = version;
  c.created_ns = 1'700'000'000'000'000'000;
  for (int i = 0; i < 14; ++i) c.values[i] = 0.001 * i + static_cast<double>(version);
  for (int i = 0; i < 196; ++i) c.covariance[i] = (i % 15 == 0) ? 1e-6 : 0.0;
  c.estimated_mask = 0x3FFF;
  c.rank = 14;
  c.condition_number = 1234.5;
  c.sightings_used = 500;
  return c;
}

TEST(BusPubSub, TransientLocalLateJoinerInOneProcess) {
  Participant publisher = MakeParticipant();
  const std::string name = UniqueTopic("CalibrationParameters");
  auto topic = Topic<ldst_CalibrationParameters>::Create(publisher, name);
  auto writer = Writer<ldst_CalibrationParameters>::Create(publisher, *topic);
  ASSERT_TRUE(topic.ok() && writer.ok()) << topic.status().ToString();
  const std::string report = R"({"weak":["lever_z_m"],"rank":14})";
  for (int64_t v = 1; v <= 3; ++v) {  // keep-last 1: only v3 is kept for late joiners
    ldst_CalibrationParameters c = MakeCalibration("trk-A", v);
    c.observability_report = BorrowForWrite(report);
    ASSERT_TRUE(writer->Write(c).ok());
  }
  ldst_CalibrationParameters b = MakeCalibration("trk-B", 1);
  ASSERT_TRUE(writer->Write(b).ok());  // null char* is sent as ""

  // A second participant joins later and still gets the current set per tracker.
  Participant late = MakeParticipant();
  auto late_topic = Topic<ldst_CalibrationParameters>::Create(late, name);
  auto reader = Reader<ldst_CalibrationParameters>::Create(late, *late_topic);
  ASSERT_TRUE(late_topic.ok() && reader.ok());
  auto got = TakeAtLeast(late, *reader, 2, 10s);
  ASSERT_EQ(got.size(), 2u);
  std::map<std::string, const ldst_CalibrationParameters*> by_tracker;
  for (const auto& s : got) by_tracker[FromFixed(s.tracker_id)] = &s.get();
  ASSERT_EQ(by_tracker.count("trk-A"), 1u);
  ASSERT_EQ(by_tracker.count("trk-B"), 1u);
  const ldst_CalibrationParameters& a = *by_tracker["trk-A"];
  EXPECT_EQ(a.version, 3);
  EXPECT_EQ(FromDds(a.observability_report), report);
  EXPECT_EQ(FromFixed(a.model), "tilt");
  EXPECT_DOUBLE_EQ(a.values[13], 3.013);
  EXPECT_DOUBLE_EQ(a.covariance[15], 1e-6);
  EXPECT_EQ(FromDds(by_tracker["trk-B"]->observability_report), "");
}

TEST(BusPubSub, EveryTopicTypeRoundTrips) {
  // Exercises sample allocation/free for each type (heap members included) under ASan.
  Participant participant = MakeParticipant();

  auto pose_t = Topic<ldst_PoseSample>::Create(participant, UniqueTopic("PoseSample"));
  auto range_t = Topic<ldst_RangeSample>::Create(participant, UniqueTopic("RangeSample"));
  auto target_t = Topic<ldst_TargetPosition>::Create(participant, UniqueTopic("TargetPosition"));
  auto req_t = Topic<ldst_CalibrationRequest>::Create(participant, UniqueTopic("Request"));
  auto rep_t = Topic<ldst_CalibrationReply>::Create(participant, UniqueTopic("Reply"));
  auto status_t = Topic<ldst_ProcessStatus>::Create(participant, UniqueTopic("ProcessStatus"));
  ASSERT_TRUE(pose_t.ok() && range_t.ok() && target_t.ok() && req_t.ok() && rep_t.ok() &&
              status_t.ok());

  {
    auto r = Reader<ldst_PoseSample>::Create(participant, *pose_t);
    auto w = Writer<ldst_PoseSample>::Create(participant, *pose_t);
    ASSERT_TRUE(r.ok() && w.ok() && w->WaitForReaders(1, 5s).ok());
    ldst_PoseSample p{};
    ASSERT_TRUE(CopyToFixed(p.tracker_id, "trk").ok());
    ASSERT_TRUE(CopyToFixed(p.source, "ins").ok());
    p.heading_rad = 1.25;
    ASSERT_TRUE(w->Write(p).ok());
    auto got = TakeAtLeast(participant, *r, 1, 5s);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(FromFixed(got[0].source), "ins");
    EXPECT_DOUBLE_EQ(got[0].heading_rad, 1.25);
  }
  {
    auto r = Reader<ldst_RangeSample>::Create(participant, *range_t);
    auto w = Writer<ldst_RangeSample>::Create(participant, *range_t);
    ASSERT_TRUE(r.ok() && w.ok() && w->WaitForReaders(1, 5s).ok());
    ldst_RangeSample s{};
    ASSERT_TRUE(CopyToFixed(s.tracker_id, "trk").ok());
    s.range_m = 321.5;
    s.signal_strength = -1.0;
    ASSERT_TRUE(w->Write(s).ok());
    auto got = TakeAtLeast(participant, *r, 1, 5s);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_DOUBLE_EQ(got[0].range_m, 321.5);
  }
  {
    auto r = Reader<ldst_TargetPosition>::Create(participant, *target_t);
    auto w = Writer<ldst_TargetPosition>::Create(participant, *target_t);
    ASSERT_TRUE(r.ok() && w.ok() && w->WaitForReaders(1, 5s).ok());
    // Two targets of one tracker are one instance (key tracker_id: the replay window is per
    // tracker).
    for (const char* target : {"T1", "T2"}) {
      ldst_TargetPosition t{};
      ASSERT_TRUE(CopyToFixed(t.tracker_id, "trk").ok());
      ASSERT_TRUE(CopyToFixed(t.target_id, target).ok());
      t.cov_enu_m2[8] = 0.25;
      t.flags = ldst_TARGET_CALIBRATED | ldst_TARGET_COVARIANCE_VALID;
      ASSERT_TRUE(w->Write(t).ok());
    }
    ASSERT_TRUE(w->WaitForAcks(5s).ok());
    auto got = r->TakeWithInfo();
    ASSERT_TRUE(got.ok());
    ASSERT_EQ(got->size(), 2u);
    EXPECT_EQ((*got)[0].info.instance_handle, (*got)[1].info.instance_handle);
    EXPECT_DOUBLE_EQ((*got)[1].data.cov_enu_m2[8], 0.25);
  }
  {
    auto r = Reader<ldst_CalibrationRequest>::Create(participant, *req_t);
    auto w = Writer<ldst_CalibrationRequest>::Create(participant, *req_t);
    ASSERT_TRUE(r.ok() && w.ok() && w->WaitForReaders(1, 5s).ok());
    Owned<ldst_CalibrationRequest> q;  // built with DDS-owned strings, freed by Owned
    ASSERT_TRUE(CopyToFixed(q.request_id, "req-1").ok());
    ASSERT_TRUE(CopyToFixed(q.tracker_id, "trk").ok());
    q.model = ldst_ATTITUDE_MODEL_EULER;
    ASSERT_TRUE(AssignDds(q.params, R"({"max_iterations":50})").ok());
    q.collect_count = 400;
    q.timeout_ms = 60000;
    ASSERT_TRUE(w->Write(q).ok());
    auto got = TakeAtLeast(participant, *r, 1, 5s);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(FromDds(got[0].params), R"({"max_iterations":50})");
    EXPECT_EQ(got[0].collect_count, 400u);
    EXPECT_EQ(got[0].model, ldst_ATTITUDE_MODEL_EULER);  // the enum across the wire
    // Not written here: a model outside the IDL enum, which Cyclone 0.10's writer refuses but
    // leaks its 256-byte serialisation buffer doing so (LeakSanitizer, build-asan). A value
    // outside the enum is refused at the boundary instead (msg::ModelFromIdl, messages_test).
  }
  {
    auto r = Reader<ldst_CalibrationReply>::Create(participant, *rep_t);
    auto w = Writer<ldst_CalibrationReply>::Create(participant, *rep_t);
    ASSERT_TRUE(r.ok() && w.ok() && w->WaitForReaders(1, 5s).ok());
    const std::string message = "unobservable: lever_z_m";
    ldst_CalibrationReply rep{};  // plain T with borrowed text, nothing to free
    ASSERT_TRUE(CopyToFixed(rep.request_id, "req-1").ok());
    rep.status_code = static_cast<int32_t>(StatusCode::kFailedPrecondition);
    rep.message = BorrowForWrite(message);
    ASSERT_TRUE(w->Write(rep).ok());
    auto got = TakeAtLeast(participant, *r, 1, 5s);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(FromDds(got[0].message), message);
    EXPECT_EQ(FromDds(got[0].result), "");
  }
  {
    auto r = Reader<ldst_ProcessStatus>::Create(participant, *status_t);
    auto w = Writer<ldst_ProcessStatus>::Create(participant, *status_t);
    ASSERT_TRUE(r.ok() && w.ok() && w->WaitForReaders(1, 5s).ok());
    std::vector<ldst_Counter> counters(2);
    ASSERT_TRUE(CopyToFixed(counters[0].name, "range_samples_in").ok());
    counters[0].value = 123456;
    ASSERT_TRUE(CopyToFixed(counters[1].name, "range_samples_dropped").ok());
    counters[1].value = 7;
    ldst_ProcessStatus st{};
    ASSERT_TRUE(CopyToFixed(st.process_id, "positioning@test").ok());
    ASSERT_TRUE(CopyToFixed(st.process_kind, "positioning").ok());
    BorrowSequence(st.counters, std::span<ldst_Counter>(counters));
    ASSERT_TRUE(w->Write(st).ok());
    auto got = TakeAtLeast(participant, *r, 1, 5s);
    ASSERT_EQ(got.size(), 1u);
    auto view = ViewSequence(got[0].counters);
    ASSERT_EQ(view.size(), 2u);
    EXPECT_EQ(FromFixed(view[0].name), "range_samples_in");
    EXPECT_EQ(view[0].value, 123456u);
    EXPECT_EQ(view[1].value, 7u);
  }
}

// ---------------------------------------------------------------------------------------
TEST(BusWaitSet, GuardConditionWakesWaitSet) {
  Participant participant = MakeParticipant();
  auto guard = GuardCondition::Create(participant);
  auto ws = WaitSet::Create(participant);
  ASSERT_TRUE(guard.ok() && ws.ok());
  ASSERT_TRUE(ws->Attach(*guard, 77).ok());

  const auto t0 = std::chrono::steady_clock::now();
  auto idle = ws->Wait(100ms);
  const auto waited = std::chrono::steady_clock::now() - t0;
  ASSERT_TRUE(idle.ok());
  EXPECT_TRUE(idle->empty());
  EXPECT_GE(waited, 90ms);

  std::thread trigger([&] {
    std::this_thread::sleep_for(50ms);
    EXPECT_TRUE(guard->Trigger().ok());
  });
  const auto t1 = std::chrono::steady_clock::now();
  auto woke = ws->Wait(10s);
  const auto latency = std::chrono::steady_clock::now() - t1;
  trigger.join();
  ASSERT_TRUE(woke.ok());
  ASSERT_EQ(woke->size(), 1u);
  EXPECT_EQ((*woke)[0], 77);
  EXPECT_LT(latency, 2s);
  auto was = guard->TakeTriggered();
  ASSERT_TRUE(was.ok());
  EXPECT_TRUE(*was);
  auto now = guard->IsTriggered();
  ASSERT_TRUE(now.ok());
  EXPECT_FALSE(*now);
}

TEST(BusWaitSet, ReadConditionWakesOnData) {
  Participant participant = MakeParticipant();
  auto topic = Topic<ldst_RangeSample>::Create(participant, UniqueTopic("RangeSample"));
  auto reader = Reader<ldst_RangeSample>::Create(participant, *topic);
  auto writer = Writer<ldst_RangeSample>::Create(participant, *topic);
  ASSERT_TRUE(topic.ok() && reader.ok() && writer.ok());
  auto cond = ReadCondition::Create(*reader);
  auto guard = GuardCondition::Create(participant);
  auto ws = WaitSet::Create(participant);
  ASSERT_TRUE(cond.ok() && guard.ok() && ws.ok());
  ASSERT_TRUE(ws->Attach(*cond, 1).ok());
  ASSERT_TRUE(ws->Attach(*guard, 2).ok());
  ASSERT_TRUE(writer->WaitForReaders(1, 5s).ok());
  ldst_RangeSample s{};
  ASSERT_TRUE(CopyToFixed(s.tracker_id, "trk").ok());
  ASSERT_TRUE(writer->Write(s).ok());
  auto woke = ws->Wait(10s);
  ASSERT_TRUE(woke.ok());
  ASSERT_EQ(woke->size(), 1u);
  EXPECT_EQ((*woke)[0], 1);
  ASSERT_EQ(reader->Take()->size(), 1u);
  auto idle = ws->Wait(50ms);  // taken: no longer triggered
  ASSERT_TRUE(idle.ok());
  EXPECT_TRUE(idle->empty());
}

TEST(BusShutdown, SignalTriggersGuardInProcess) {
  Participant participant = MakeParticipant();
  auto shutdown = ShutdownSignal::Install(participant);
  ASSERT_TRUE(shutdown.ok()) << shutdown.status().ToString();
  EXPECT_EQ(ShutdownSignal::Install(participant).status().code(), StatusCode::kFailedPrecondition);
  auto ws = WaitSet::Create(participant);
  ASSERT_TRUE(ws.ok());
  ASSERT_TRUE(ws->Attach((*shutdown)->guard(), 9).ok());
  EXPECT_FALSE((*shutdown)->requested());

  ASSERT_EQ(::raise(SIGTERM), 0);  // handled: the test process survives
  auto woke = ws->Wait(10s);
  ASSERT_TRUE(woke.ok());
  ASSERT_EQ(woke->size(), 1u);
  EXPECT_EQ((*woke)[0], 9);
  EXPECT_TRUE((*shutdown)->requested());
  EXPECT_EQ((*shutdown)->signal_number(), SIGTERM);

  shutdown->reset();  // restores the previous (default) handlers
  struct sigaction current {};
  ASSERT_EQ(::sigaction(SIGTERM, nullptr, &current), 0);
  EXPECT_EQ(current.sa_handler, SIG_DFL);
  auto again = ShutdownSignal::Install(participant);  // installable again
  ASSERT_TRUE(again.ok());
  (*again)->Request();
  auto guard_state = (*again)->guard().IsTriggered();
  ASSERT_TRUE(guard_state.ok());
  EXPECT_TRUE(*guard_state);
  EXPECT_EQ((*again)->signal_number(), 0);
}

}  // namespace
}  // namespace ldst::bus
