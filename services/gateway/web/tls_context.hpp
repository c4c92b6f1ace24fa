#pragma once
// The web view's HTTPS from the gateway's `tls` files (the same TlsOptions as the gRPC port,
// gateway.hpp), set up the way MakeServerCredentials (grpc_access.hpp) sets up gRPC: the server
// certificate chain and key; with tls.client_ca_file, client certificates are requested and must
// verify against it, and with tls.require_client_certificate a client without one fails the
// handshake. TLS 1.2 at least.

#include <openssl/ssl.h>

#include "base/result.hpp"
#include "gateway/gateway.hpp"

namespace ldst::gateway {

/// Configures `ctx` (a server context). InvalidArgument naming tls.<member> when a file cannot
/// be loaded (with OpenSSL's reason) or the key does not match the certificate.
Status ConfigureServerTls(SSL_CTX& ctx, const TlsOptions& tls);

}  // namespace ldst::gateway
