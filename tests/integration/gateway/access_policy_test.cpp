// gateway::AccessPolicy: the tokens file (a real file), identities, the per-method roles and
// their coverage of every rpc of ldst.v1.TrackerApi (checked against the generated descriptor).
#include "gateway/access_policy.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "ldst/v1/ldst.grpc.pb.h"

namespace ldst::gateway {
namespace {

namespace fs = std::filesystem;

constexpr const char* kAdminToken = "admin-token-0123456789";
constexpr const char* kViewerToken = "viewer-token-0123456789";
// sha256("operator-token-0123456789"), as `printf %s TOKEN | sha256sum` prints it.
constexpr const char* kOperatorToken = "operator-token-0123456789";

class AccessPolicyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ldst_access_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text, mode_t mode = 0600) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    ::chmod(path.c_str(), mode);
    return path;
  }
  std::string TokensFile() {
    return Write("tokens", std::string("# token identity role\n") + kAdminToken +
                               " root admin\n\n" + kViewerToken + " vera viewer\n" +
                               "sha256:" + Sha256Hex(kOperatorToken) + " otto operator\n");
  }
  static std::string Sha256Hex(const std::string& text) {
    // The test computes the digest with the openssl tool, not with the code under test.
    const std::string command = "printf %s '" + text + "' | openssl dgst -sha256 -r";
    FILE* pipe = ::popen(command.c_str(), "r");
    char out[128] = {};
    const std::size_t n = pipe ? std::fread(out, 1, sizeof out - 1, pipe) : 0;
    if (pipe) ::pclose(pipe);
    return std::string(out, n).substr(0, 64);
  }
  fs::path dir_;
};

TEST(AccessPolicyRules, EveryRpcOfTheProtoHasARoleAndNoRuleIsStale) {
  const google::protobuf::ServiceDescriptor* service =
      v1::ListTrackersRequest::descriptor()->file()->FindServiceByName("TrackerApi");
  ASSERT_NE(service, nullptr);
  for (int i = 0; i < service->method_count(); ++i) {
    const std::string& name = service->method(i)->name();
    EXPECT_EQ(DefaultMethodRules().count(name), 1u) << name << " has no role in access_policy.cpp";
  }
  for (const auto& [name, rule] : DefaultMethodRules())
    EXPECT_NE(service->FindMethodByName(name), nullptr) << name << " is not an rpc";
  // The split: reads viewer; reference points and runs operator; activation, deletion
  // admin. Every state-changing method is audited.
  const auto& rules = DefaultMethodRules();
  EXPECT_EQ(rules.at("ListTrackers").role, Role::kViewer);
  EXPECT_EQ(rules.at("StreamTargetPositions").role, Role::kViewer);
  EXPECT_EQ(rules.at("CreateReferencePoint").role, Role::kOperator);
  EXPECT_EQ(rules.at("CreateCalibrationRun").role, Role::kOperator);
  EXPECT_EQ(rules.at("CreateNetworkCalibrationRun").role, Role::kOperator);
  EXPECT_EQ(rules.at("GetNetworkCalibrationRun").role, Role::kViewer);
  EXPECT_EQ(rules.at("DeleteReferencePoint").role, Role::kAdmin);
  EXPECT_EQ(rules.at("ActivateCalibration").role, Role::kAdmin);
  EXPECT_EQ(rules.at("ListAuditRecords").role, Role::kAdmin);
  for (const char* m : {"CreateReferencePoint", "DeleteReferencePoint", "CreateCalibrationRun",
                        "CreateNetworkCalibrationRun", "ActivateCalibration"})
    EXPECT_TRUE(rules.at(m).changes_state) << m;
  for (const auto& [name, rule] : rules) {
    if (name.rfind("Get", 0) == 0 || name.rfind("List", 0) == 0) {
      EXPECT_FALSE(rule.changes_state) << name;
    }
  }
}

TEST_F(AccessPolicyTest, TokensIdentifyTheirOwnerAndRole) {
  AccessOptions options;
  options.tokens_file = TokensFile();
  Result<AccessPolicy> policy = AccessPolicy::Create(options, false);
  ASSERT_TRUE(policy.ok()) << policy.status().ToString();
  EXPECT_EQ(policy->anonymous_role(), Role::kNone);

  AccessDecision admin =
      policy->Authorize("DeleteReferencePoint", std::string("Bearer ") + kAdminToken, {});
  EXPECT_TRUE(admin.status.ok()) << admin.status.ToString();
  EXPECT_EQ(admin.identity.name, "root");
  EXPECT_EQ(admin.identity.source, IdentitySource::kToken);

  AccessDecision op =
      policy->Authorize("CreateCalibrationRun", std::string("bearer ") + kOperatorToken, {});
  EXPECT_TRUE(op.status.ok()) << op.status.ToString();
  EXPECT_EQ(op.identity.name, "otto");
  AccessDecision op_delete =
      policy->Authorize("DeleteReferencePoint", std::string("Bearer ") + kOperatorToken, {});
  EXPECT_EQ(op_delete.status.code(), StatusCode::kPermissionDenied);
  EXPECT_NE(op_delete.status.message().find("needs role admin"), std::string::npos);
  EXPECT_NE(op_delete.status.message().find("otto"), std::string::npos);

  AccessDecision viewer =
      policy->Authorize("ListTrackers", std::string("Bearer ") + kViewerToken, {});
  EXPECT_TRUE(viewer.status.ok());
  EXPECT_EQ(policy->Authorize("CreateReferencePoint", std::string("Bearer ") + kViewerToken, {})
                .status.code(),
            StatusCode::kPermissionDenied);

  // A wrong token, a token with its last character changed, and no credentials at all.
  std::string near = kAdminToken;
  near.back() = 'X';
  for (const std::string& header :
       {std::string("Bearer nope-nope-nope-nope"), "Bearer " + near, std::string(kAdminToken)}) {
    AccessDecision bad = policy->Authorize("ListTrackers", header, {});
    EXPECT_EQ(bad.status.code(), StatusCode::kUnauthenticated) << header;
  }
  EXPECT_EQ(policy->Authorize("ListTrackers", std::nullopt, {}).status.code(),
            StatusCode::kUnauthenticated);
  // An unknown token never falls back to a certificate.
  AccessOptions with_certs = options;
  with_certs.certificate_roles["alice"] = Role::kAdmin;
  Result<AccessPolicy> both = AccessPolicy::Create(with_certs, true);
  ASSERT_TRUE(both.ok());
  EXPECT_EQ(
      both->Authorize("ListTrackers", std::string("Bearer wrong-wrong-wrong-wrong"), {"alice"})
          .status.code(),
      StatusCode::kUnauthenticated);
}

TEST_F(AccessPolicyTest, CertificateNamesAndTheAnonymousDefault) {
  AccessOptions options;
  options.certificate_roles["ops.example"] = Role::kOperator;
  Result<AccessPolicy> policy = AccessPolicy::Create(options, true);
  ASSERT_TRUE(policy.ok());
  // The second name (e.g. the CN after the SANs) is listed: it wins.
  AccessDecision ops =
      policy->Authorize("CreateReferencePoint", std::nullopt, {"unlisted.example", "ops.example"});
  EXPECT_TRUE(ops.status.ok()) << ops.status.ToString();
  EXPECT_EQ(ops.identity.name, "ops.example");
  EXPECT_EQ(ops.identity.source, IdentitySource::kCertificate);
  // A verified certificate that is not listed: known, but no role.
  AccessDecision stranger = policy->Authorize("ListTrackers", std::nullopt, {"stranger"});
  EXPECT_EQ(stranger.status.code(), StatusCode::kPermissionDenied);
  EXPECT_EQ(stranger.identity.name, "stranger");
  EXPECT_EQ(policy->Authorize("ListTrackers", std::nullopt, {}).status.code(),
            StatusCode::kUnauthenticated);

  // No authentication configured at all: anonymous is admin (the open, loopback default).
  Result<AccessPolicy> open = AccessPolicy::Create(AccessOptions{}, false);
  ASSERT_TRUE(open.ok());
  EXPECT_FALSE(open->authentication_configured());
  AccessDecision anyone = open->Authorize("ActivateCalibration", std::nullopt, {});
  EXPECT_TRUE(anyone.status.ok());
  EXPECT_EQ(anyone.identity.source, IdentitySource::kAnonymous);
  // An explicit anonymous role and a method override.
  AccessOptions viewer_default;
  viewer_default.anonymous_role = Role::kViewer;
  viewer_default.method_roles["ListTrackers"] = Role::kOperator;
  Result<AccessPolicy> narrowed = AccessPolicy::Create(viewer_default, false);
  ASSERT_TRUE(narrowed.ok());
  EXPECT_EQ(narrowed->Authorize("ListTrackers", std::nullopt, {}).status.code(),
            StatusCode::kPermissionDenied);
  EXPECT_TRUE(narrowed->Authorize("GetTracker", std::nullopt, {}).status.ok());
  EXPECT_EQ(narrowed->Check("NoSuchMethod", Identity{"root", Role::kAdmin, IdentitySource::kToken})
                .code(),
            StatusCode::kPermissionDenied);
}

TEST_F(AccessPolicyTest, BadTokensFilesAndConfigAreClearErrors) {
  auto error = [&](const std::string& text, mode_t mode = 0600) {
    AccessOptions options;
    options.tokens_file = Write("bad", text, mode);
    Result<AccessPolicy> policy = AccessPolicy::Create(options, false);
    return policy.ok() ? std::string("ok") : policy.status().ToString();
  };
  EXPECT_NE(error("short alice admin\n").find("bad:1: token: shorter than 16"), std::string::npos);
  EXPECT_NE(error("# c\nabcdefghijklmnopq alice\n").find("bad:2: expected"), std::string::npos);
  EXPECT_NE(error("abcdefghijklmnopq alice root\n").find("role: expected"), std::string::npos);
  EXPECT_NE(error("abcdefghijklmnopq al/ice admin\n").find("identity"), std::string::npos);
  EXPECT_NE(error("abcdefghijklmnopq a admin extra\n").find("unexpected text"), std::string::npos);
  EXPECT_NE(error("sha256:abcd a admin\n").find("64 hex"), std::string::npos);
  EXPECT_NE(error("abcdefghijklmnopq a admin\nabcdefghijklmnopq b viewer\n").find("listed twice"),
            std::string::npos);
  EXPECT_NE(error("abcdefghijklmnopq a admin\n", 0644).find("chmod 600"), std::string::npos);
  EXPECT_EQ(error("abcdefghijklmnopq a admin\n"), "ok");

  AccessOptions missing;
  missing.tokens_file = (dir_ / "absent").string();
  EXPECT_EQ(AccessPolicy::Create(missing, false).status().code(), StatusCode::kIoError);
  AccessOptions typo;
  typo.method_roles["ListTracker"] = Role::kViewer;
  Result<AccessPolicy> bad_method = AccessPolicy::Create(typo, false);
  ASSERT_FALSE(bad_method.ok());
  EXPECT_NE(bad_method.status().message().find("access.methods.ListTracker"), std::string::npos);
}

TEST(BearerToken, OnlyTheBearerSchemeWithAToken) {
  EXPECT_EQ(BearerToken("Bearer abc").value_or(""), "abc");
  EXPECT_EQ(BearerToken("BEARER  abc ").value_or(""), "abc");
  EXPECT_FALSE(BearerToken("Basic abc").has_value());
  EXPECT_FALSE(BearerToken("Bearer ").has_value());
  EXPECT_FALSE(BearerToken("Bearer    ").has_value());
  EXPECT_FALSE(BearerToken("").has_value());
}

// GET /metrics is checked as the rule "Metrics" (WebResourceRules): a viewer's token, or
// anonymous where the policy gives anonymous a role; access.methods may change it.
TEST_F(AccessPolicyTest, MetricsNeedsAViewer) {
  ASSERT_EQ(WebResourceRules().count(std::string(kMetricsRule)), 1u);
  EXPECT_EQ(WebResourceRules().at(std::string(kMetricsRule)).role, Role::kViewer);
  AccessOptions options;
  options.tokens_file = TokensFile();
  Result<AccessPolicy> policy = AccessPolicy::Create(options, false);
  ASSERT_TRUE(policy.ok()) << policy.status().ToString();
  EXPECT_TRUE(
      policy->Authorize(kMetricsRule, std::string("Bearer ") + kViewerToken, {}).status.ok());
  EXPECT_EQ(policy->Authorize(kMetricsRule, std::nullopt, {}).status.code(),
            StatusCode::kUnauthenticated);
  Result<AccessPolicy> open = AccessPolicy::Create(AccessOptions{}, false);  // loopback default
  ASSERT_TRUE(open.ok());
  EXPECT_TRUE(open->Authorize(kMetricsRule, std::nullopt, {}).status.ok());
  AccessOptions raised = options;
  raised.method_roles[std::string(kMetricsRule)] = Role::kAdmin;
  Result<AccessPolicy> admin_only = AccessPolicy::Create(raised, false);
  ASSERT_TRUE(admin_only.ok()) << admin_only.status().ToString();
  EXPECT_EQ(
      admin_only->Authorize(kMetricsRule, std::string("Bearer ") + kViewerToken, {}).status.code(),
      StatusCode::kPermissionDenied);
}

}  // namespace
}  // namespace ldst::gateway
