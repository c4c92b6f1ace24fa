#include "connection.hpp"

#include <fstream>
#include <sstream>

namespace ldst::ctl {
namespace {

Result<std::string> ReadPem(const std::string& path, const std::string& flag) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return InvalidArgument("--" + flag + ": cannot read '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  if (text.str().find("-----BEGIN") == std::string::npos)
    return InvalidArgument("--" + flag + ": '" + path + "' is not a PEM file");
  return text.str();
}

}  // namespace

std::string HostOf(std::string_view server) {
  std::string_view s = server;
  for (std::string_view scheme : {"dns:///", "dns:", "ipv4:", "ipv6:"}) {
    if (s.substr(0, scheme.size()) == scheme) {
      s.remove_prefix(scheme.size());
      break;
    }
  }
  if (!s.empty() && s.front() == '[') {
    const auto close = s.find(']');
    return std::string(
        s.substr(1, close == std::string_view::npos ? std::string_view::npos : close - 1));
  }
  const auto colon = s.rfind(':');
  // More than one colon without brackets: a bare IPv6 address.
  if (colon != std::string_view::npos && s.find(':') == colon)
    return std::string(s.substr(0, colon));
  return std::string(s);
}

bool IsLoopbackHost(std::string_view host) {
  return host == "localhost" || host == "::1" || host.substr(0, 4) == "127.";
}

bool UsesTls(const ConnectionOptions& options) {
  switch (options.security) {
    case ConnectionOptions::Security::kTls:
      return true;
    case ConnectionOptions::Security::kInsecure:
      return false;
    case ConnectionOptions::Security::kAuto:
      break;
  }
  if (!options.ca_cert_path.empty() || !options.client_cert_path.empty() ||
      !options.client_key_path.empty() || !options.server_name.empty())
    return true;
  return !IsLoopbackHost(HostOf(options.server));
}

Result<std::shared_ptr<grpc::Channel>> MakeChannel(const ConnectionOptions& options) {
  if (options.server.empty()) return InvalidArgument("--server: must not be empty");
  grpc::ChannelArguments args;
  // Loopback traffic never goes through an http_proxy from the environment.
  if (IsLoopbackHost(HostOf(options.server))) args.SetInt(GRPC_ARG_ENABLE_HTTP_PROXY, 0);
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  if (UsesTls(options)) {
    if (options.security == ConnectionOptions::Security::kInsecure)
      return InvalidArgument("--insecure cannot be combined with TLS options");
    if (options.client_cert_path.empty() != options.client_key_path.empty())
      return InvalidArgument(options.client_cert_path.empty() ? "--client-key needs --client-cert"
                                                              : "--client-cert needs --client-key");
    grpc::SslCredentialsOptions ssl;
    if (!options.ca_cert_path.empty()) {
      Result<std::string> pem = ReadPem(options.ca_cert_path, "ca-cert");
      if (!pem.ok()) return pem.status();
      ssl.pem_root_certs = *pem;
    }
    if (!options.client_cert_path.empty()) {
      Result<std::string> cert = ReadPem(options.client_cert_path, "client-cert");
      if (!cert.ok()) return cert.status();
      Result<std::string> key = ReadPem(options.client_key_path, "client-key");
      if (!key.ok()) return key.status();
      ssl.pem_cert_chain = *cert;
      ssl.pem_private_key = *key;
    }
    if (!options.server_name.empty()) args.SetSslTargetNameOverride(options.server_name);
    credentials = grpc::SslCredentials(ssl);
  } else {
    credentials = grpc::InsecureChannelCredentials();
  }
  return grpc::CreateCustomChannel(options.server, credentials, args);
}

Result<std::string> ReadTokenFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return InvalidArgument("--token-file: cannot read '" + path + "'");
  std::string line;
  std::getline(in, line);
  const auto first = line.find_first_not_of(" \t\r");
  const auto last = line.find_last_not_of(" \t\r");
  if (first == std::string::npos)
    return InvalidArgument("--token-file: '" + path + "' holds no token on its first line");
  return line.substr(first, last - first + 1);
}

void ApplyDeadline(grpc::ClientContext& context, std::optional<std::chrono::nanoseconds> timeout) {
  if (timeout)
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::duration_cast<std::chrono::system_clock::duration>(*timeout));
}

}  // namespace ldst::ctl
