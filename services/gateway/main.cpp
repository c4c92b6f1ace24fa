// ldst-gateway: wires flags, config and logging to the gateway component (gateway.hpp), through
// the same StartService as every service (common/service/service_main.hpp).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "base/exit_codes.hpp"
#include "base/status_macros.hpp"
#include "bus/shutdown.hpp"
#include "gateway/gateway.hpp"
#include "gateway/options.hpp"
#include "service/service_main.hpp"

namespace ldst {
namespace {

/// The gateway as StartService runs it: created with the process's shutdown signal installed;
/// Run prints the port it listens on (stdout, for scripts), serves until the signal, shuts down.
class GatewayProcess {
 public:
  static Result<std::unique_ptr<GatewayProcess>> Create(const gateway::GatewayOptions& options,
                                                        service::Logger* logger) {
    auto process = std::make_unique<GatewayProcess>();
    process->listen_ = options.listen;
    process->http_host_ = options.http.listen.substr(0, options.http.listen.rfind(':'));
    process->http_scheme_ = options.tls.enabled() ? "https" : "http";
    LDST_ASSIGN_OR_RETURN(process->gateway_, gateway::Gateway::Create(options, logger));
    LDST_ASSIGN_OR_RETURN(process->signal_,
                          bus::ShutdownSignal::Install(process->gateway_->participant()));
    return process;
  }

  Status Run() {
    std::printf("listening on %s:%d\n", listen_.substr(0, listen_.rfind(':')).c_str(),
                gateway_->port());
    if (gateway_->http_port() > 0)
      std::printf("web page: %s://%s:%d/\n", http_scheme_.c_str(), http_host_.c_str(),
                  gateway_->http_port());
    std::fflush(stdout);
    const Status run = gateway_->Run(&signal_->guard());
    gateway_->Shutdown();
    return run;
  }

 private:
  std::string listen_;
  std::string http_host_;
  std::string http_scheme_;
  std::unique_ptr<gateway::Gateway> gateway_;
  std::unique_ptr<bus::ShutdownSignal> signal_;
};

int RunGateway(int argc, char** argv) {
  service::StopSignalsHeld stop_signals;  // until the shutdown signal is installed
  Result<gateway::CommandLine> cl = gateway::ParseCommandLine(
      std::vector<std::string>(argv + 1, argv + argc), std::cout, std::cerr);
  if (!cl.ok()) {
    std::cerr << "ldst-gateway: " << cl.status().message() << "\n";
    return kExitUsage;
  }
  if (cl->exit_code) return *cl->exit_code;
  return service::StartService<GatewayProcess>("ldst-gateway", "gateway", cl->log_level,
                                               cl->options, &stop_signals);
}

}  // namespace
}  // namespace ldst

int main(int argc, char** argv) {
  return ldst::service::CatchingExceptions("ldst-gateway",
                                           [&] { return ldst::RunGateway(argc, argv); });
}
