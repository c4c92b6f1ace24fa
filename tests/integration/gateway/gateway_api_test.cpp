// ldst-gateway as a real process: gRPC on 127.0.0.1, a real SQLite file in a temp dir, loopback
// DDS on a random domain per test, with the test process publishing and reading on the bus.
// Tests that need the calibration service are in gateway_flow_test.cpp.
#include <algorithm>
#include <atomic>
#include <map>
#include <set>

#include "gateway_test_support.hpp"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "messages/messages.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {
namespace {

using grpc::StatusCode;

class GatewayApi : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = RandomDomain();
    db_ = dir_ / "gateway.db";
  }
  void TearDown() override {
    if (gateway_.process) {
      const int code = gateway_.Stop();
      EXPECT_EQ(code, 0) << "gateway exit code; stderr:\n" << gateway_.process->Stderr();
    }
  }
  void Start(std::vector<std::string> extra = {}) {
    gateway_ = StartGateway(dir_.path(), domain_, db_, std::move(extra));
    ASSERT_NE(gateway_.port, 0);
  }
  v1::TrackerApi::Stub& api() { return *gateway_.stub; }

  grpc::Status CreatePoint(const std::string& id, double lat, double lon, double h, double sigma,
                           v1::ReferencePoint* out = nullptr) {
    v1::CreateReferencePointRequest request;
    request.set_reference_point_id(id);
    request.mutable_reference_point()->set_lat_deg(lat);
    request.mutable_reference_point()->set_lon_deg(lon);
    request.mutable_reference_point()->set_height_m(h);
    request.mutable_reference_point()->set_sigma_m(sigma);
    v1::ReferencePoint response;
    grpc::Status status = api().CreateReferencePoint(Ctx().get(), request, &response);
    if (out != nullptr) *out = response;
    return status;
  }

  std::vector<v1::TargetPosition> QueryAll(const v1::QueryTargetPositionsRequest& base,
                                           int* pages = nullptr) {
    std::vector<v1::TargetPosition> all;
    v1::QueryTargetPositionsRequest request = base;
    int count = 0;
    for (;;) {
      v1::QueryTargetPositionsResponse response;
      const grpc::Status status = api().QueryTargetPositions(Ctx().get(), request, &response);
      EXPECT_TRUE(status.ok()) << status.error_message();
      if (!status.ok()) break;
      ++count;
      all.insert(all.end(), response.target_positions().begin(), response.target_positions().end());
      if (response.next_page_token().empty()) break;
      request.set_page_token(response.next_page_token());
    }
    if (pages != nullptr) *pages = count;
    return all;
  }

  TempDir dir_;
  int domain_ = 0;
  fs::path db_;
  GatewayHandle gateway_;
};

// ---- process behaviour -----------------------------------------------------------------------

TEST_F(GatewayApi, HelpDocumentsFlagsAndConfigAndBadConfigExitsTwo) {
  auto run = [&](std::vector<std::string> args, const std::string& tag) {
    auto p = ChildProcess::Start(test_paths::kGateway, args, dir_ / tag, false);
    const int code = p->Wait(20s);
    std::ifstream out(dir_ / (tag + ".stdout"));
    std::stringstream text;
    text << out.rdbuf();
    return std::make_tuple(code, text.str(), p->Stderr());
  };
  auto [help_code, help_out, help_err] = run({"--help"}, "help");
  EXPECT_EQ(help_code, 0);
  for (const char* needle :
       {"--listen", "--db", "--domain", "--config", "--retention-max-age-s", "--retention-max-rows",
        "\"retention\"", "\"store\"", "flush_interval_ms"})
    EXPECT_NE(help_out.find(needle), std::string::npos) << needle;

  auto [flag_code, flag_out, flag_err] = run({"--frobnicate", "1"}, "badflag");
  EXPECT_EQ(flag_code, 2);
  EXPECT_NE(flag_err.find("--frobnicate"), std::string::npos) << flag_err;

  std::ofstream(dir_ / "unknown.json") << R"({"retention": {"max_rows": 10, "max_rowz": 5}})";
  auto [unknown_code, unknown_out, unknown_err] = run(
      {"--config", (dir_ / "unknown.json").string(), "--db", (dir_ / "x.db").string()}, "unknown");
  EXPECT_EQ(unknown_code, 2);
  EXPECT_NE(unknown_err.find("gateway.retention.max_rowz"), std::string::npos) << unknown_err;

  std::ofstream(dir_ / "type.json") << R"({"store": {"flush_rows": "many"}})";
  auto [type_code, type_out, type_err] = run({"--config", (dir_ / "type.json").string()}, "type");
  EXPECT_EQ(type_code, 2);
  EXPECT_NE(type_err.find("gateway.store.flush_rows"), std::string::npos) << type_err;

  auto [domain_code, domain_out, domain_err] = run({"--domain", "999"}, "domain");
  EXPECT_EQ(domain_code, 2);
  EXPECT_NE(domain_err.find("domain"), std::string::npos) << domain_err;

  auto [neg_code, neg_out, neg_err] = run({"--retention-max-rows", "-5"}, "negative");
  EXPECT_EQ(neg_code, 2);
  EXPECT_NE(neg_err.find("retention.max_rows"), std::string::npos) << neg_err;
}

TEST_F(GatewayApi, HealthIsServingAndReflectionListsTheApi) {
  Start();
  auto health = grpc::health::v1::Health::NewStub(gateway_.channel);
  for (const std::string service : {"", "ldst.v1.TrackerApi"}) {
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(service);
    grpc::health::v1::HealthCheckResponse response;
    const grpc::Status status = health->Check(Ctx().get(), request, &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING)
        << "service '" << service << "'";
  }

  auto reflection = grpc::reflection::v1alpha::ServerReflection::NewStub(gateway_.channel);
  auto context = Ctx();
  auto stream = reflection->ServerReflectionInfo(context.get());
  grpc::reflection::v1alpha::ServerReflectionRequest request;
  request.set_list_services("");
  ASSERT_TRUE(stream->Write(request));
  grpc::reflection::v1alpha::ServerReflectionResponse response;
  ASSERT_TRUE(stream->Read(&response));
  std::set<std::string> services;
  for (const auto& s : response.list_services_response().service()) services.insert(s.name());
  EXPECT_TRUE(services.count("ldst.v1.TrackerApi"))
      << "reflection lists " << services.size() << " services";
  EXPECT_TRUE(services.count("grpc.health.v1.Health"));
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
}

TEST_F(GatewayApi, SigtermExitsZeroWhileAStreamIsOpen) {
  Start();
  auto context = Ctx(30s);
  v1::StreamTargetPositionsRequest request;
  auto reader = api().StreamTargetPositions(context.get(), request);
  reader->WaitForInitialMetadata();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(gateway_.process->Stop(), 0) << gateway_.process->Stderr();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  v1::TargetPosition position;
  while (reader->Read(&position)) {
  }
  const grpc::Status end = reader->Finish();
  EXPECT_EQ(end.error_code(), StatusCode::UNAVAILABLE) << end.error_message();
  gateway_.process.reset();
}

// ---- reference points ------------------------------------------------------------------------

TEST_F(GatewayApi, ReferencePointCrudErrorsAndCatalogOnTheBus) {
  Start();
  TestBus bus(domain_);
  auto topic = bus.Topic<ldst_ReferencePoint>();
  auto reader = bus::Reader<ldst_ReferencePoint>::Create(bus.participant, topic).value();

  v1::ReferencePoint created;
  ASSERT_TRUE(CreatePoint("R1", 30.5, 120.25, 12.5, 0.02, &created).ok());
  EXPECT_EQ(created.name(), "referencePoints/R1");
  EXPECT_DOUBLE_EQ(created.lat_deg(), 30.5);
  EXPECT_GT(created.create_time().seconds(), 0);
  ASSERT_TRUE(CreatePoint("R-2.b_3", -45, -170, -3, 0).ok());

  // Errors name the field.
  EXPECT_GRPC_ERROR(CreatePoint("R1", 1, 1, 1, 1), StatusCode::ALREADY_EXISTS,
                    "reference_point_id");
  EXPECT_GRPC_ERROR(CreatePoint("bad id", 1, 1, 1, 1), StatusCode::INVALID_ARGUMENT,
                    "reference_point_id");
  EXPECT_GRPC_ERROR(CreatePoint("", 1, 1, 1, 1), StatusCode::INVALID_ARGUMENT,
                    "reference_point_id");
  EXPECT_GRPC_ERROR(CreatePoint(std::string(64, 'a'), 1, 1, 1, 1), StatusCode::INVALID_ARGUMENT,
                    "reference_point_id");
  EXPECT_GRPC_ERROR(CreatePoint("R3", 91, 1, 1, 1), StatusCode::INVALID_ARGUMENT,
                    "reference_point.lat_deg");
  EXPECT_GRPC_ERROR(CreatePoint("R3", 1, 181, 1, 1), StatusCode::INVALID_ARGUMENT,
                    "reference_point.lon_deg");
  EXPECT_GRPC_ERROR(CreatePoint("R3", 1, 1, std::nan(""), 1), StatusCode::INVALID_ARGUMENT,
                    "reference_point.height_m");
  EXPECT_GRPC_ERROR(CreatePoint("R3", 1, 1, 1, -0.1), StatusCode::INVALID_ARGUMENT,
                    "reference_point.sigma_m");
  {
    v1::CreateReferencePointRequest request;
    request.set_reference_point_id("R4");
    v1::ReferencePoint response;
    EXPECT_GRPC_ERROR(api().CreateReferencePoint(Ctx().get(), request, &response),
                      StatusCode::INVALID_ARGUMENT, "reference_point");
  }

  v1::GetReferencePointRequest get;
  v1::ReferencePoint got;
  get.set_name("referencePoints/R1");
  ASSERT_TRUE(api().GetReferencePoint(Ctx().get(), get, &got).ok());
  EXPECT_EQ(got.SerializeAsString(), created.SerializeAsString());
  get.set_name("referencePoints/nope");
  EXPECT_GRPC_ERROR(api().GetReferencePoint(Ctx().get(), get, &got), StatusCode::NOT_FOUND,
                    "referencePoints/nope");
  get.set_name("points/R1");
  EXPECT_GRPC_ERROR(api().GetReferencePoint(Ctx().get(), get, &got), StatusCode::INVALID_ARGUMENT,
                    "name");

  // The catalog on the bus (transient-local: this reader joined before, but sees both).
  std::map<std::string, ldst_ReferencePoint> catalog;
  ASSERT_TRUE(Eventually([&] {
    for (const auto& s : Drain(reader)) catalog[bus::FromFixed(s.reference_id)] = s;
    return catalog.size() == 2;
  }));
  EXPECT_DOUBLE_EQ(catalog["R1"].lat_deg, 30.5);
  EXPECT_DOUBLE_EQ(catalog["R1"].height_m, 12.5);
  EXPECT_FALSE(catalog["R1"].deleted);

  // Delete: NOT_FOUND for unknown; the bus sees deleted = true, then the disposal.
  v1::DeleteReferencePointRequest del;
  v1::DeleteReferencePointResponse deleted;
  del.set_name("referencePoints/nope");
  EXPECT_GRPC_ERROR(api().DeleteReferencePoint(Ctx().get(), del, &deleted), StatusCode::NOT_FOUND,
                    "nope");
  del.set_name("referencePoints/R1");
  ASSERT_TRUE(api().DeleteReferencePoint(Ctx().get(), del, &deleted).ok());
  bool saw_deleted = false, saw_disposed = false;
  ASSERT_TRUE(Eventually([&] {
    for (const auto& s : DrainWithInfo(reader)) {
      if (bus::FromFixed(s.data.reference_id) != "R1") continue;
      if (s.info.valid_data && s.data.deleted) saw_deleted = true;
      if (s.info.instance_state == DDS_IST_NOT_ALIVE_DISPOSED) saw_disposed = true;
    }
    return saw_deleted && saw_disposed;
  })) << "deleted "
      << saw_deleted << " disposed " << saw_disposed;
  get.set_name("referencePoints/R1");
  EXPECT_GRPC_ERROR(api().GetReferencePoint(Ctx().get(), get, &got), StatusCode::NOT_FOUND, "R1");
  EXPECT_GRPC_ERROR(api().DeleteReferencePoint(Ctx().get(), del, &deleted), StatusCode::NOT_FOUND,
                    "R1");
}

TEST_F(GatewayApi, ReferencePointsSurviveARestartAndAreRepublished) {
  Start();
  v1::ReferencePoint a, b;
  ASSERT_TRUE(CreatePoint("A", 10, 20, 30, 0.1, &a).ok());
  ASSERT_TRUE(CreatePoint("B", 11, 21, 31, 0.2, &b).ok());
  ASSERT_TRUE(CreatePoint("C", 12, 22, 32, 0.3).ok());
  v1::DeleteReferencePointRequest del;
  v1::DeleteReferencePointResponse deleted;
  del.set_name("referencePoints/C");
  ASSERT_TRUE(api().DeleteReferencePoint(Ctx().get(), del, &deleted).ok());
  // Acknowledged means committed: a hard kill right after loses nothing.
  gateway_.process->Stop(SIGKILL);
  gateway_.process.reset();

  // A reader that only exists after the restart gets the catalog from the new gateway.
  TestBus bus(domain_);
  auto topic = bus.Topic<ldst_ReferencePoint>();
  auto reader = bus::Reader<ldst_ReferencePoint>::Create(bus.participant, topic).value();
  Start();
  std::map<std::string, ldst_ReferencePoint> catalog;
  ASSERT_TRUE(Eventually([&] {
    for (const auto& s : Drain(reader)) catalog[bus::FromFixed(s.reference_id)] = s;
    return catalog.size() >= 2;
  }));
  std::this_thread::sleep_for(200ms);
  for (const auto& s : Drain(reader)) catalog[bus::FromFixed(s.reference_id)] = s;
  EXPECT_EQ(catalog.size(), 2u);
  EXPECT_EQ(catalog.count("C"), 0u);
  EXPECT_DOUBLE_EQ(catalog["B"].lon_deg, 21);
  EXPECT_DOUBLE_EQ(catalog["B"].sigma_m, 0.2);
  EXPECT_FALSE(catalog["A"].deleted);

  v1::ListReferencePointsRequest list;
  v1::ListReferencePointsResponse listed;
  ASSERT_TRUE(api().ListReferencePoints(Ctx().get(), list, &listed).ok());
  ASSERT_EQ(listed.reference_points_size(), 2);
  EXPECT_EQ(listed.reference_points(0).SerializeAsString(), a.SerializeAsString());
  EXPECT_EQ(listed.reference_points(1).SerializeAsString(), b.SerializeAsString());
}

TEST_F(GatewayApi, PaginationCoversThreePagesWithoutDuplicatesOrGaps) {
  Start();
  std::set<std::string> expected;
  for (int i = 0; i < 250; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "P%03d", (i * 37) % 250);  // created out of order
    ASSERT_TRUE(CreatePoint(id, 1, 2, 3, 0.01).ok());
    expected.insert(id);
  }
  std::vector<std::string> seen;
  v1::ListReferencePointsRequest request;
  request.set_page_size(100);
  int pages = 0;
  for (;;) {
    v1::ListReferencePointsResponse response;
    ASSERT_TRUE(api().ListReferencePoints(Ctx().get(), request, &response).ok());
    ++pages;
    EXPECT_LE(response.reference_points_size(), 100);
    for (const auto& p : response.reference_points()) seen.push_back(p.name().substr(16));
    if (response.next_page_token().empty()) break;
    request.set_page_token(response.next_page_token());
  }
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(seen.size(), 250u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_EQ(std::set<std::string>(seen.begin(), seen.end()), expected);

  // Defaults and limits.
  v1::ListReferencePointsRequest defaults;
  v1::ListReferencePointsResponse page;
  ASSERT_TRUE(api().ListReferencePoints(Ctx().get(), defaults, &page).ok());
  EXPECT_EQ(page.reference_points_size(), 100);  // default page size
  defaults.set_page_size(5000);
  ASSERT_TRUE(api().ListReferencePoints(Ctx().get(), defaults, &page).ok());
  EXPECT_EQ(page.reference_points_size(), 250);  // capped at 1000, all fit
  defaults.set_page_size(-1);
  EXPECT_GRPC_ERROR(api().ListReferencePoints(Ctx().get(), defaults, &page),
                    StatusCode::INVALID_ARGUMENT, "page_size");
  defaults.set_page_size(10);
  defaults.set_page_token("not a token!");
  EXPECT_GRPC_ERROR(api().ListReferencePoints(Ctx().get(), defaults, &page),
                    StatusCode::INVALID_ARGUMENT, "page_token");
  // A token of one list is refused by another.
  v1::ListReferencePointsRequest first;
  first.set_page_size(10);
  ASSERT_TRUE(api().ListReferencePoints(Ctx().get(), first, &page).ok());
  v1::ListTrackersRequest trackers;
  trackers.set_page_token(page.next_page_token());
  v1::ListTrackersResponse tracker_page;
  EXPECT_GRPC_ERROR(api().ListTrackers(Ctx().get(), trackers, &tracker_page),
                    StatusCode::INVALID_ARGUMENT, "page_token");
}

// ---- target positions and trackers -----------------------------------------------------------

TEST_F(GatewayApi, PositionsFromTheBusAreStreamedAndQueryable) {
  Start();
  // A live stream for tracker A, opened before anything is published.
  auto stream_context = Ctx(30s);
  v1::StreamTargetPositionsRequest stream_request;
  stream_request.set_tracker("trackers/A");
  auto stream = api().StreamTargetPositions(stream_context.get(), stream_request);
  stream->WaitForInitialMetadata();

  TestBus bus(domain_);
  auto topic = bus.Topic<ldst_TargetPosition>();
  auto writer = bus::Writer<ldst_TargetPosition>::Create(bus.participant, topic).value();
  const std::int64_t t0 = NowNs() - 60'000'000'000LL;  // a minute ago, 10 ms apart
  std::vector<ldst_TargetPosition> positions;
  for (int i = 0; i < 600; ++i) {
    positions.push_back(MakePosition("A", i % 2 == 0 ? "T1" : "T2", t0 + i * 10'000'000LL,
                                     static_cast<std::uint64_t>(i + 1)));
    if (i % 3 == 0)
      positions.push_back(
          MakePosition("B", "T9", t0 + i * 10'000'000LL, static_cast<std::uint64_t>(i + 1)));
  }
  PublishPositions(writer, positions);

  // Streamed: every position of A, in order, none of B.
  std::vector<v1::TargetPosition> streamed;
  v1::TargetPosition p;
  while (streamed.size() < 600 && stream->Read(&p)) {
    EXPECT_EQ(p.tracker(), "trackers/A");
    streamed.push_back(p);
  }
  ASSERT_EQ(streamed.size(), 600u);
  // Per target in order (DDS orders per instance), every one exactly once.
  std::map<std::string, std::uint64_t> last;
  std::set<std::uint64_t> sequences;
  for (const v1::TargetPosition& s : streamed) {
    EXPECT_GT(s.observation_sequence(), last[s.target_id()]) << s.target_id();
    last[s.target_id()] = s.observation_sequence();
    sequences.insert(s.observation_sequence());
  }
  EXPECT_EQ(sequences.size(), 600u);
  EXPECT_EQ(*sequences.rbegin(), 600u);
  EXPECT_DOUBLE_EQ(streamed[0].sigma_north_m(), 3.0);
  EXPECT_EQ(streamed[0].covariance_enu_m2_size(), 9);
  stream_context->TryCancel();
  stream->Finish();

  // Queried: oldest first, paginated (page_size 250 -> 3 pages), no duplicates or gaps.
  v1::QueryTargetPositionsRequest query;
  query.set_tracker("trackers/A");
  query.set_page_size(250);
  std::vector<v1::TargetPosition> all;
  int pages = 0;
  ASSERT_TRUE(Eventually([&] {
    all = QueryAll(query, &pages);
    return all.size() >= 600;
  }));
  EXPECT_EQ(all.size(), 600u);
  EXPECT_EQ(pages, 3);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].observation_sequence(), i + 1) << i;
    EXPECT_EQ(all[i].time().seconds() * 1000000000LL + all[i].time().nanos(),
              t0 + static_cast<std::int64_t>(i) * 10'000'000LL);
  }
  // Target filter and time range [start, end).
  query.set_target_id("T2");
  EXPECT_EQ(QueryAll(query).size(), 300u);
  query.clear_target_id();
  *query.mutable_start_time() = TimeOf(t0 + 100 * 10'000'000LL);
  *query.mutable_end_time() = TimeOf(t0 + 200 * 10'000'000LL);
  const auto range = QueryAll(query);
  ASSERT_EQ(range.size(), 100u);
  EXPECT_EQ(range.front().observation_sequence(), 101u);
  EXPECT_EQ(range.back().observation_sequence(), 200u);
  query.set_tracker("trackers/B");
  query.clear_start_time();
  query.clear_end_time();
  EXPECT_EQ(QueryAll(query).size(), 200u);

  // Errors.
  v1::QueryTargetPositionsResponse response;
  v1::QueryTargetPositionsRequest bad;
  EXPECT_GRPC_ERROR(api().QueryTargetPositions(Ctx().get(), bad, &response),
                    StatusCode::INVALID_ARGUMENT, "tracker");
  bad.set_tracker("A");
  EXPECT_GRPC_ERROR(api().QueryTargetPositions(Ctx().get(), bad, &response),
                    StatusCode::INVALID_ARGUMENT, "tracker");
  bad.set_tracker("trackers/Z");
  EXPECT_GRPC_ERROR(api().QueryTargetPositions(Ctx().get(), bad, &response), StatusCode::NOT_FOUND,
                    "Z");
  bad.set_tracker("trackers/A");
  *bad.mutable_start_time() = TimeOf(t0 + 10);
  *bad.mutable_end_time() = TimeOf(t0);
  EXPECT_GRPC_ERROR(api().QueryTargetPositions(Ctx().get(), bad, &response),
                    StatusCode::INVALID_ARGUMENT, "end_time");
  bad.clear_start_time();
  bad.clear_end_time();
  bad.set_page_size(-3);
  EXPECT_GRPC_ERROR(api().QueryTargetPositions(Ctx().get(), bad, &response),
                    StatusCode::INVALID_ARGUMENT, "page_size");
  // A token is bound to its filters.
  v1::QueryTargetPositionsRequest first;
  first.set_tracker("trackers/A");
  first.set_page_size(10);
  ASSERT_TRUE(api().QueryTargetPositions(Ctx().get(), first, &response).ok());
  first.set_page_token(response.next_page_token());
  first.set_target_id("T1");
  EXPECT_GRPC_ERROR(api().QueryTargetPositions(Ctx().get(), first, &response),
                    StatusCode::INVALID_ARGUMENT, "page_token");
  v1::StreamTargetPositionsRequest bad_stream;
  bad_stream.set_tracker("nope/A");
  auto bad_context = Ctx();
  auto bad_reader = api().StreamTargetPositions(bad_context.get(), bad_stream);
  while (bad_reader->Read(&p)) {
  }
  EXPECT_GRPC_ERROR(bad_reader->Finish(), StatusCode::INVALID_ARGUMENT, "tracker");
}

TEST_F(GatewayApi, SlowStreamClientDropsOldestWithoutBlockingOthers) {
  Start({"--stream-queue-depth", "64"});
  // The stalled client gets a small fixed HTTP/2 window of its own, so what it can buffer in the
  // transport is bounded (about 16 KiB) and the gateway's queue has to drop.
  grpc::ChannelArguments small_window;
  small_window.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  small_window.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 16 * 1024);
  auto slow_stub = v1::TrackerApi::NewStub(
      grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(gateway_.port),
                                grpc::InsecureChannelCredentials(), small_window));
  auto slow_context = Ctx(60s), fast_context = Ctx(60s);
  v1::StreamTargetPositionsRequest request;
  auto slow = slow_stub->StreamTargetPositions(slow_context.get(), request);
  auto fast = api().StreamTargetPositions(fast_context.get(), request);
  slow->WaitForInitialMetadata();
  fast->WaitForInitialMetadata();

  TestBus bus(domain_);
  auto topic = bus.Topic<ldst_TargetPosition>();
  auto writer = bus::Writer<ldst_TargetPosition>::Create(bus.participant, topic).value();
  constexpr std::uint64_t kCount = 20000;  // far more than a stalled client's buffers hold
  std::vector<ldst_TargetPosition> positions;
  const std::int64_t t0 = NowNs();
  for (std::uint64_t i = 0; i < kCount; ++i)
    positions.push_back(
        MakePosition("S", "T" + std::to_string(i % 50), t0 + static_cast<std::int64_t>(i), i + 1));

  struct Tally {
    std::uint64_t read = 0;
    std::atomic<std::uint64_t> newest_seen{0};
    bool in_order = true;
  };
  // Reads until the stream ends; positions must come in stamp order (drops leave gaps only).
  auto read_all = [](grpc::ClientReader<v1::TargetPosition>& reader, Tally& tally) {
    v1::TargetPosition p;
    while (reader.Read(&p)) {
      ++tally.read;
      if (p.observation_sequence() <= tally.newest_seen) tally.in_order = false;
      tally.newest_seen = std::max<std::uint64_t>(tally.newest_seen, p.observation_sequence());
    }
  };
  Tally fast_tally, slow_tally;
  std::thread fast_reader([&] { read_all(*fast, fast_tally); });
  const auto publish_start = std::chrono::steady_clock::now();
  PublishPositions(writer, positions, 1000);
  // The stalled client blocks neither the DDS loop nor the store: everything is stored, and the
  // reading client gets the newest position (drop-oldest always keeps the newest).
  v1::QueryTargetPositionsRequest query;
  query.set_tracker("trackers/S");
  query.set_page_size(1000);
  ASSERT_TRUE(Eventually([&] { return QueryAll(query).size() == kCount; }, 20s));
  const auto stored_after = std::chrono::steady_clock::now() - publish_start;
  // The stalled client wakes up and catches up with what its queue kept.
  std::thread slow_reader([&] { read_all(*slow, slow_tally); });
  EXPECT_TRUE(Eventually([&] { return fast_tally.newest_seen == kCount; }, 20s))
      << "newest seen by the reading client: " << fast_tally.newest_seen;
  EXPECT_TRUE(Eventually([&] { return slow_tally.newest_seen == kCount; }, 20s))
      << "newest seen by the stalled client: " << slow_tally.newest_seen;

  // Shutting down ends both streams with the drop counts in the trailers.
  ASSERT_EQ(gateway_.process->Stop(), 0);
  gateway_.process.reset();
  fast_reader.join();
  slow_reader.join();
  EXPECT_EQ(slow->Finish().error_code(), StatusCode::UNAVAILABLE);
  EXPECT_EQ(fast->Finish().error_code(), StatusCode::UNAVAILABLE);
  auto dropped = [](grpc::ClientContext& context) -> std::uint64_t {
    auto it = context.GetServerTrailingMetadata().find("ldst-dropped-positions");
    return it == context.GetServerTrailingMetadata().end()
               ? ~0ull
               : std::stoull(std::string(it->second.data(), it->second.size()));
  };
  const std::uint64_t slow_dropped = dropped(*slow_context), fast_dropped = dropped(*fast_context);
  EXPECT_GT(slow_dropped, kCount / 2) << "a stalled client's backlog is bounded";
  EXPECT_EQ(slow_tally.read + slow_dropped, kCount)
      << "every position is either delivered or counted as dropped";
  EXPECT_EQ(fast_tally.read + fast_dropped, kCount);
  EXPECT_TRUE(slow_tally.in_order);
  EXPECT_TRUE(fast_tally.in_order);
  std::cerr << "stored " << kCount << " in "
            << std::chrono::duration_cast<std::chrono::milliseconds>(stored_after).count()
            << " ms; slow client read " << slow_tally.read << " (dropped " << slow_dropped
            << "), fast read " << fast_tally.read << " (dropped " << fast_dropped << ")\n";
}

TEST_F(GatewayApi, TrackersAreListedWithCountersAndStoredPositions) {
  Start();
  TestBus bus(domain_);
  auto positions_topic = bus.Topic<ldst_TargetPosition>();
  auto writer = bus::Writer<ldst_TargetPosition>::Create(bus.participant, positions_topic).value();
  std::vector<ldst_TargetPosition> positions;
  for (int i = 0; i < 30; ++i)
    positions.push_back(MakePosition("trk-" + std::to_string(i % 3), "T", NowNs(), i));
  PublishPositions(writer, positions);

  // A positioning process's status for trk-1.
  auto status_topic = bus.Topic<ldst_ProcessStatus>();
  auto status_writer =
      bus::Writer<ldst_ProcessStatus>::Create(bus.participant, status_topic).value();
  bus::Owned<ldst_ProcessStatus> status;
  (void)bus::CopyToFixed(status.process_id, "positioning@test/1");
  (void)bus::CopyToFixed(status.process_kind, "positioning");
  (void)bus::CopyToFixed(status.tracker_id, "trk-1");
  status.stamp_ns = NowNs();
  ldst_Counter counters[2] = {};
  (void)bus::CopyToFixed(counters[0].name, "observations_in");
  counters[0].value = 42;
  (void)bus::CopyToFixed(counters[1].name, "positions_out");
  counters[1].value = 41;
  ASSERT_TRUE(
      bus::AssignSequence(status.counters, std::span<const ldst_Counter>(counters, 2)).ok());
  ASSERT_TRUE(status_writer.Write(status).ok());

  v1::GetTrackerRequest get;
  get.set_name("trackers/trk-1");
  v1::Tracker tracker;
  ASSERT_TRUE(Eventually([&] {
    return api().GetTracker(Ctx().get(), get, &tracker).ok() &&
           tracker.target_positions_stored() == 10 &&
           tracker.counters().count("positioning.observations_in");
  })) << tracker.DebugString();
  EXPECT_EQ(tracker.counters().at("positioning.observations_in"), 42u);
  EXPECT_EQ(tracker.counters().at("positioning.positions_out"), 41u);
  EXPECT_GT(tracker.last_seen_time().seconds(), 0);
  EXPECT_EQ(tracker.current_calibration(), "");

  // Pagination over trackers.
  std::vector<std::string> names;
  v1::ListTrackersRequest list;
  list.set_page_size(2);
  for (;;) {
    v1::ListTrackersResponse page;
    ASSERT_TRUE(api().ListTrackers(Ctx().get(), list, &page).ok());
    for (const auto& t : page.trackers()) names.push_back(t.tracker_id());
    if (page.next_page_token().empty()) break;
    list.set_page_token(page.next_page_token());
  }
  EXPECT_EQ(names, (std::vector<std::string>{"trk-0", "trk-1", "trk-2"}));

  get.set_name("trackers/unknown");
  EXPECT_GRPC_ERROR(api().GetTracker(Ctx().get(), get, &tracker), StatusCode::NOT_FOUND, "unknown");
  get.set_name("trackers/");
  EXPECT_GRPC_ERROR(api().GetTracker(Ctx().get(), get, &tracker), StatusCode::INVALID_ARGUMENT,
                    "name");
}

TEST_F(GatewayApi, RetentionPrunesByRowCountAndAgeInTheBackground) {
  Start({"--retention-max-rows", "100", "--retention-max-age-s", "600",
         "--retention-prune-interval-ms", "100"});
  TestBus bus(domain_);
  auto topic = bus.Topic<ldst_TargetPosition>();
  auto writer = bus::Writer<ldst_TargetPosition>::Create(bus.participant, topic).value();
  const std::int64_t now = NowNs();
  std::vector<ldst_TargetPosition> positions;
  for (int i = 0; i < 50; ++i)  // an hour old: beyond max_age
    positions.push_back(
        MakePosition("R", "T", now - 3600'000'000'000LL + i, static_cast<std::uint64_t>(i + 1)));
  for (int i = 50; i < 300; ++i)
    positions.push_back(MakePosition("R", "T", now + i, static_cast<std::uint64_t>(i + 1)));
  PublishPositions(writer, positions);
  v1::QueryTargetPositionsRequest query;
  query.set_tracker("trackers/R");
  query.set_page_size(1000);
  *query.mutable_end_time() = TimeOf(now + 1'000'000'000LL);
  std::vector<v1::TargetPosition> kept;
  ASSERT_TRUE(Eventually([&] {
    kept = QueryAll(query);
    return kept.size() == 100 && kept.front().observation_sequence() == 201;
  })) << kept.size();
  EXPECT_EQ(kept.back().observation_sequence(), 300u);
  v1::GetTrackerRequest get;
  get.set_name("trackers/R");
  v1::Tracker tracker;
  ASSERT_TRUE(api().GetTracker(Ctx().get(), get, &tracker).ok());
  EXPECT_EQ(tracker.target_positions_stored(), 100u);
}

// ---- calibration runs and calibrations without a calibration service -------------------------

TEST_F(GatewayApi, CalibrationRequestsAreChecked) {
  Start();
  auto create = [&](const std::function<void(v1::CreateCalibrationRunRequest&)>& edit) {
    v1::CreateCalibrationRunRequest request;
    request.set_parent("trackers/t1");
    request.mutable_calibration_run()->set_model(v1::ATTITUDE_MODEL_PAPER);
    request.mutable_calibration_run()->mutable_collect()->set_count(50);
    edit(request);
    v1::CalibrationRun run;
    return api().CreateCalibrationRun(Ctx().get(), request, &run);
  };
  EXPECT_GRPC_ERROR(create([](auto& r) { r.set_parent("t1"); }), StatusCode::INVALID_ARGUMENT,
                    "parent");
  EXPECT_GRPC_ERROR(create([](auto& r) { r.clear_calibration_run(); }),
                    StatusCode::INVALID_ARGUMENT, "calibration_run");
  EXPECT_GRPC_ERROR(
      create([](auto& r) { r.mutable_calibration_run()->mutable_collect()->set_count(1); }),
      StatusCode::INVALID_ARGUMENT, "calibration_run.collect.count");
  EXPECT_GRPC_ERROR(
      create([](auto& r) {
        r.mutable_calibration_run()->mutable_collect()->mutable_timeout()->set_seconds(-1);
      }),
      StatusCode::INVALID_ARGUMENT, "calibration_run.collect.timeout");
  EXPECT_GRPC_ERROR(create([](auto& r) { r.mutable_calibration_run()->add_params("psi_q_rad"); }),
                    StatusCode::INVALID_ARGUMENT, "calibration_run.params");
  EXPECT_GRPC_ERROR(
      create([](auto& r) { r.mutable_calibration_run()->add_params("psi_e_rad,+alpha_rad"); }),
      StatusCode::INVALID_ARGUMENT, "calibration_run.params");
  EXPECT_GRPC_ERROR(create([](auto& r) {
                      for (const char* p : {"-psi_e_rad", "-psi_u_rad", "-alpha_rad"})
                        r.mutable_calibration_run()->add_params(p);
                    }),
                    StatusCode::INVALID_ARGUMENT, "calibration_run.params");
  EXPECT_GRPC_ERROR(create([](auto& r) {
                      r.mutable_calibration_run()->set_model(static_cast<v1::AttitudeModel>(42));
                    }),
                    StatusCode::INVALID_ARGUMENT, "calibration_run.model");
  EXPECT_GRPC_ERROR(create([](auto& r) { r.mutable_calibration_run()->clear_collect(); }),
                    StatusCode::INVALID_ARGUMENT, "calibration_run.sightings");
  EXPECT_GRPC_ERROR(create([](auto& r) {
                      auto* w = r.mutable_calibration_run()->mutable_window();
                      w->mutable_start_time()->set_seconds(2000);
                      w->mutable_end_time()->set_seconds(1000);
                    }),
                    StatusCode::INVALID_ARGUMENT, "calibration_run.window.end_time");

  v1::CalibrationRun run;
  v1::GetCalibrationRunRequest get_run;
  get_run.set_name("trackers/t1/calibrationRuns/run-0000");
  EXPECT_GRPC_ERROR(api().GetCalibrationRun(Ctx().get(), get_run, &run), StatusCode::NOT_FOUND,
                    "run-0000");
  get_run.set_name("trackers/t1/runs/x");
  EXPECT_GRPC_ERROR(api().GetCalibrationRun(Ctx().get(), get_run, &run),
                    StatusCode::INVALID_ARGUMENT, "name");
  v1::WatchCalibrationRunRequest watch;
  watch.set_name("trackers/t1/calibrationRuns/run-0000");
  auto watch_context = Ctx();
  auto watcher = api().WatchCalibrationRun(watch_context.get(), watch);
  while (watcher->Read(&run)) {
  }
  EXPECT_GRPC_ERROR(watcher->Finish(), StatusCode::NOT_FOUND, "run-0000");
  v1::ListCalibrationRunsRequest list_runs;
  list_runs.set_parent("trackers/-");
  v1::ListCalibrationRunsResponse runs;
  ASSERT_TRUE(api().ListCalibrationRuns(Ctx().get(), list_runs, &runs).ok());
  EXPECT_EQ(runs.calibration_runs_size(), 0);  // the failed attempts created nothing

  v1::Calibration calibration;
  v1::GetCalibrationRequest get_cal;
  get_cal.set_name("trackers/t1/calibrations/current");
  EXPECT_GRPC_ERROR(api().GetCalibration(Ctx().get(), get_cal, &calibration), StatusCode::NOT_FOUND,
                    "t1");
  get_cal.set_name("trackers/t1/calibrations/cal-000000000000");
  EXPECT_GRPC_ERROR(api().GetCalibration(Ctx().get(), get_cal, &calibration), StatusCode::NOT_FOUND,
                    "cal-000000000000");
  v1::ActivateCalibrationRequest activate;
  activate.set_name("trackers/t1/calibrations/cal-000000000000");
  EXPECT_GRPC_ERROR(api().ActivateCalibration(Ctx().get(), activate, &calibration),
                    StatusCode::NOT_FOUND, "cal-000000000000");
  activate.set_name("trackers/t1/calibrations/current");
  EXPECT_GRPC_ERROR(api().ActivateCalibration(Ctx().get(), activate, &calibration),
                    StatusCode::INVALID_ARGUMENT, "name");
  v1::ListCalibrationsRequest list_cals;
  list_cals.set_parent("trackers/-");
  v1::ListCalibrationsResponse cals;
  EXPECT_GRPC_ERROR(api().ListCalibrations(Ctx().get(), list_cals, &cals),
                    StatusCode::INVALID_ARGUMENT, "parent");
}

TEST_F(GatewayApi, ARunNoServiceTakesEndsUnavailableWithinItsTimeout) {
  Start();
  // Accepted without a calibration service (PENDING); nobody takes it, so it ends FAILED with
  // UNAVAILABLE once its timeout (1.5 s) has passed, saying why.
  v1::CreateCalibrationRunRequest request;
  request.set_parent("trackers/t1");
  request.mutable_calibration_run()->set_model(v1::ATTITUDE_MODEL_PAPER);
  request.mutable_calibration_run()->mutable_collect()->set_count(50);
  request.mutable_calibration_run()->mutable_collect()->mutable_timeout()->set_nanos(500000000);
  request.mutable_calibration_run()->mutable_collect()->mutable_timeout()->set_seconds(1);
  v1::CalibrationRun run;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(api().CreateCalibrationRun(Ctx().get(), request, &run).ok());
  EXPECT_EQ(run.state(), v1::CalibrationRun::PENDING);
  auto context = Ctx();
  v1::WatchCalibrationRunRequest watch;
  watch.set_name(run.name());
  auto reader = api().WatchCalibrationRun(context.get(), watch);
  v1::CalibrationRun state;
  while (reader->Read(&state)) run = state;
  ASSERT_TRUE(reader->Finish().ok());
  const auto took = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(run.state(), v1::CalibrationRun::FAILED);
  EXPECT_EQ(run.error_code(), static_cast<int>(StatusCode::UNAVAILABLE)) << run.error_message();
  EXPECT_NE(run.error_message().find("no calibration service took the run within its timeout of "
                                     "1500 ms (no calibration service was reading"),
            std::string::npos)
      << run.error_message();
  EXPECT_GE(took, 1400ms);
  EXPECT_LT(took, 3000ms);
}

// A peer that reads CalibrationRequests but never answers: the gateway gives up on its own
// deadlines. The test also plays the owner of CalibrationParameters to check what the gateway
// records from the bus.
TEST_F(GatewayApi, CalibrationsFromTheBusAndDeadlinesWhenThePeerStaysSilent) {
  std::ofstream(dir_ / "config.json")
      << R"({"calibration": {"activate_timeout_ms": 500, "window_run_timeout_ms": 1500}})";
  Start({"--config", (dir_ / "config.json").string()});
  TestBus bus(domain_);
  auto parameters_topic = bus.Topic<ldst_CalibrationParameters>();
  auto parameters =
      bus::Writer<ldst_CalibrationParameters>::Create(bus.participant, parameters_topic).value();
  auto request_topic = bus.Topic<ldst_CalibrationRequest>();
  auto requests =
      bus::Reader<ldst_CalibrationRequest>::Create(bus.participant, request_topic).value();

  auto publish = [&](const std::string& id, std::int64_t version, double psi_e) {
    msg::PublishedCalibration p;
    p.calibration.tracker_id = "cal-t";
    p.calibration.calibration_id = id;
    p.calibration.model = AttitudeModel::kPaper;
    p.calibration.values(Index(Param::kPsiE)) = psi_e;
    p.calibration.covariance(0, 0) = 1e-8;
    p.calibration.estimated = MaskOf({Param::kPsiE, Param::kPsiU, Param::kAlpha});
    p.version = version;
    p.created_ns = NowNs();
    p.report_json =
        R"({"rank": 3, "numerical_rank": 3, "parameters_asked": 3, "condition_number": 12.5,
                        "singular_values": [300, 100, 24], "undetermined": [], "sightings_used": 50, "outliers": 1})";
    p.rank = 3;
    p.condition_number = 12.5;
    p.sightings_used = 50;
    bus::Owned<ldst_CalibrationParameters> sample;
    ASSERT_TRUE(msg::CalibrationToIdl(p, &sample).ok());
    ASSERT_TRUE(parameters.Write(sample).ok());
  };
  // keep-last 1 per tracker: the gateway records the versions it sees, so wait for each.
  v1::Calibration current;
  v1::GetCalibrationRequest get;
  get.set_name("trackers/cal-t/calibrations/current");
  publish("cal-aaaaaaaaaaaa", 1, 0.001);
  ASSERT_TRUE(Eventually([&] {
    return api().GetCalibration(Ctx().get(), get, &current).ok() && current.version() == 1;
  }));
  publish("cal-bbbbbbbbbbbb", 2, 0.002);
  ASSERT_TRUE(Eventually([&] {
    return api().GetCalibration(Ctx().get(), get, &current).ok() && current.version() == 2;
  }));
  EXPECT_EQ(current.calibration_id(), "cal-bbbbbbbbbbbb");
  EXPECT_TRUE(current.active());
  EXPECT_DOUBLE_EQ(current.parameters().at("psi_e_rad"), 0.002);
  EXPECT_EQ(current.parameters().at("range_scale"), 0.0);
  EXPECT_EQ(current.estimated_size(), 3);
  EXPECT_EQ(current.observability().rank(), 3);
  EXPECT_DOUBLE_EQ(current.observability().condition_number(), 12.5);
  EXPECT_EQ(current.observability().singular_values_size(), 3);
  EXPECT_EQ(current.observability().outliers(), 1u);
  EXPECT_FALSE(current.observability().text().empty());
  get.set_name("trackers/cal-t/calibrations/cal-aaaaaaaaaaaa");
  v1::Calibration older;
  ASSERT_TRUE(Eventually([&] { return api().GetCalibration(Ctx().get(), get, &older).ok(); }));
  EXPECT_FALSE(older.active());
  EXPECT_EQ(older.version(), 1);

  // Activation: the request goes out as the protocol says; nobody republishes -> DEADLINE_EXCEEDED.
  v1::ActivateCalibrationRequest activate;
  activate.set_name("trackers/cal-t/calibrations/cal-aaaaaaaaaaaa");
  v1::Calibration activated;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_GRPC_ERROR(api().ActivateCalibration(Ctx().get(), activate, &activated),
                    StatusCode::DEADLINE_EXCEEDED, "cal-aaaaaaaaaaaa");
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 400ms);
  bool saw_activate = false;
  ASSERT_TRUE(Eventually([&] {
    for (const auto& r : Drain(requests)) {
      saw_activate |= r.kind == ldst_CALIBRATION_REQUEST_ACTIVATE &&
                      bus::FromFixed(r.tracker_id) == "cal-t" &&
                      bus::FromFixed(r.calibration_id) == "cal-aaaaaaaaaaaa";
    }
    return saw_activate;
  }));

  // A window run: the request carries the window and the params; the peer never takes it ->
  // FAILED with UNAVAILABLE after window_run_timeout_ms.
  v1::CreateCalibrationRunRequest create;
  create.set_parent("trackers/cal-t");
  create.mutable_calibration_run()->set_model(v1::ATTITUDE_MODEL_EULER);
  create.mutable_calibration_run()->add_params("+range_bias_m");
  create.mutable_calibration_run()->mutable_window()->mutable_start_time()->set_seconds(1000);
  create.mutable_calibration_run()->mutable_window()->mutable_end_time()->set_seconds(2000);
  v1::CalibrationRun run;
  ASSERT_TRUE(api().CreateCalibrationRun(Ctx().get(), create, &run).ok());
  EXPECT_EQ(run.state(), v1::CalibrationRun::PENDING);
  ldst_CalibrationRequest seen{};
  std::string seen_params;
  ASSERT_TRUE(Eventually([&] {
    for (const auto& r : Drain(requests)) {
      if (run.name().find(bus::FromFixed(r.request_id)) != std::string::npos) {
        seen = r;
        seen_params = bus::FromDds(r.params);
        return true;
      }
    }
    return false;
  }));
  EXPECT_EQ(seen.model, ldst_ATTITUDE_MODEL_EULER);
  EXPECT_EQ(seen.window_start_ns, 1000'000'000'000LL);
  EXPECT_EQ(seen.window_end_ns, 2000'000'000'000LL);
  EXPECT_EQ(seen_params, R"({"params":["+range_bias_m"]})");
  std::vector<v1::CalibrationRun> states;
  auto context = Ctx();
  v1::WatchCalibrationRunRequest watch;
  watch.set_name(run.name());
  auto reader = api().WatchCalibrationRun(context.get(), watch);
  v1::CalibrationRun state;
  while (reader->Read(&state)) states.push_back(state);
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back().state(), v1::CalibrationRun::FAILED);
  EXPECT_EQ(states.back().error_code(), static_cast<int>(StatusCode::UNAVAILABLE));
  EXPECT_NE(states.back().error_message().find("matched but none took the run"), std::string::npos)
      << states.back().error_message();

  // Taken (a PROGRESS reply), then silent: FAILED with DEADLINE_EXCEEDED.
  auto reply_topic = bus.Topic<ldst_CalibrationReply>();
  auto replies = bus::Writer<ldst_CalibrationReply>::Create(bus.participant, reply_topic).value();
  ASSERT_TRUE(replies.WaitForReaders(1, 10s).ok());
  ASSERT_TRUE(api().CreateCalibrationRun(Ctx().get(), create, &run).ok());
  ASSERT_TRUE(Eventually([&] {
    for (const auto& r : Drain(requests)) {
      if (run.name().find(bus::FromFixed(r.request_id)) == std::string::npos) continue;
      bus::Owned<ldst_CalibrationReply> progress;
      (void)bus::CopyToFixed(progress.request_id, bus::FromFixed(r.request_id));
      (void)bus::AssignDds(progress.message, "estimating");
      (void)bus::AssignDds(progress.result, "");
      progress.kind = ldst_CALIBRATION_REPLY_PROGRESS;
      progress.progress.phase = ldst_CALIBRATION_PHASE_ESTIMATING;
      return replies.Write(progress).ok();
    }
    return false;
  }));
  states.clear();
  auto context2 = Ctx();
  watch.set_name(run.name());
  auto reader2 = api().WatchCalibrationRun(context2.get(), watch);
  while (reader2->Read(&state)) states.push_back(state);
  ASSERT_TRUE(reader2->Finish().ok());
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back().state(), v1::CalibrationRun::FAILED);
  EXPECT_EQ(states.back().error_code(), static_cast<int>(StatusCode::DEADLINE_EXCEEDED))
      << states.back().error_message();
  bool saw_running = false;
  for (const auto& s : states) saw_running |= s.state() == v1::CalibrationRun::RUNNING;
  EXPECT_TRUE(saw_running);

  // History newest first.
  v1::ListCalibrationsRequest list;
  list.set_parent("trackers/cal-t");
  v1::ListCalibrationsResponse history;
  ASSERT_TRUE(api().ListCalibrations(Ctx().get(), list, &history).ok());
  ASSERT_EQ(history.calibrations_size(), 2);
  EXPECT_EQ(history.calibrations(0).version(), 2);
  EXPECT_TRUE(history.calibrations(0).active());
  EXPECT_EQ(history.calibrations(1).version(), 1);
  EXPECT_FALSE(history.calibrations(1).active());
}

}  // namespace
}  // namespace ldst::gateway_test
