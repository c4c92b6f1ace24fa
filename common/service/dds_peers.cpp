#include "service/dds_peers.hpp"

#include <netdb.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>

#include <fmt/format.h>
#include <sys/socket.h>

#include "service/sd_notify.hpp"

namespace ldst::service {

const std::vector<std::string>& DdsPeerVariables() {
  static const std::vector<std::string> kVariables = {"LDST_ADDRESS", "LDST_CENTRAL"};
  return kVariables;
}

std::string PeerHost(const std::string& address) {
  if (!address.empty() && address.front() == '[') {
    const std::size_t close = address.find(']');
    return close == std::string::npos ? address : address.substr(1, close - 1);
  }
  const std::size_t colon = address.find(':');
  if (colon == std::string::npos || address.find(':', colon + 1) != std::string::npos) {
    return address;  // no port, or a bare IPv6 address
  }
  return address.substr(0, colon);
}

std::string ResolveError(const std::string& host) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), nullptr, &hints, &found);
  if (found != nullptr) ::freeaddrinfo(found);
  return rc == 0 ? std::string() : std::string(::gai_strerror(rc));
}

bool WaitForDdsPeerNames(Logger* logger, StopSignalsHeld* stop_signals, PeerRetry retry) {
  for (const std::string& variable : DdsPeerVariables()) {
    const char* value = std::getenv(variable.c_str());
    if (value == nullptr || *value == '\0') continue;
    const std::string host = PeerHost(value);
    std::chrono::milliseconds delay = retry.first;
    for (int attempt = 1;; ++attempt) {
      const std::string error = ResolveError(host);
      if (error.empty()) {
        if (attempt > 1) {
          logger->Info("dds_peer_resolved",
                       {{"variable", variable}, {"name", host}, {"attempts", attempt}});
        }
        break;
      }
      logger->Warn("dds_peer_unresolved",
                   {{"variable", variable},
                    {"name", host},
                    {"reason", error},
                    {"attempt", attempt},
                    {"retry_in_ms", static_cast<std::int64_t>(delay.count())},
                    {"detail",
                     "DDS starts once every peer name resolves (Cyclone drops a name that does "
                     "not resolve when the participant is created)"}});
      (void)NotifyServiceManager(
          fmt::format("STATUS=waiting for {}={} to resolve ({})", variable, host, error));
      if (stop_signals->WaitForStop(delay)) return false;
      delay = std::min(delay * 2, retry.max);
    }
  }
  return true;
}

}  // namespace ldst::service
