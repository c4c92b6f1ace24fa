#include "cot_outputs.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <sys/socket.h>

namespace ldst::cot {
namespace {

sockaddr_in AddressOf(const std::string& host, std::int64_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, host.c_str(), &a.sin_addr);
  return a;
}

}  // namespace

Status CheckIpv4(const std::string& host, const std::string& where) {
  in_addr a{};
  if (::inet_pton(AF_INET, host.c_str(), &a) != 1)
    return InvalidArgument(where + ": \"" + host + "\" is not an IPv4 address (a.b.c.d)");
  return Status::Ok();
}

// ---- UDP ---------------------------------------------------------------------------------------

UdpOutput::UdpOutput(int fd, std::string description)
    : fd_(fd), description_(std::move(description)) {}

UdpOutput::~UdpOutput() {
  if (fd_ >= 0) ::close(fd_);
}

Result<std::unique_ptr<UdpOutput>> UdpOutput::Open(const UdpEndpoint& endpoint) {
  const sockaddr_in to = AddressOf(endpoint.host, endpoint.port);
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0)
    return Status(StatusCode::kUnavailable, std::string("udp socket: ") + std::strerror(errno));
  const bool multicast = (ntohl(to.sin_addr.s_addr) >> 28) == 0xE;
  if (multicast) {
    const int ttl = static_cast<int>(endpoint.ttl);
    if (::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      return Status(StatusCode::kUnavailable, "udp IP_MULTICAST_TTL: " + why);
    }
  }
  std::unique_ptr<UdpOutput> out(new UdpOutput(
      fd,
      fmt::format("udp {}:{}{}", endpoint.host, endpoint.port, multicast ? " (multicast)" : "")));
  std::memcpy(out->address_, &to, sizeof to);
  return out;
}

Status UdpOutput::Send(std::string_view event_xml) {
  const ssize_t n = ::sendto(fd_, event_xml.data(), event_xml.size(), MSG_DONTWAIT,
                             reinterpret_cast<const sockaddr*>(address_), sizeof(sockaddr_in));
  if (n < 0)
    return Status(StatusCode::kUnavailable, description_ + ": sendto: " + std::strerror(errno));
  return Status::Ok();
}

// ---- TCP ---------------------------------------------------------------------------------------

TcpOutput::TcpOutput(const TcpEndpoint& endpoint, service::Counters* counters,
                     service::Logger* logger)
    : endpoint_(endpoint),
      counters_(counters),
      logger_(logger),
      description_(fmt::format("tcp {}:{}", endpoint.host, endpoint.port)),
      backoff_(endpoint.reconnect_initial_s, endpoint.reconnect_max_s) {
  counters_->Get("cot_tcp_connects");
  counters_->Get("cot_tcp_disconnects");
  counters_->Get("cot_tcp_connect_failures");
}

TcpOutput::~TcpOutput() { Close(); }

void TcpOutput::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  pending_.clear();
}

void TcpOutput::StartConnect(SteadyTime now) {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return Fail(now, std::string("socket: ") + std::strerror(errno));
  const sockaddr_in to = AddressOf(endpoint_.host, endpoint_.port);
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&to), sizeof to) == 0) {
    state_ = State::kConnecting;  // completed at once: Service() sees it writable
    return;
  }
  if (errno != EINPROGRESS) return Fail(now, std::string("connect: ") + std::strerror(errno));
  state_ = State::kConnecting;
}

// A connection attempt failed or a connection was lost: retry after the backoff, which then
// doubles up to reconnect_max_s.
void TcpOutput::Fail(SteadyTime now, const std::string& why) {
  const bool was_connected = state_ == State::kConnected;
  Close();
  state_ = State::kIdle;
  // The first failure of a streak at warn, the retries after it at debug.
  const bool first = backoff_.at_initial();
  const double retry_s = io::ReconnectBackoff::Seconds(backoff_.Failed(now));
  if (was_connected) {
    counters_->Increment("cot_tcp_disconnects");
    logger_->Warn("tcp_disconnected",
                  {{"endpoint", description_}, {"reason", why}, {"retry_s", retry_s}});
  } else {
    counters_->Increment("cot_tcp_connect_failures");
    logger_->Log(first ? service::LogLevel::kWarn : service::LogLevel::kDebug, "tcp_connect_failed",
                 {{"endpoint", description_}, {"reason", why}, {"retry_s", retry_s}});
  }
}

void TcpOutput::Service(SteadyTime now) {
  if (state_ == State::kIdle) {
    if (now >= backoff_.retry_at()) StartConnect(now);
    if (state_ != State::kConnecting) return;
  }
  pollfd p{fd_, static_cast<short>(state_ == State::kConnecting ? POLLOUT : POLLIN), 0};
  if (::poll(&p, 1, 0) <= 0) return;
  if (state_ == State::kConnecting) {
    int error = 0;
    socklen_t length = sizeof error;
    ::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &error, &length);
    if (error != 0) return Fail(now, std::string("connect: ") + std::strerror(error));
    state_ = State::kConnected;
    backoff_.Reached();
    counters_->Increment("cot_tcp_connects");
    logger_->Info("tcp_connected", {{"endpoint", description_}});
    return;
  }
  // Connected: a TAK server's CoT input sends nothing we need; read and discard, and notice a
  // peer that closed (0) or reset (error).
  char scratch[4096];
  for (;;) {
    const ssize_t n = ::recv(fd_, scratch, sizeof scratch, MSG_DONTWAIT);
    if (n > 0) continue;
    if (n == 0) return Fail(now, "closed by peer");
    if (errno == EAGAIN || errno == EWOULDBLOCK) break;
    if (errno == EINTR) continue;
    return Fail(now, std::string("recv: ") + std::strerror(errno));
  }
  (void)Flush(now);
}

bool TcpOutput::Flush(SteadyTime now) {
  while (!pending_.empty()) {
    const ssize_t n = ::send(fd_, pending_.data(), pending_.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n > 0) {
      pending_.erase(0, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
    if (n < 0 && errno == EINTR) continue;
    Fail(now, std::string("send: ") + std::strerror(errno));
    return false;
  }
  return true;
}

bool TcpOutput::Send(std::string_view event_xml, SteadyTime now) {
  if (state_ != State::kConnected) return false;
  if (pending_.size() + event_xml.size() > kMaxPendingBytes) return false;
  pending_.append(event_xml);
  return Flush(now);
}

}  // namespace ldst::cot
