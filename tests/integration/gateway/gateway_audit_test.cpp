// The audit promise of ldst.proto (ListAuditRecords): one record per state-changing call,
// allowed or denied. The real ldst-gateway with a tokens file and its web view on 127.0.0.1; every
// rpc whose MethodRule says it changes state (access_policy.cpp) is called over gRPC on each of
// its outcomes (denied, failed, succeeded), and the web API's state-changing routes (POST
// calibrationRuns, POST :activate) likewise, including the refusals the web view answers itself
// (a role too low, a body that does not parse). Every call must have its record, with the
// caller's identity and the status it was answered. The test process is the calibration
// service's side of the bus for ActivateCalibration (real DDS, as gateway_api_test's peer): it
// republishes the calibration with a newer version when asked.
#include <atomic>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include <sys/stat.h>

#include "gateway/access_policy.hpp"
#include "gateway_test_support.hpp"
#include "messages/messages.hpp"
#include "sanitizer_slowdown.hpp"
#include "test_paths.hpp"

// clang-format off: <httplib.h> comes last (its <resolv.h> macro _res breaks Eigen's headers).
#include <httplib.h>
// clang-format on

namespace ldst::gateway_test {
namespace {

using gateway::DefaultMethodRules;
using grpc::StatusCode;

constexpr const char* kAdminToken = "tok-admin-0c4f8e2a7b19d356";
constexpr const char* kOperatorToken = "tok-operator-6a1d9e3f5b72";
constexpr const char* kViewerToken = "tok-viewer-3e8b0f2d6c91a4";

enum class Outcome { kDenied, kFailed, kSucceeded };

const char* OutcomeName(Outcome o) {
  switch (o) {
    case Outcome::kDenied:
      return "denied";
    case Outcome::kFailed:
      return "failed";
    case Outcome::kSucceeded:
      return "succeeded";
  }
  return "?";
}

/// One call and the record it must leave.
struct Case {
  std::string method;
  Outcome outcome;
  std::string over;      ///< "grpc" or "web"
  std::string identity;  ///< root | otto | vera
  std::string resource;  ///< the record's resource starts with this
  StatusCode code;       ///< what the call was answered (checked on the call too)
};

std::unique_ptr<grpc::ClientContext> As(const char* token) {
  auto context = Ctx(10s);
  context->AddMetadata("authorization", std::string("Bearer ") + token);
  return context;
}

/// The grpc code of a web API error body {"code": "NAME", ...}; OK for a 200.
StatusCode WebCode(const httplib::Result& res) {
  if (!res) return StatusCode::UNKNOWN;
  if (res->status == 200) return StatusCode::OK;
  static const std::map<std::string, StatusCode> kCodes = {
      {"\"INVALID_ARGUMENT\"", StatusCode::INVALID_ARGUMENT},
      {"\"PERMISSION_DENIED\"", StatusCode::PERMISSION_DENIED},
      {"\"NOT_FOUND\"", StatusCode::NOT_FOUND},
      {"\"UNAUTHENTICATED\"", StatusCode::UNAUTHENTICATED},
      {"\"UNAVAILABLE\"", StatusCode::UNAVAILABLE}};
  for (const auto& [name, code] : kCodes)
    if (res->body.find(name) != std::string::npos) return code;
  return StatusCode::UNKNOWN;
}

class GatewayAudit : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path tokens = dir_ / "tokens";
    std::ofstream(tokens) << kAdminToken << " root admin\n"
                          << kOperatorToken << " otto operator\n"
                          << kViewerToken << " vera viewer\n";
    ::chmod(tokens.c_str(), 0600);
    const std::string root =
        std::string(std::getenv("LDST_SOURCE_DIR")) + "/services/gateway/web/page";
    std::ofstream(dir_ / "gateway.json")
        << R"({"access": {"tokens_file": ")" << tokens.string()
        << R"("}, "calibration": {"activate_timeout_ms": 5000}, "http": {"listen": "127.0.0.1:0", "root": ")"
        << root << R"("}})";
    domain_ = RandomDomain();
    gateway_ = StartGateway(dir_.path(), domain_, dir_ / "gateway.db",
                            {"--config", (dir_ / "gateway.json").string()});
    ASSERT_GT(gateway_.port, 0);
    const std::string line = gateway_.process->WaitForLine("web page: http://127.0.0.1:", 10s);
    ASSERT_FALSE(line.empty()) << gateway_.process->Stderr();
    http_port_ = std::stoi(line.substr(std::strlen("web page: http://127.0.0.1:")));
  }

  /// POST `path` with `body` as `token`'s caller.
  httplib::Result Post(const std::string& path, const std::string& body, const char* token) {
    httplib::Client web("127.0.0.1", http_port_);
    web.set_read_timeout(15, 0);
    return web.Post(path, {{"Authorization", std::string("Bearer ") + token}}, body,
                    "application/json");
  }

  std::vector<v1::AuditRecord> Audit() {
    std::vector<v1::AuditRecord> all;
    v1::ListAuditRecordsRequest request;
    request.set_page_size(1000);
    v1::ListAuditRecordsResponse response;
    EXPECT_TRUE(gateway_.stub->ListAuditRecords(As(kAdminToken).get(), request, &response).ok());
    all.assign(response.audit_records().begin(), response.audit_records().end());
    return all;
  }

  TempDir dir_;
  int domain_ = 0;
  int http_port_ = 0;
  GatewayHandle gateway_;
};

TEST_F(GatewayAudit, EveryStateChangingCallLeavesARecordOnEveryOutcomeOverGrpcAndTheWeb) {
  // The calibration service's side: two trackers' calibrations, republished with version + 1
  // when an ACTIVATE request asks.
  TestBus bus(domain_);
  auto parameters_topic = bus.Topic<ldst_CalibrationParameters>();
  auto parameters =
      bus::Writer<ldst_CalibrationParameters>::Create(bus.participant, parameters_topic).value();
  auto request_topic = bus.Topic<ldst_CalibrationRequest>();
  std::optional<bus::Reader<ldst_CalibrationRequest>> requests =
      bus::Reader<ldst_CalibrationRequest>::Create(bus.participant, request_topic).value();
  auto publish = [&](const std::string& tracker, std::int64_t version) {
    msg::PublishedCalibration p;
    p.calibration.tracker_id = tracker;
    p.calibration.calibration_id = "cal-aaaaaaaaaaaa";
    p.calibration.model = AttitudeModel::kPaper;
    p.version = version;
    p.created_ns = NowNs();
    bus::Owned<ldst_CalibrationParameters> sample;
    ASSERT_TRUE(msg::CalibrationToIdl(p, &sample).ok());
    ASSERT_TRUE(parameters.Write(sample).ok());
  };
  for (const char* tracker : {"cal-g", "cal-w"}) {
    publish(tracker, 1);
    v1::GetCalibrationRequest get;
    get.set_name(std::string("trackers/") + tracker + "/calibrations/current");
    v1::Calibration current;
    ASSERT_TRUE(Eventually(
        [&] { return gateway_.stub->GetCalibration(As(kViewerToken).get(), get, &current).ok(); }));
  }
  std::atomic<bool> stop{false};
  std::thread peer([&] {
    std::map<std::string, std::int64_t> versions;
    while (!stop) {
      for (const auto& r : Drain(*requests)) {
        if (r.kind != ldst_CALIBRATION_REQUEST_ACTIVATE) continue;
        const std::string tracker = bus::FromFixed(r.tracker_id);
        publish(tracker, versions[tracker] = std::max<std::int64_t>(versions[tracker], 1) + 1);
      }
      std::this_thread::sleep_for(20ms);
    }
  });

  std::vector<Case> cases;
  v1::TrackerApi::Stub& api = *gateway_.stub;
  auto expect = [&](const grpc::Status& status, Case c) {
    EXPECT_EQ(status.error_code(), c.code)
        << c.method << " " << OutcomeName(c.outcome) << ": " << status.error_message();
    cases.push_back(std::move(c));
  };

  // ---- CreateReferencePoint (operator) -----------------------------------------------------
  auto create_point = [&](const char* token, const std::string& id, double lat) {
    v1::CreateReferencePointRequest request;
    request.set_reference_point_id(id);
    request.mutable_reference_point()->set_lat_deg(lat);
    request.mutable_reference_point()->set_lon_deg(11.5);
    v1::ReferencePoint response;
    return api.CreateReferencePoint(As(token).get(), request, &response);
  };
  expect(create_point(kViewerToken, "rp-denied", 48.1),
         {"CreateReferencePoint", Outcome::kDenied, "grpc", "vera", "referencePoints/rp-denied",
          StatusCode::PERMISSION_DENIED});
  expect(create_point(kOperatorToken, "rp-bad", 200.0),
         {"CreateReferencePoint", Outcome::kFailed, "grpc", "otto", "referencePoints/rp-bad",
          StatusCode::INVALID_ARGUMENT});
  expect(create_point(kOperatorToken, "rp-ok", 48.1),
         {"CreateReferencePoint", Outcome::kSucceeded, "grpc", "otto", "referencePoints/rp-ok",
          StatusCode::OK});
  // Once the escape of issue 23: ALREADY_EXISTS skipped the record.
  expect(create_point(kOperatorToken, "rp-ok", 48.1),
         {"CreateReferencePoint", Outcome::kFailed, "grpc", "otto", "referencePoints/rp-ok",
          StatusCode::ALREADY_EXISTS});

  // ---- DeleteReferencePoint (admin) --------------------------------------------------------
  auto delete_point = [&](const char* token, const std::string& id) {
    v1::DeleteReferencePointRequest request;
    request.set_name("referencePoints/" + id);
    v1::DeleteReferencePointResponse response;
    return api.DeleteReferencePoint(As(token).get(), request, &response);
  };
  expect(delete_point(kOperatorToken, "rp-ok"),
         {"DeleteReferencePoint", Outcome::kDenied, "grpc", "otto", "referencePoints/rp-ok",
          StatusCode::PERMISSION_DENIED});
  expect(delete_point(kAdminToken, "rp-none"),
         {"DeleteReferencePoint", Outcome::kFailed, "grpc", "root", "referencePoints/rp-none",
          StatusCode::NOT_FOUND});
  expect(delete_point(kAdminToken, "rp-ok"), {"DeleteReferencePoint", Outcome::kSucceeded, "grpc",
                                              "root", "referencePoints/rp-ok", StatusCode::OK});

  // ---- CreateCalibrationRun (operator) -----------------------------------------------------
  auto create_run = [&](const char* token, const std::string& tracker, bool with_run) {
    v1::CreateCalibrationRunRequest request;
    request.set_parent("trackers/" + tracker);
    if (with_run) request.mutable_calibration_run()->mutable_collect()->set_count(5);
    v1::CalibrationRun response;
    return api.CreateCalibrationRun(As(token).get(), request, &response);
  };
  expect(create_run(kViewerToken, "g-denied", true),
         {"CreateCalibrationRun", Outcome::kDenied, "grpc", "vera", "trackers/g-denied",
          StatusCode::PERMISSION_DENIED});
  expect(create_run(kOperatorToken, "g-bad", false),
         {"CreateCalibrationRun", Outcome::kFailed, "grpc", "otto", "trackers/g-bad",
          StatusCode::INVALID_ARGUMENT});
  expect(create_run(kOperatorToken, "g-ok", true),
         {"CreateCalibrationRun", Outcome::kSucceeded, "grpc", "otto",
          "trackers/g-ok/calibrationRuns/run-", StatusCode::OK});

  // ---- CreateNetworkCalibrationRun (operator) ----------------------------------------------
  auto create_network = [&](const char* token, std::vector<std::string> trackers) {
    v1::CreateNetworkCalibrationRunRequest request;
    v1::NetworkCalibrationRun* run = request.mutable_network_calibration_run();
    for (const std::string& t : trackers) run->add_trackers("trackers/" + t);
    run->mutable_collect()->set_count(5);
    v1::NetworkCalibrationRun response;
    return api.CreateNetworkCalibrationRun(As(token).get(), request, &response);
  };
  expect(create_network(kViewerToken, {"n1"}),
         {"CreateNetworkCalibrationRun", Outcome::kDenied, "grpc", "vera", "networkCalibrationRuns",
          StatusCode::PERMISSION_DENIED});
  expect(create_network(kOperatorToken, {}),
         {"CreateNetworkCalibrationRun", Outcome::kFailed, "grpc", "otto", "networkCalibrationRuns",
          StatusCode::INVALID_ARGUMENT});
  expect(create_network(kOperatorToken, {"n1", "n2"}),
         {"CreateNetworkCalibrationRun", Outcome::kSucceeded, "grpc", "otto",
          "networkCalibrationRuns/netrun-", StatusCode::OK});

  // ---- ActivateCalibration (admin) ---------------------------------------------------------
  auto activate = [&](const char* token, const std::string& name) {
    v1::ActivateCalibrationRequest request;
    request.set_name(name);
    v1::Calibration response;
    return api.ActivateCalibration(As(token).get(), request, &response);
  };
  const std::string cal_g = "trackers/cal-g/calibrations/cal-aaaaaaaaaaaa";
  expect(activate(kOperatorToken, cal_g), {"ActivateCalibration", Outcome::kDenied, "grpc", "otto",
                                           cal_g, StatusCode::PERMISSION_DENIED});
  expect(activate(kAdminToken, "trackers/cal-g/calibrations/cal-none"),
         {"ActivateCalibration", Outcome::kFailed, "grpc", "root",
          "trackers/cal-g/calibrations/cal-none", StatusCode::NOT_FOUND});
  expect(activate(kAdminToken, cal_g),
         {"ActivateCalibration", Outcome::kSucceeded, "grpc", "root", cal_g, StatusCode::OK});

  // ---- the web API's state-changing routes -------------------------------------------------
  auto web = [&](const httplib::Result& res, Case c) {
    EXPECT_EQ(WebCode(res), c.code) << c.method << " over the web, " << OutcomeName(c.outcome)
                                    << ": " << (res ? res->body : "no answer");
    cases.push_back(std::move(c));
  };
  const std::string runs = "/api/v1/trackers/";
  web(Post(runs + "w-denied/calibrationRuns", R"({"collect": {"count": 5}})", kViewerToken),
      {"CreateCalibrationRun", Outcome::kDenied, "web", "vera", "trackers/w-denied",
       StatusCode::PERMISSION_DENIED});
  // Refused by the web view itself: the body is no CalibrationRun.
  web(Post(runs + "w-body/calibrationRuns", R"({"collect": )", kOperatorToken),
      {"CreateCalibrationRun", Outcome::kFailed, "web", "otto", "trackers/w-body",
       StatusCode::INVALID_ARGUMENT});
  web(Post(runs + "w-bad/calibrationRuns", R"({"collect": {"count": 1}})", kOperatorToken),
      {"CreateCalibrationRun", Outcome::kFailed, "web", "otto", "trackers/w-bad",
       StatusCode::INVALID_ARGUMENT});
  web(Post(runs + "w-ok/calibrationRuns", R"({"collect": {"count": 5}})", kOperatorToken),
      {"CreateCalibrationRun", Outcome::kSucceeded, "web", "otto",
       "trackers/w-ok/calibrationRuns/run-", StatusCode::OK});
  const std::string cal_w = "trackers/cal-w/calibrations/cal-aaaaaaaaaaaa";
  web(Post("/api/v1/" + cal_w + ":activate", "", kOperatorToken),
      {"ActivateCalibration", Outcome::kDenied, "web", "otto", cal_w,
       StatusCode::PERMISSION_DENIED});
  web(Post("/api/v1/trackers/cal-w/calibrations/cal-none:activate", "", kAdminToken),
      {"ActivateCalibration", Outcome::kFailed, "web", "root",
       "trackers/cal-w/calibrations/cal-none", StatusCode::NOT_FOUND});
  web(Post("/api/v1/" + cal_w + ":activate", "", kAdminToken),
      {"ActivateCalibration", Outcome::kSucceeded, "web", "root", cal_w, StatusCode::OK});
  stop = true;
  peer.join();

  // A failure after the call was taken out of its handler (ActivateCalibration with no
  // calibration service reading requests): answered at once, and recorded.
  requests.reset();
  std::this_thread::sleep_for(1s);  // the gateway's writer sees the reader go
  const auto t0 = std::chrono::steady_clock::now();
  expect(activate(kAdminToken, cal_g),
         {"ActivateCalibration", Outcome::kFailed, "grpc", "root", cal_g, StatusCode::UNAVAILABLE});
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);

  // Every state-changing rpc of the policy has all three outcomes over gRPC.
  std::set<std::pair<std::string, Outcome>> covered;
  for (const Case& c : cases)
    if (c.over == "grpc") covered.insert({c.method, c.outcome});
  for (const auto& [method, rule] : DefaultMethodRules()) {
    if (!rule.changes_state) continue;
    for (Outcome o : {Outcome::kDenied, Outcome::kFailed, Outcome::kSucceeded})
      EXPECT_EQ(covered.count({method, o}), 1u)
          << method << " changes state but the test has no " << OutcomeName(o) << " call of it";
  }

  // Each call has its own record: same method, identity, resource and status; no record twice.
  std::vector<v1::AuditRecord> records = Audit();
  std::vector<bool> used(records.size(), false);
  for (const Case& c : cases) {
    bool found = false;
    for (std::size_t i = 0; i < records.size() && !found; ++i) {
      const v1::AuditRecord& r = records[i];
      if (used[i] || r.method() != c.method || r.identity() != c.identity ||
          r.resource().rfind(c.resource, 0) != 0 || r.status_code() != static_cast<int>(c.code))
        continue;
      used[i] = found = true;
    }
    EXPECT_TRUE(found) << "no audit record of " << c.method << " " << OutcomeName(c.outcome)
                       << " over " << c.over << " by " << c.identity << " on " << c.resource
                       << " (code " << c.code << ")";
  }
  // Nothing but these calls changed state, so there is no other record.
  EXPECT_EQ(records.size(), cases.size());
}

}  // namespace
}  // namespace ldst::gateway_test
