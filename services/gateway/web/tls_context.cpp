#include "gateway/web/tls_context.hpp"

#include <openssl/err.h>

namespace ldst::gateway {
namespace {

/// InvalidArgument "tls.<member>: <what> <path>: <OpenSSL's last reason>"; clears the error queue.
Status TlsError(const char* member, const char* what, const std::string& path) {
  char reason[256] = "unknown reason";
  if (const unsigned long code = ERR_peek_last_error(); code != 0)
    ERR_error_string_n(code, reason, sizeof reason);
  ERR_clear_error();
  return InvalidArgument(std::string("tls.") + member + ": " + what + " " + path + ": " + reason);
}

}  // namespace

Status ConfigureServerTls(SSL_CTX& ctx, const TlsOptions& tls) {
  SSL_CTX_set_min_proto_version(&ctx, TLS1_2_VERSION);
  if (SSL_CTX_use_certificate_chain_file(&ctx, tls.cert_file.c_str()) != 1)
    return TlsError("cert_file", "cannot load a PEM certificate chain from", tls.cert_file);
  if (SSL_CTX_use_PrivateKey_file(&ctx, tls.key_file.c_str(), SSL_FILETYPE_PEM) != 1)
    return TlsError("key_file", "cannot load a PEM private key from", tls.key_file);
  if (SSL_CTX_check_private_key(&ctx) != 1)
    return TlsError("key_file", "does not match tls.cert_file:", tls.key_file);
  if (tls.client_ca_file.empty()) {
    SSL_CTX_set_verify(&ctx, SSL_VERIFY_NONE, nullptr);
    return Status::Ok();
  }
  if (SSL_CTX_load_verify_locations(&ctx, tls.client_ca_file.c_str(), nullptr) != 1)
    return TlsError("client_ca_file", "cannot load PEM CA certificates from", tls.client_ca_file);
  STACK_OF(X509_NAME)* names = SSL_load_client_CA_file(tls.client_ca_file.c_str());
  if (names == nullptr)
    return TlsError("client_ca_file", "holds no CA certificate names:", tls.client_ca_file);
  SSL_CTX_set_client_CA_list(&ctx, names);  // ctx owns `names` now
  SSL_CTX_set_verify(
      &ctx,
      SSL_VERIFY_PEER | (tls.require_client_certificate ? SSL_VERIFY_FAIL_IF_NO_PEER_CERT : 0),
      nullptr);
  return Status::Ok();
}

}  // namespace ldst::gateway
