// Access control of the real ldst-gateway on 127.0.0.1 (issue 11, "Access -> gRPC"): TLS from
// certificate files made at test time (deploy/security/make-grpc-certs.sh, openssl), mutual TLS,
// bearer tokens from a file, per-method roles, the audit log through ListAuditRecords, and the
// refusal of plaintext on a non-loopback address without --insecure.
#include <cstdlib>

#include <sys/stat.h>

#include "gateway_test_support.hpp"
#include "test_paths.hpp"

namespace ldst::gateway_test {
namespace {

using grpc::StatusCode;

constexpr const char* kAdminToken = "tok-admin-5f1c0e7d9a2b4c68";
constexpr const char* kOperatorToken = "tok-operator-0b7e3a91c4d2";
constexpr const char* kViewerToken = "tok-viewer-77d2c91e04ab5f";

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class GatewayAccess : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string script =
        std::string(std::getenv("LDST_SOURCE_DIR")) + "/deploy/security/make-grpc-certs.sh";
    const std::string command =
        "bash '" + script + "' '" + (dir_ / "pki").string() + "' admin operator viewer >/dev/null";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    tokens_ = dir_ / "tokens";
    std::ofstream(tokens_) << "# token identity role\n"
                           << kAdminToken << " root admin\n"
                           << kOperatorToken << " otto operator\n"
                           << kViewerToken << " vera viewer\n";
    ::chmod(tokens_.c_str(), 0600);
    domain_ = RandomDomain();
  }

  fs::path Pki(const std::string& name) const { return dir_ / "pki" / name; }

  /// Writes the config: TLS (server cert, client CA), the tokens file, certificate roles.
  fs::path Config() const {
    const fs::path config = dir_ / "gateway.json";
    std::ofstream(config) << R"({"tls": {"cert_file": ")" << Pki("server.crt").string()
                          << R"(", "key_file": ")" << Pki("server.key").string()
                          << R"(", "client_ca_file": ")" << Pki("ca.crt").string()
                          << R"("}, "access": {"tokens_file": ")" << tokens_.string()
                          << R"(", "certificates": {"ldst-admin": "admin", )"
                          << R"("ldst-operator": "operator", "ldst-viewer": "viewer"}}})";
    return config;
  }

  /// The gateway with TLS; `port_` is its port.
  void Start() {
    gateway_ =
        StartGateway(dir_.path(), domain_, dir_ / "gateway.db", {"--config", Config().string()});
    ASSERT_GT(gateway_.port, 0);
  }

  /// A TLS stub that trusts the test CA; `client` names a client-<client>.crt/.key pair or the
  /// rogue client ("rogue"); "" = no client certificate.
  std::unique_ptr<v1::TrackerApi::Stub> Tls(const std::string& client = "") const {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = ReadFile(Pki("ca.crt"));
    if (!client.empty()) {
      const std::string base = client == "rogue" ? "rogue-client" : "client-" + client;
      ssl.pem_cert_chain = ReadFile(Pki(base + ".crt"));
      ssl.pem_private_key = ReadFile(Pki(base + ".key"));
    }
    return v1::TrackerApi::NewStub(grpc::CreateChannel("127.0.0.1:" + std::to_string(gateway_.port),
                                                       grpc::SslCredentials(ssl)));
  }

  static std::unique_ptr<grpc::ClientContext> As(const char* token) {
    auto context = Ctx(5s);
    if (token != nullptr) context->AddMetadata("authorization", std::string("Bearer ") + token);
    return context;
  }

  static grpc::Status List(v1::TrackerApi::Stub& stub, const char* token) {
    v1::ListTrackersResponse response;
    return stub.ListTrackers(As(token).get(), v1::ListTrackersRequest{}, &response);
  }
  static grpc::Status Create(v1::TrackerApi::Stub& stub, const char* token, const std::string& id) {
    v1::CreateReferencePointRequest request;
    request.set_reference_point_id(id);
    request.mutable_reference_point()->set_lat_deg(48.1);
    request.mutable_reference_point()->set_lon_deg(11.5);
    v1::ReferencePoint response;
    return stub.CreateReferencePoint(As(token).get(), request, &response);
  }
  static grpc::Status Delete(v1::TrackerApi::Stub& stub, const char* token, const std::string& id) {
    v1::DeleteReferencePointRequest request;
    request.set_name("referencePoints/" + id);
    v1::DeleteReferencePointResponse response;
    return stub.DeleteReferencePoint(As(token).get(), request, &response);
  }
  static grpc::Status Activate(v1::TrackerApi::Stub& stub, const char* token) {
    v1::ActivateCalibrationRequest request;
    request.set_name("trackers/t1/calibrations/cal-none");
    v1::Calibration response;
    return stub.ActivateCalibration(As(token).get(), request, &response);
  }
  static std::vector<v1::AuditRecord> Audit(v1::TrackerApi::Stub& stub, grpc::Status* status) {
    std::vector<v1::AuditRecord> all;
    v1::ListAuditRecordsRequest request;
    request.set_page_size(3);  // several pages
    for (int page = 0; page < 100; ++page) {
      v1::ListAuditRecordsResponse response;
      *status = stub.ListAuditRecords(As(kAdminToken).get(), request, &response);
      if (!status->ok()) break;
      all.insert(all.end(), response.audit_records().begin(), response.audit_records().end());
      if (response.next_page_token().empty()) break;
      request.set_page_token(response.next_page_token());
    }
    return all;
  }

  TempDir dir_;
  fs::path tokens_;
  int domain_ = 0;
  GatewayHandle gateway_;
};

TEST_F(GatewayAccess, TlsTokensAndRolesAllowAndDenyAndPlaintextFails) {
  Start();
  auto tls = Tls();
  // Plaintext to the TLS port: the handshake fails, no answer.
  EXPECT_EQ(List(*gateway_.stub, kAdminToken).error_code(), StatusCode::UNAVAILABLE);
  // TLS without credentials, and with a wrong token.
  EXPECT_GRPC_ERROR(List(*tls, nullptr), StatusCode::UNAUTHENTICATED, "ListTrackers needs role");
  EXPECT_GRPC_ERROR(List(*tls, "tok-wrong-000000000000000"), StatusCode::UNAUTHENTICATED,
                    "not a known bearer token");
  {  // A stream is checked too.
    auto context = As(nullptr);
    auto stream = tls->StreamTargetPositions(context.get(), v1::StreamTargetPositionsRequest{});
    v1::TargetPosition position;
    EXPECT_FALSE(stream->Read(&position));
    EXPECT_GRPC_ERROR(stream->Finish(), StatusCode::UNAUTHENTICATED, "StreamTargetPositions");
  }
  // viewer: reads, no writes.
  EXPECT_TRUE(List(*tls, kViewerToken).ok());
  EXPECT_GRPC_ERROR(Create(*tls, kViewerToken, "R1"), StatusCode::PERMISSION_DENIED,
                    "CreateReferencePoint needs role operator; vera (token) has role viewer");
  // operator: reference points and runs, no deletion or activation.
  EXPECT_TRUE(Create(*tls, kOperatorToken, "R1").ok());
  v1::CreateCalibrationRunRequest run_request;
  run_request.set_parent("trackers/t1");
  run_request.mutable_calibration_run()->mutable_collect()->set_count(5);
  v1::CalibrationRun run;
  ASSERT_TRUE(tls->CreateCalibrationRun(As(kOperatorToken).get(), run_request, &run).ok());
  EXPECT_GRPC_ERROR(Delete(*tls, kOperatorToken, "R1"), StatusCode::PERMISSION_DENIED,
                    "needs role admin");
  EXPECT_GRPC_ERROR(Activate(*tls, kOperatorToken), StatusCode::PERMISSION_DENIED,
                    "needs role admin");
  // admin: deletion and activation (no such calibration here: NOT_FOUND, past the check).
  EXPECT_TRUE(Delete(*tls, kAdminToken, "R1").ok());
  EXPECT_EQ(Activate(*tls, kAdminToken).error_code(), StatusCode::NOT_FOUND);
  // The audit log is admin only.
  v1::ListAuditRecordsResponse denied;
  EXPECT_EQ(tls->ListAuditRecords(As(kOperatorToken).get(), {}, &denied).error_code(),
            StatusCode::PERMISSION_DENIED);

  grpc::Status status;
  const std::vector<v1::AuditRecord> audit = Audit(*tls, &status);
  ASSERT_TRUE(status.ok()) << status.error_message();
  // Newest first: every state-changing call, allowed or denied; reads are not audited.
  struct Expected {
    const char* identity;
    const char* method;
    std::string resource;
    StatusCode code;
  };
  const std::vector<Expected> expected = {
      {"root", "ActivateCalibration", "trackers/t1/calibrations/cal-none", StatusCode::NOT_FOUND},
      {"root", "DeleteReferencePoint", "referencePoints/R1", StatusCode::OK},
      {"otto", "ActivateCalibration", "trackers/t1/calibrations/cal-none",
       StatusCode::PERMISSION_DENIED},
      {"otto", "DeleteReferencePoint", "referencePoints/R1", StatusCode::PERMISSION_DENIED},
      {"otto", "CreateCalibrationRun", run.name(), StatusCode::OK},
      {"otto", "CreateReferencePoint", "referencePoints/R1", StatusCode::OK},
      {"vera", "CreateReferencePoint", "referencePoints/R1", StatusCode::PERMISSION_DENIED}};
  ASSERT_EQ(audit.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(audit[i].identity(), expected[i].identity);
    EXPECT_EQ(audit[i].identity_source(), "token");
    EXPECT_EQ(audit[i].method(), expected[i].method);
    EXPECT_EQ(audit[i].resource(), expected[i].resource);
    EXPECT_EQ(audit[i].status_code(), static_cast<int>(expected[i].code));
    EXPECT_GT(audit[i].time().seconds(), 1700000000);
  }
  EXPECT_EQ(audit[0].role(), "admin");
  EXPECT_NE(audit[3].status_message().find("needs role admin"), std::string::npos);
  // Denials are logged with the identity.
  EXPECT_TRUE(Eventually([&] {
    const std::string log = gateway_.process->Stderr();
    return log.find("\"access_denied\"") != std::string::npos &&
           log.find("\"identity\":\"vera\"") != std::string::npos;
  }));
  EXPECT_EQ(gateway_.Stop(), 0);
}

TEST_F(GatewayAccess, ClientCertificatesIdentifyAndAForeignCaIsRefused) {
  Start();
  auto op = Tls("operator");
  EXPECT_TRUE(Create(*op, nullptr, "R2").ok());
  EXPECT_GRPC_ERROR(Delete(*op, nullptr, "R2"), StatusCode::PERMISSION_DENIED,
                    "ldst-operator (certificate) has role operator");
  auto viewer = Tls("viewer");
  EXPECT_TRUE(List(*viewer, nullptr).ok());
  EXPECT_EQ(Create(*viewer, nullptr, "R3").error_code(), StatusCode::PERMISSION_DENIED);
  // A token wins over the certificate it comes with.
  EXPECT_TRUE(Delete(*viewer, kAdminToken, "R2").ok());
  // A certificate signed by another CA (same CN as the admin's): the handshake fails.
  auto rogue = Tls("rogue");
  EXPECT_EQ(List(*rogue, nullptr).error_code(), StatusCode::UNAVAILABLE);
  EXPECT_EQ(Delete(*rogue, nullptr, "R2").error_code(), StatusCode::UNAVAILABLE);

  grpc::Status status;
  const std::vector<v1::AuditRecord> audit = Audit(*Tls("admin"), &status);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(audit.size(), 4u);
  EXPECT_EQ(audit[3].identity(), "ldst-operator");
  EXPECT_EQ(audit[3].identity_source(), "certificate");
  EXPECT_EQ(audit[3].status_code(), 0);
  EXPECT_EQ(audit[1].identity(), "ldst-viewer");
  EXPECT_EQ(audit[1].status_code(), static_cast<int>(StatusCode::PERMISSION_DENIED));
  EXPECT_EQ(audit[0].identity(), "root");
  EXPECT_EQ(gateway_.Stop(), 0);
}

TEST_F(GatewayAccess, PlaintextOnANonLoopbackAddressNeedsInsecure) {
  // 192.0.2.1 (TEST-NET-1) is no local address: past the check, binding fails (exit 1) without
  // a packet leaving the host; the check itself refuses first (exit 2).
  auto run = [&](std::vector<std::string> extra, const std::string& tag) {
    std::vector<std::string> args = {"--listen", "192.0.2.1:0",
                                     "--db",     (dir_ / (tag + ".db")).string(),
                                     "--domain", std::to_string(domain_)};
    args.insert(args.end(), extra.begin(), extra.end());
    auto p = ChildProcess::Start(test_paths::kGateway, args, dir_ / tag, false);
    const int code = p->Wait(30s);
    return std::make_pair(code, p->Stderr());
  };
  const auto [refused, refused_log] = run({}, "plain");
  EXPECT_EQ(refused, 2) << refused_log;
  EXPECT_NE(refused_log.find("not a loopback address"), std::string::npos) << refused_log;
  EXPECT_NE(refused_log.find("--insecure"), std::string::npos) << refused_log;
  EXPECT_FALSE(fs::exists(dir_ / "plain.db"));  // refused before anything was opened

  const auto [insecure, insecure_log] = run({"--insecure"}, "insecure");
  EXPECT_EQ(insecure, 1) << insecure_log;
  EXPECT_NE(insecure_log.find("cannot listen on 192.0.2.1:0"), std::string::npos) << insecure_log;

  const auto [tls, tls_log] = run({"--config", Config().string()}, "tls");
  EXPECT_EQ(tls, 1) << tls_log;
  EXPECT_NE(tls_log.find("cannot listen on 192.0.2.1:0"), std::string::npos) << tls_log;
  // A tokens file others may read is refused (exit 2, naming the member).
  ::chmod(tokens_.c_str(), 0644);
  const auto [loose, loose_log] = run({"--config", Config().string()}, "loose");
  EXPECT_EQ(loose, 2) << loose_log;
  EXPECT_NE(loose_log.find("access.tokens_file"), std::string::npos) << loose_log;
  EXPECT_NE(loose_log.find("chmod 600"), std::string::npos) << loose_log;
}

}  // namespace
}  // namespace ldst::gateway_test
