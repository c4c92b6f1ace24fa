#pragma once
// Internal to the gateway: the gRPC server of ldst.v1.TrackerApi (service.hpp), with the
// default health service and server reflection, on the options' listen address with their TLS.

#include <chrono>
#include <memory>

#include <grpcpp/grpcpp.h>

#include "base/result.hpp"
#include "gateway/gateway.hpp"
#include "gateway/service.hpp"

namespace ldst::gateway {

class ApiServer {
 public:
  /// Builds and starts the server: kUnavailable when it cannot listen.
  static Result<std::unique_ptr<ApiServer>> Start(const GatewayOptions& options,
                                                  const ApiParts& parts);
  int port() const { return port_; }
  /// A channel to this server in the same process (the web view's JSON API).
  std::shared_ptr<grpc::Channel> InProcessChannel();
  /// Health: NOT_SERVING from now on.
  void StopServing();
  /// Shuts the server down (calls still running past `deadline` are cancelled) and waits.
  void Shutdown(std::chrono::system_clock::time_point deadline);

 private:
  explicit ApiServer(const ApiParts& parts) : service_(parts) {}

  TrackerApiService service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
};

}  // namespace ldst::gateway
