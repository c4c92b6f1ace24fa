#include "gateway/api_server.hpp"

#include <string>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include "gateway/grpc_access.hpp"

namespace ldst::gateway {
namespace {

constexpr const char* kServiceName = "ldst.v1.TrackerApi";

}  // namespace

Result<std::unique_ptr<ApiServer>> ApiServer::Start(const GatewayOptions& options,
                                                    const ApiParts& parts) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  std::unique_ptr<ApiServer> api(new ApiServer(parts));
  grpc::ServerBuilder builder;
  Result<std::shared_ptr<grpc::ServerCredentials>> credentials = MakeServerCredentials(options.tls);
  if (!credentials.ok()) return credentials.status();
  builder.AddListeningPort(options.listen, *credentials, &api->port_);
  builder.SetMaxReceiveMessageSize(static_cast<int>(options.max_receive_message_bytes));
  builder.RegisterService(&api->service_);
  api->server_ = builder.BuildAndStart();
  if (api->server_ == nullptr || api->port_ == 0) {
    return Status{StatusCode::kUnavailable, "listen: cannot listen on " + options.listen +
                                                " (address in use or not a local address?)"};
  }
  if (grpc::HealthCheckServiceInterface* health = api->server_->GetHealthCheckService()) {
    health->SetServingStatus(true);
    health->SetServingStatus(kServiceName, true);
  }
  const AccessPolicy& access = parts.gate->policy();
  parts.logger->Info("listening", {{"listen", options.listen},
                                   {"port", api->port_},
                                   {"tls", options.tls.enabled()},
                                   {"client_ca", !options.tls.client_ca_file.empty()},
                                   {"anonymous_role", RoleName(access.anonymous_role())}});
  if (!access.authentication_configured())
    parts.logger->Warn("access_open",
                       {{"reason", "no tokens file and no client CA: every caller is " +
                                       std::string(RoleName(access.anonymous_role()))}});
  return api;
}

std::shared_ptr<grpc::Channel> ApiServer::InProcessChannel() {
  return server_->InProcessChannel(grpc::ChannelArguments());
}

void ApiServer::StopServing() {
  if (grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService())
    health->SetServingStatus(false);
}

void ApiServer::Shutdown(std::chrono::system_clock::time_point deadline) {
  server_->Shutdown(deadline);
  server_->Wait();
}

}  // namespace ldst::gateway
