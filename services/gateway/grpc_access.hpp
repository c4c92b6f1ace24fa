#pragma once
// Internal to the gateway: access control on the gRPC side. The server's TLS credentials from
// PEM files, the caller's credentials as gRPC carries them (the "authorization" metadata, the
// verified client certificate's names), and the audit record template of a call (the per-call
// check and the record's writing are call.hpp's CallGate).

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "base/result.hpp"
#include "gateway/access_policy.hpp"
#include "gateway/gateway.hpp"
#include "gateway/store.hpp"

namespace ldst::gateway {

/// Checks that the files of `tls` exist and that key and certificate come together
/// (InvalidArgument naming tls.<member>).
Status ValidateTls(const TlsOptions& tls);
/// Whether the host of "host:port" is loopback: 127.0.0.0/8, [::1], localhost.
bool IsLoopbackListen(std::string_view listen);
/// Insecure credentials without TLS; else SSL server credentials from the PEM files, with
/// client certificates requested (or required) and verified when a client CA is set.
/// kIoError naming the file that cannot be read.
Result<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(const TlsOptions& tls);

/// The "authorization" metadata of the call, if any.
std::optional<std::string_view> AuthorizationOf(const grpc::CallbackServerContext& context);
/// The verified client certificate's subject alternative names, then its common name; empty
/// without TLS or without a verified certificate.
std::vector<std::string> CertificateNamesOf(const grpc::CallbackServerContext& context);

/// An audit record of `method` on `resource` by the decision's identity (no result yet).
AuditRecordRow AuditTemplate(const AccessDecision& decision, std::string_view method,
                             std::string resource);

}  // namespace ldst::gateway
