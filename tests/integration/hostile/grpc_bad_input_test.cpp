// gRPC bad input against a real ldst-gateway on 127.0.0.1 (issue 11, "Bad input"): oversized
// messages (gateway config max_receive_message_bytes), negative and huge page sizes, malformed
// and foreign resource names, page tokens of other queries, 1 us deadlines, and stream clients
// that vanish mid-stream (ldstctl processes SIGKILLed while positions flow, and in-process clients
// that cancel), each with the status it must get. The gateway's VmRSS and thread count
// (/proc/<pid>/status) are printed before and after each flood and must stay bounded; every
// stream the gateway opened must be closed again (counters streams_opened/streams_closed).

#include <climits>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "gateway_test_support.hpp"
#include "proc_status.hpp"
#include "sanitizer_slowdown.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {
namespace {

using ldst::testing::ProcStatus;
using ldst::testing::ReadProcStatus;

void PrintProc(const char* what, const ProcStatus& before, const ProcStatus& after) {
  std::cout << fmt::format("grpc_bad_input: {}: VmRSS {} kB -> {} kB, threads {} -> {}\n", what,
                           before.rss_kb, after.rss_kb, before.threads, after.threads);
}

/// The bounds a flood may move the gateway by (measured: a few MB and a few threads; gRPC's
/// thread pool and allocator keep some of what a burst made them take).
constexpr long kMaxRssGrowthKb = 64 * 1024;
constexpr long kMaxThreadGrowth = 16;
/// A sanitizer's runtime holds memory of its own that grows with what the process touches:
/// AddressSanitizer's quarantine keeps freed blocks up to quarantine_size_mb (256 MB by
/// default, which deploy/test.sh keeps) before reuse (measured in build-asan: 300 vanished
/// streams, +171 MB; LeakSanitizer checks that nothing is lost at exit); ThreadSanitizer
/// keeps 4 bytes of shadow per byte of application memory touched (measured in build-tsan:
/// +85 MB). The bound there adds what the runtime holds; build/ checks the bound itself.
#if defined(__SANITIZE_ADDRESS__)
constexpr long kSanitizerHeldKb = 256 * 1024;
#elif defined(__SANITIZE_THREAD__)
constexpr long kSanitizerHeldKb = 4 * kMaxRssGrowthKb;
#else
constexpr long kSanitizerHeldKb = 0;
#endif
void ExpectBounded(const ProcStatus& before, const ProcStatus& after) {
  EXPECT_GT(before.rss_kb, 0);
  EXPECT_LE(after.rss_kb - before.rss_kb, kMaxRssGrowthKb + kSanitizerHeldKb);
  EXPECT_LE(after.threads - before.threads, kMaxThreadGrowth);
}

constexpr std::int64_t kMaxReceiveBytes = 64 * 1024;

class GrpcBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = RandomDomain();
    const fs::path config = dir_ / "gateway.json";
    std::ofstream(config) << fmt::format(R"({{"max_receive_message_bytes": {}}})",
                                         kMaxReceiveBytes);
    gateway_ =
        StartGateway(dir_.path(), domain_, dir_ / "gateway.db", {"--config", config.string()});
    ASSERT_NE(gateway_.port, 0);
    pid_ = gateway_.process->pid();
  }
  void TearDown() override {
    if (gateway_.process) {
      EXPECT_EQ(gateway_.Stop(), 0) << gateway_.process->Stderr();
    }
  }
  v1::TrackerApi::Stub& api() { return *gateway_.stub; }

  /// `timeout`: the call's deadline (10 s; the 1 us test's retries scale it for the sanitizers,
  /// where the gateway may still be working off the abandoned calls when they arrive).
  grpc::Status CreatePoint(const std::string& id, std::chrono::milliseconds timeout = 10s) {
    v1::CreateReferencePointRequest request;
    request.set_reference_point_id(id);
    request.mutable_reference_point()->set_lat_deg(31.0);
    request.mutable_reference_point()->set_lon_deg(121.0);
    request.mutable_reference_point()->set_height_m(5.0);
    request.mutable_reference_point()->set_sigma_m(0.01);
    v1::ReferencePoint response;
    return api().CreateReferencePoint(Ctx(timeout).get(), request, &response);
  }

  /// Publishes positions of tracker-1 from this process's DDS writer; the gateway stores them.
  void StorePositions(int count) {
    TestBus bus(domain_);
    auto topic = bus.Topic<ldst_TargetPosition>();
    auto writer = bus::Writer<ldst_TargetPosition>::Create(bus.participant, topic).value();
    std::vector<ldst_TargetPosition> positions;
    const std::int64_t t0 = NowNs() - 60'000'000'000LL;
    for (int i = 0; i < count; ++i)
      positions.push_back(MakePosition("tracker-1", "T1", t0 + i * 1'000'000LL, i + 1));
    PublishPositions(writer, positions);
    ASSERT_TRUE(Eventually(
        [&] {
          v1::QueryTargetPositionsRequest q;
          q.set_tracker("trackers/tracker-1");
          q.set_page_size(1000);
          v1::QueryTargetPositionsResponse r;
          return api().QueryTargetPositions(Ctx().get(), q, &r).ok() &&
                 r.target_positions_size() == count;
        },
        20s));
  }

  /// The newest value of a counter in the gateway's own ProcessStatus heartbeat (0 if none yet).
  std::uint64_t GatewayCounter(const std::string& name) {
    if (!status_bus_) {
      status_bus_.emplace(domain_);
      status_topic_.emplace(status_bus_->Topic<ldst_ProcessStatus>());
      status_reader_.emplace(
          bus::Reader<ldst_ProcessStatus>::Create(status_bus_->participant, *status_topic_)
              .value());
    }
    for (const auto& s : Drain(*status_reader_)) {
      if (bus::ViewFixed(s.process_kind) != "gateway") continue;
      for (const ldst_Counter& c : bus::ViewSequence(s.counters))
        last_counters_[bus::FromFixed(c.name)] = c.value;
    }
    return last_counters_[name];
  }

  TempDir dir_;
  int domain_ = 0;
  pid_t pid_ = -1;
  GatewayHandle gateway_;
  std::optional<TestBus> status_bus_;
  std::optional<bus::Topic<ldst_ProcessStatus>> status_topic_;
  std::optional<bus::Reader<ldst_ProcessStatus>> status_reader_;
  std::map<std::string, std::uint64_t> last_counters_;
};

TEST_F(GrpcBadInput, OversizedRequestIsResourceExhaustedAndOneJustUnderIsHandled) {
  const ProcStatus before = ReadProcStatus(pid_);
  // Just under the limit: the request reaches the handler, which rejects the token it carries.
  v1::ListTrackersRequest under;
  under.set_page_token(std::string(kMaxReceiveBytes - 100, 'A'));
  v1::ListTrackersResponse response;
  EXPECT_GRPC_ERROR(api().ListTrackers(Ctx().get(), under, &response),
                    grpc::StatusCode::INVALID_ARGUMENT, "page_token");
  for (int i = 0; i < 50; ++i) {
    v1::CreateReferencePointRequest over;
    over.set_reference_point_id(std::string(kMaxReceiveBytes + 1 + i * 4096, 'R'));
    v1::ReferencePoint created;
    const grpc::Status status = api().CreateReferencePoint(Ctx().get(), over, &created);
    ASSERT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  }
  v1::ListReferencePointsRequest list;
  v1::ListReferencePointsResponse points;
  ASSERT_TRUE(api().ListReferencePoints(Ctx().get(), list, &points).ok());
  EXPECT_EQ(points.reference_points_size(), 0) << "no oversized request may create anything";
  const ProcStatus after = ReadProcStatus(pid_);
  PrintProc("50 oversized requests", before, after);
  ExpectBounded(before, after);
}

TEST_F(GrpcBadInput, PageSizesNegativeAreRejectedHugeAreCapped) {
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(CreatePoint("R" + std::to_string(i)).ok());
  ASSERT_NO_FATAL_FAILURE(StorePositions(20));
  for (const std::int32_t bad : {-1, -1000, std::numeric_limits<std::int32_t>::min()}) {
    v1::ListTrackersRequest trackers;
    trackers.set_page_size(bad);
    v1::ListTrackersResponse tr;
    EXPECT_GRPC_ERROR(api().ListTrackers(Ctx().get(), trackers, &tr),
                      grpc::StatusCode::INVALID_ARGUMENT, "page_size");
    v1::ListReferencePointsRequest points;
    points.set_page_size(bad);
    v1::ListReferencePointsResponse pr;
    EXPECT_GRPC_ERROR(api().ListReferencePoints(Ctx().get(), points, &pr),
                      grpc::StatusCode::INVALID_ARGUMENT, "page_size");
    v1::QueryTargetPositionsRequest query;
    query.set_tracker("trackers/tracker-1");
    query.set_page_size(bad);
    v1::QueryTargetPositionsResponse qr;
    EXPECT_GRPC_ERROR(api().QueryTargetPositions(Ctx().get(), query, &qr),
                      grpc::StatusCode::INVALID_ARGUMENT, "page_size");
    v1::ListCalibrationsRequest calibrations;
    calibrations.set_parent("trackers/tracker-1");
    calibrations.set_page_size(bad);
    v1::ListCalibrationsResponse cr;
    EXPECT_GRPC_ERROR(api().ListCalibrations(Ctx().get(), calibrations, &cr),
                      grpc::StatusCode::INVALID_ARGUMENT, "page_size");
    v1::ListCalibrationRunsRequest runs;
    runs.set_parent("trackers/tracker-1");
    runs.set_page_size(bad);
    v1::ListCalibrationRunsResponse rr;
    EXPECT_GRPC_ERROR(api().ListCalibrationRuns(Ctx().get(), runs, &rr),
                      grpc::StatusCode::INVALID_ARGUMENT, "page_size");
    v1::ListPositionGapsRequest gaps;
    gaps.set_parent("trackers/tracker-1");
    gaps.set_page_size(bad);
    v1::ListPositionGapsResponse gr;
    EXPECT_GRPC_ERROR(api().ListPositionGaps(Ctx().get(), gaps, &gr),
                      grpc::StatusCode::INVALID_ARGUMENT, "page_size");
  }
  // INT32_MAX is capped (api_util.hpp kMaxPageSize = 1000): everything in one page here.
  v1::ListReferencePointsRequest points;
  points.set_page_size(std::numeric_limits<std::int32_t>::max());
  v1::ListReferencePointsResponse pr;
  ASSERT_TRUE(api().ListReferencePoints(Ctx().get(), points, &pr).ok());
  EXPECT_EQ(pr.reference_points_size(), 3);
  EXPECT_TRUE(pr.next_page_token().empty());
  v1::QueryTargetPositionsRequest query;
  query.set_tracker("trackers/tracker-1");
  query.set_page_size(std::numeric_limits<std::int32_t>::max());
  v1::QueryTargetPositionsResponse qr;
  ASSERT_TRUE(api().QueryTargetPositions(Ctx().get(), query, &qr).ok());
  EXPECT_EQ(qr.target_positions_size(), 20);
}

TEST_F(GrpcBadInput, MalformedAndForeignNamesAreInvalidArgumentNamingTheField) {
  ASSERT_TRUE(CreatePoint("R1").ok());
  const std::string long_id(64, 'x');
  for (const std::string& name :
       {std::string(), std::string("trackers/"), std::string("trackers/a/b"),
        std::string("tracker/a"), "trackers/" + long_id, std::string("trackers/a\x01"),
        std::string("referencePoints/R1"), std::string("trackers/a/calibrations/c")}) {
    SCOPED_TRACE("name \"" + name + "\"");
    v1::GetTrackerRequest request;
    request.set_name(name);
    v1::Tracker tracker;
    EXPECT_GRPC_ERROR(api().GetTracker(Ctx().get(), request, &tracker),
                      grpc::StatusCode::INVALID_ARGUMENT, "name");
  }
  for (const std::string& name :
       {std::string("trackers/tracker-1"), std::string("referencePoints/"),
        std::string("referencePoints/R1/x"), std::string("referencePoints/a b"),
        "referencePoints/" + long_id}) {
    SCOPED_TRACE("name \"" + name + "\"");
    v1::GetReferencePointRequest request;
    request.set_name(name);
    v1::ReferencePoint point;
    EXPECT_GRPC_ERROR(api().GetReferencePoint(Ctx().get(), request, &point),
                      grpc::StatusCode::INVALID_ARGUMENT, "name");
    v1::DeleteReferencePointRequest del;
    del.set_name(name);
    v1::DeleteReferencePointResponse deleted;
    EXPECT_GRPC_ERROR(api().DeleteReferencePoint(Ctx().get(), del, &deleted),
                      grpc::StatusCode::INVALID_ARGUMENT, "name");
  }
  for (const std::string& name :
       {std::string("referencePoints/R1"), std::string("trackers/t/calibrationRuns/r"),
        std::string("trackers/t/calibrations/"), std::string("trackers//calibrations/c")}) {
    SCOPED_TRACE("name \"" + name + "\"");
    v1::GetCalibrationRequest request;
    request.set_name(name);
    v1::Calibration calibration;
    EXPECT_GRPC_ERROR(api().GetCalibration(Ctx().get(), request, &calibration),
                      grpc::StatusCode::INVALID_ARGUMENT, "name");
  }
  for (const std::string& name :
       {std::string("trackers/t/calibrations/c"), std::string("referencePoints/R1")}) {
    SCOPED_TRACE("name \"" + name + "\"");
    v1::GetCalibrationRunRequest request;
    request.set_name(name);
    v1::CalibrationRun run;
    EXPECT_GRPC_ERROR(api().GetCalibrationRun(Ctx().get(), request, &run),
                      grpc::StatusCode::INVALID_ARGUMENT, "name");
  }
  // Well formed but absent: NOT_FOUND, not INVALID_ARGUMENT.
  v1::GetReferencePointRequest absent;
  absent.set_name("referencePoints/R2");
  v1::ReferencePoint point;
  EXPECT_GRPC_ERROR(api().GetReferencePoint(Ctx().get(), absent, &point),
                    grpc::StatusCode::NOT_FOUND, "R2");
  // The stream's tracker filter is a name too.
  v1::StreamTargetPositionsRequest stream;
  stream.set_tracker("referencePoints/R1");
  auto context = Ctx(5s);
  auto reader = api().StreamTargetPositions(context.get(), stream);
  v1::TargetPosition position;
  EXPECT_FALSE(reader->Read(&position));
  EXPECT_GRPC_ERROR(reader->Finish(), grpc::StatusCode::INVALID_ARGUMENT, "tracker");
}

TEST_F(GrpcBadInput, PageTokensOfOtherQueriesAreInvalidArgument) {
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(CreatePoint("R" + std::to_string(i)).ok());
  ASSERT_NO_FATAL_FAILURE(StorePositions(5));
  v1::ListReferencePointsRequest points;
  points.set_page_size(1);
  v1::ListReferencePointsResponse pr;
  ASSERT_TRUE(api().ListReferencePoints(Ctx().get(), points, &pr).ok());
  const std::string points_token = pr.next_page_token();
  ASSERT_FALSE(points_token.empty());
  v1::QueryTargetPositionsRequest query;
  query.set_tracker("trackers/tracker-1");
  query.set_page_size(2);
  v1::QueryTargetPositionsResponse qr;
  ASSERT_TRUE(api().QueryTargetPositions(Ctx().get(), query, &qr).ok());
  const std::string query_token = qr.next_page_token();
  ASSERT_FALSE(query_token.empty());

  // A reference-point token in other lists.
  v1::ListTrackersRequest trackers;
  trackers.set_page_token(points_token);
  v1::ListTrackersResponse tr;
  EXPECT_GRPC_ERROR(api().ListTrackers(Ctx().get(), trackers, &tr),
                    grpc::StatusCode::INVALID_ARGUMENT, "page_token");
  query.set_page_token(points_token);
  EXPECT_GRPC_ERROR(api().QueryTargetPositions(Ctx().get(), query, &qr),
                    grpc::StatusCode::INVALID_ARGUMENT, "page_token");
  // A query's token with other filters: another tracker, another target, another time window.
  for (int variant = 0; variant < 3; ++variant) {
    SCOPED_TRACE("variant " + std::to_string(variant));
    v1::QueryTargetPositionsRequest other;
    other.set_tracker(variant == 0 ? "trackers/tracker-2" : "trackers/tracker-1");
    if (variant == 1) other.set_target_id("T2");
    if (variant == 2) *other.mutable_start_time() = TimeOf(NowNs() - 3'600'000'000'000LL);
    other.set_page_size(2);
    other.set_page_token(query_token);
    EXPECT_GRPC_ERROR(api().QueryTargetPositions(Ctx().get(), other, &qr),
                      grpc::StatusCode::INVALID_ARGUMENT, "page_token");
  }
  // A query token in the reference-point list, and tokens that are not tokens at all.
  for (const std::string& token : {query_token, std::string("!!!"), std::string("AAAA"),
                                   points_token + "x", std::string(1000, '-')}) {
    SCOPED_TRACE("token \"" + token.substr(0, 40) + "\"");
    v1::ListReferencePointsRequest bad;
    bad.set_page_token(token);
    EXPECT_GRPC_ERROR(api().ListReferencePoints(Ctx().get(), bad, &pr),
                      grpc::StatusCode::INVALID_ARGUMENT, "page_token");
  }
  // The right token still works.
  query.set_page_token(query_token);
  ASSERT_TRUE(api().QueryTargetPositions(Ctx().get(), query, &qr).ok());
  EXPECT_EQ(qr.target_positions_size(), 2);
}

TEST_F(GrpcBadInput, OneMicrosecondDeadlinesAreDeadlineExceededAndLeaveNothingBehind) {
  ASSERT_NO_FATAL_FAILURE(StorePositions(5));
  const ProcStatus before = ReadProcStatus(pid_);
  int exceeded = 0, ok = 0, other = 0, stream_exceeded = 0;
  std::set<std::string> created;  // the points whose CreateReferencePoint returned OK
  constexpr int kCalls = 300;
  for (int i = 0; i < kCalls; ++i) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::microseconds(1));
    grpc::Status status;
    const std::string id = "D" + std::to_string(i);
    switch (i % 4) {
      case 0: {
        v1::ListTrackersRequest r;
        v1::ListTrackersResponse out;
        status = api().ListTrackers(&context, r, &out);
        break;
      }
      case 1: {
        v1::QueryTargetPositionsRequest r;
        r.set_tracker("trackers/tracker-1");
        v1::QueryTargetPositionsResponse out;
        status = api().QueryTargetPositions(&context, r, &out);
        break;
      }
      case 2: {
        v1::CreateReferencePointRequest r;
        r.set_reference_point_id(id);
        r.mutable_reference_point()->set_lat_deg(1.0);
        v1::ReferencePoint out;
        status = api().CreateReferencePoint(&context, r, &out);
        if (status.ok()) created.insert(id);
        break;
      }
      default: {
        v1::StreamTargetPositionsRequest r;
        auto reader = api().StreamTargetPositions(&context, r);
        v1::TargetPosition p;
        while (reader->Read(&p)) {
        }
        status = reader->Finish();
        if (status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) ++stream_exceeded;
        break;
      }
    }
    if (status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED)
      ++exceeded;
    else if (status.ok())
      ++ok;
    else
      ++other;
  }
  std::cout << fmt::format(
      "grpc_bad_input: {} calls with a 1 us deadline: {} DEADLINE_EXCEEDED, {} OK (answered "
      "before the client's deadline timer fired), {} other; {} reference points created\n",
      kCalls, exceeded, ok, other, created.size());
  // DEADLINE_EXCEEDED, or OK when the answer beat gRPC's deadline timer: never another status.
  EXPECT_EQ(other, 0);
  EXPECT_EQ(stream_exceeded, kCalls / 4) << "a stream never ends by itself";
  // A create answered OK was applied. One that ended DEADLINE_EXCEEDED may or may not be:
  // gRPC's server deadline has 1 ms resolution, so a 1 us call usually still runs, and it may
  // still be running on the server now, after its client gave up. Its outcome is unknown to the
  // client, as gRPC defines it, and a retry tells: ALREADY_EXISTS when it was applied first,
  // else OK. After the retries every point exists exactly once and nothing else appears.
  int applied_first = 0;
  for (int i = 2; i < kCalls; i += 4) {
    const std::string id = "D" + std::to_string(i);
    // CI under TSan once saw the first three retries end DEADLINE_EXCEEDED after 10 s.
    const grpc::Status retry = CreatePoint(
        id,
        std::chrono::milliseconds(static_cast<long>(10'000 * ldst::testing::kSanitizerSlowdown)));
    if (created.contains(id)) {
      EXPECT_EQ(retry.error_code(), grpc::StatusCode::ALREADY_EXISTS)
          << id << " was created OK, yet its retry says: " << retry.error_message();
    } else {
      EXPECT_TRUE(retry.ok() || retry.error_code() == grpc::StatusCode::ALREADY_EXISTS)
          << id << ": " << retry.error_code() << " " << retry.error_message();
    }
    if (retry.error_code() == grpc::StatusCode::ALREADY_EXISTS) ++applied_first;
  }
  v1::ListReferencePointsRequest list;
  list.set_page_size(1000);
  v1::ListReferencePointsResponse points;
  ASSERT_TRUE(api().ListReferencePoints(Ctx().get(), list, &points).ok());
  std::multiset<std::string> stored;
  for (const v1::ReferencePoint& p : points.reference_points())
    stored.insert(p.name().substr(std::strlen("referencePoints/")));
  std::multiset<std::string> expected;
  for (int i = 2; i < kCalls; i += 4) expected.insert("D" + std::to_string(i));
  EXPECT_EQ(stored, expected);
  std::cout << fmt::format(
      "grpc_bad_input: of {} creates with a 1 us deadline, {} were applied before their retry "
      "(the client saw OK for {})\n",
      kCalls / 4, applied_first, created.size());
  const ProcStatus after = ReadProcStatus(pid_);
  PrintProc("300 calls with 1 us deadlines", before, after);
  ExpectBounded(before, after);
}

TEST_F(GrpcBadInput, StreamClientsThatVanishMidStreamAreClosedAndLeaveMemoryAndThreadsBounded) {
  TestBus bus(domain_);
  auto topic = bus.Topic<ldst_TargetPosition>();
  auto writer = bus::Writer<ldst_TargetPosition>::Create(bus.participant, topic).value();
  ASSERT_TRUE(writer.WaitForReaders(1, 10s).ok());
  // Positions flow all along (~500 Hz), so each stream is writing when its client vanishes.
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    std::uint64_t sequence = 0;
    const std::int64_t t0 = NowNs() - 3'600'000'000'000LL;
    while (!stop.load()) {
      ++sequence;
      (void)writer.Write(MakePosition(
          "tracker-1", "T1", t0 + static_cast<std::int64_t>(sequence) * 1'000'000LL, sequence));
      std::this_thread::sleep_for(2ms);
    }
  });
  // Warm up: one stream, so the server's pools exist before "before" is read.
  {
    auto context = Ctx(5s);
    v1::StreamTargetPositionsRequest request;
    auto reader = api().StreamTargetPositions(context.get(), request);
    v1::TargetPosition p;
    ASSERT_TRUE(reader->Read(&p));
    context->TryCancel();
    while (reader->Read(&p)) {
    }
    (void)reader->Finish();
  }
  const ProcStatus before = ReadProcStatus(pid_);

  // (a) Processes killed mid-stream: ldstctl positions stream, SIGKILLed once it printed a
  // position (its TCP connection just goes away). 5 rounds of 20.
  constexpr int kRounds = 5, kPerRound = 20;
  const std::string server = "127.0.0.1:" + std::to_string(gateway_.port);
  int killed_mid_stream = 0;
  for (int round = 0; round < kRounds; ++round) {
    std::vector<std::unique_ptr<ChildProcess>> clients;
    for (int i = 0; i < kPerRound; ++i) {
      clients.push_back(ChildProcess::Start(
          test_paths::kLdstctl,
          {"positions", "stream", "--server", server, "--format", "json", "--tracker", "tracker-1"},
          dir_ / fmt::format("ldstctl-{}-{}", round, i), true));
      ASSERT_NE(clients.back(), nullptr);
    }
    // Up to 30 s for the first position: twenty sanitized clients starting at once on two
    // cores took more than 10 s in build-tsan (in build/ the first comes in milliseconds).
    for (auto& client : clients) {
      if (!client->WaitForLine("{", 30s).empty()) ++killed_mid_stream;
      client->Stop(SIGKILL);
    }
  }
  EXPECT_EQ(killed_mid_stream, kRounds * kPerRound) << "every client got a position first";

  // (b) In-process clients that read one position and cancel, each on its own channel that is
  // then dropped: 200 of them.
  constexpr int kCancelled = 200;
  for (int i = 0; i < kCancelled; ++i) {
    grpc::ChannelArguments args;
    args.SetInt("ldst.test.channel", i);  // its own connection, not a shared subchannel
    auto channel = grpc::CreateCustomChannel(server, grpc::InsecureChannelCredentials(), args);
    auto stub = v1::TrackerApi::NewStub(channel);
    auto context = Ctx(5s);
    v1::StreamTargetPositionsRequest request;
    request.set_tracker("trackers/tracker-1");
    auto reader = stub->StreamTargetPositions(context.get(), request);
    v1::TargetPosition p;
    ASSERT_TRUE(reader->Read(&p)) << "client " << i;
    context->TryCancel();
    while (reader->Read(&p)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  stop = true;
  publisher.join();

  // Every stream the gateway opened is closed again (the warm-up one too).
  const std::uint64_t expected = 1 + kRounds * kPerRound + kCancelled;
  ASSERT_TRUE(Eventually([&] { return GatewayCounter("streams_closed") >= expected; }, 20s))
      << "streams_closed " << GatewayCounter("streams_closed") << " of " << expected;
  EXPECT_EQ(GatewayCounter("streams_opened"), expected);
  EXPECT_EQ(GatewayCounter("streams_closed"), expected);
  const ProcStatus after = ReadProcStatus(pid_);
  PrintProc("300 stream clients vanished mid-stream", before, after);
  ExpectBounded(before, after);
  // And a new client is served.
  auto context = Ctx(5s);
  v1::ListTrackersRequest r;
  v1::ListTrackersResponse out;
  ASSERT_TRUE(api().ListTrackers(context.get(), r, &out).ok());
}

}  // namespace
}  // namespace ldst::gateway_test
