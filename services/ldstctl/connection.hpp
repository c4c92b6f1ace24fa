#pragma once
// How ldstctl reaches the gateway: the channel (plaintext or TLS, optional client certificate)
// and per-call deadlines.
//
// Security default: plaintext when the server's host is loopback (127.0.0.0/8, localhost, ::1),
// TLS with the system's root certificates otherwise. --tls forces TLS, --insecure forces
// plaintext; --ca-cert, --client-cert/--client-key and --server-name imply TLS (--tls-ca,
// --tls-cert and --tls-key are their other names). --token-file sends
// "authorization: Bearer <token>" with every call.

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <grpcpp/grpcpp.h>

#include "base/result.hpp"

namespace ldst::ctl {

struct ConnectionOptions {
  std::string server = "127.0.0.1:50051";  ///< host:port, [v6]:port, or a gRPC target URI
  enum class Security { kAuto, kTls, kInsecure };
  Security security = Security::kAuto;
  std::string ca_cert_path;      ///< PEM root certificates; "" = the system's
  std::string client_cert_path;  ///< PEM client certificate (mutual TLS); needs the key
  std::string client_key_path;   ///< PEM private key of the client certificate
  std::string server_name;       ///< expected name in the server's certificate; "" = the host
  std::string token_file;        ///< file holding the bearer token (first line); "" = none
};

/// The bearer token in `path` (its first line, surrounding blanks removed). InvalidArgument
/// naming --token-file when the file cannot be read or holds no token.
Result<std::string> ReadTokenFile(const std::string& path);

/// The host part of "host:port", "[::1]:port", "dns:///host:port" or "ipv4:host:port".
std::string HostOf(std::string_view server);
/// Whether the host is a loopback address or name (127.0.0.0/8, localhost, ::1).
bool IsLoopbackHost(std::string_view host);
/// Whether TLS is used for these options (see the rule above).
bool UsesTls(const ConnectionOptions& options);

/// A channel for the options. InvalidArgument naming the flag when a certificate file cannot be
/// read or --client-cert comes without --client-key (or the reverse).
Result<std::shared_ptr<grpc::Channel>> MakeChannel(const ConnectionOptions& options);

/// Sets the context's deadline to now + timeout when there is one.
void ApplyDeadline(grpc::ClientContext& context, std::optional<std::chrono::nanoseconds> timeout);

}  // namespace ldst::ctl
