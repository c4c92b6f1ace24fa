#include "gateway/grpc_access.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gateway/api_util.hpp"

namespace ldst::gateway {
namespace {

Result<std::string> ReadPem(const std::string& member, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError("tls." + member + ": cannot read " + path);
  std::ostringstream text;
  text << in.rdbuf();
  if (text.str().find("-----BEGIN ") == std::string::npos)
    return InvalidArgument("tls." + member + ": " + path + " holds no PEM block");
  return text.str();
}

std::string_view HostOf(std::string_view listen) {
  const std::size_t colon = listen.rfind(':');
  std::string_view host = colon == std::string_view::npos ? listen : listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  return host;
}

}  // namespace

Status ValidateTls(const TlsOptions& tls) {
  if (tls.cert_file.empty() != tls.key_file.empty())
    return InvalidArgument("tls: cert_file and key_file go together (one is empty)");
  if (!tls.enabled() && !tls.client_ca_file.empty())
    return InvalidArgument("tls.client_ca_file: needs tls.cert_file and tls.key_file");
  if (!tls.enabled() && tls.require_client_certificate)
    return InvalidArgument("tls.require_client_certificate: needs tls.client_ca_file");
  if (tls.require_client_certificate && tls.client_ca_file.empty())
    return InvalidArgument("tls.require_client_certificate: needs tls.client_ca_file");
  for (const auto& [member, path] :
       {std::pair<const char*, const std::string&>{"cert_file", tls.cert_file},
        {"key_file", tls.key_file},
        {"client_ca_file", tls.client_ca_file}}) {
    std::error_code ec;
    if (!path.empty() && !std::filesystem::is_regular_file(path, ec))
      return InvalidArgument(std::string("tls.") + member + ": no such file: " + path);
  }
  return Status::Ok();
}

bool IsLoopbackListen(std::string_view listen) {
  const std::string_view host = HostOf(listen);
  if (host == "localhost" || host == "::1") return true;
  if (host.rfind("127.", 0) != 0) return false;
  return std::all_of(host.begin(), host.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0 || c == '.';
  });
}

Result<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(const TlsOptions& tls) {
  if (!tls.enabled()) return grpc::InsecureServerCredentials();
  Result<std::string> cert = ReadPem("cert_file", tls.cert_file);
  if (!cert.ok()) return cert.status();
  Result<std::string> key = ReadPem("key_file", tls.key_file);
  if (!key.ok()) return key.status();
  grpc_ssl_client_certificate_request_type request = GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE;
  std::string roots;
  if (!tls.client_ca_file.empty()) {
    Result<std::string> ca = ReadPem("client_ca_file", tls.client_ca_file);
    if (!ca.ok()) return ca.status();
    roots = std::move(ca).value();
    request = tls.require_client_certificate
                  ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
                  : GRPC_SSL_REQUEST_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  grpc::SslServerCredentialsOptions options(request);
  options.pem_root_certs = roots;
  options.pem_key_cert_pairs.push_back({*key, *cert});
  return grpc::SslServerCredentials(options);
}

std::optional<std::string_view> AuthorizationOf(const grpc::CallbackServerContext& context) {
  const auto& metadata = context.client_metadata();
  auto it = metadata.find("authorization");
  if (it == metadata.end()) return std::nullopt;
  return std::string_view(it->second.data(), it->second.size());
}

std::vector<std::string> CertificateNamesOf(const grpc::CallbackServerContext& context) {
  std::vector<std::string> names;
  const std::shared_ptr<const grpc::AuthContext> auth = context.auth_context();
  if (auth == nullptr || !auth->IsPeerAuthenticated()) return names;
  for (const char* property : {"x509_subject_alternative_name", "x509_common_name"}) {
    for (const grpc::string_ref& value : auth->FindPropertyValues(property)) {
      std::string name(value.data(), value.size());
      if (!name.empty() && std::find(names.begin(), names.end(), name) == names.end())
        names.push_back(std::move(name));
    }
  }
  return names;
}

AuditRecordRow AuditTemplate(const AccessDecision& decision, std::string_view method,
                             std::string resource) {
  AuditRecordRow row;
  row.identity = decision.identity.name;
  row.identity_source = IdentitySourceName(decision.identity.source);
  row.role = RoleName(decision.identity.role);
  row.method = std::string(method);
  row.resource = std::move(resource);
  return row;
}

}  // namespace ldst::gateway
