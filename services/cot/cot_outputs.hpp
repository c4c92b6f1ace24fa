#pragma once
// Where CoT events go: UDP datagrams (unicast or multicast, one event per datagram) and TCP
// connections to a TAK server's plain CoT input (events one after another on the stream, each
// ending in "\n"). Non-blocking: the service's loop calls TcpOutput::Service() at least every
// 100 ms; nothing here blocks or throws.
//
// TCP: connects in the background; a failed attempt or a lost connection is retried after a
// delay that starts at reconnect_initial_s and doubles per failure up to reconnect_max_s (reset
// by a successful connect): io::ReconnectBackoff (common/io/reconnect_backoff.hpp), which
// ldst-ingest's TCP and serial inputs use too. An event sent while the connection is down, or that
// does not fit the connection's send buffer (kMaxPendingBytes not yet taken by the kernel), is
// dropped and counted (cot_tcp_dropped): CoT is a live picture, a late event is worth less than the
// next one. On a new connection the stream starts with a whole event.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "base/result.hpp"
#include "io/reconnect_backoff.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"

namespace ldst::cot {

using SteadyTime = std::chrono::steady_clock::time_point;

struct UdpEndpoint {
  std::string host;  ///< IPv4 address (no name lookup); 224.0.0.0/4 = multicast
  std::int64_t port = 0;
  std::int64_t ttl = 1;  ///< multicast TTL (hops); unicast ignores it
};

struct TcpEndpoint {
  std::string host;  ///< IPv4 address (no name lookup)
  std::int64_t port = 0;
  double reconnect_initial_s = 0.2;
  double reconnect_max_s = 5.0;
};

/// Ok when `host` is a dotted IPv4 address; the message names `where`.
Status CheckIpv4(const std::string& host, const std::string& where);

class UdpOutput {
 public:
  static Result<std::unique_ptr<UdpOutput>> Open(const UdpEndpoint& endpoint);
  ~UdpOutput();
  UdpOutput(const UdpOutput&) = delete;
  UdpOutput& operator=(const UdpOutput&) = delete;
  /// One datagram; the error names errno.
  Status Send(std::string_view event_xml);
  const std::string& description() const { return description_; }

 private:
  UdpOutput(int fd, std::string description);
  int fd_;
  std::string description_;
  unsigned char address_[16] = {};  ///< sockaddr_in
};

class TcpOutput {
 public:
  static constexpr std::size_t kMaxPendingBytes = 1 << 20;

  /// Counters: cot_tcp_connects, cot_tcp_disconnects, cot_tcp_connect_failures; connection
  /// changes are logged (tcp_connected, tcp_disconnected; tcp_connect_failed at warn for the
  /// first failure of a streak, at debug for its retries).
  TcpOutput(const TcpEndpoint& endpoint, service::Counters* counters, service::Logger* logger);
  ~TcpOutput();
  TcpOutput(const TcpOutput&) = delete;
  TcpOutput& operator=(const TcpOutput&) = delete;

  /// Connects, completes a connect, notices a peer that closed, writes what is pending.
  void Service(SteadyTime now);
  /// Queues the event on the connection and writes what the kernel takes; false when it was
  /// dropped (not connected, buffer full, or the connection failed now).
  bool Send(std::string_view event_xml, SteadyTime now);
  bool connected() const { return state_ == State::kConnected; }
  const std::string& description() const { return description_; }

 private:
  enum class State { kIdle, kConnecting, kConnected };
  void StartConnect(SteadyTime now);
  void Fail(SteadyTime now, const std::string& why);
  bool Flush(SteadyTime now);
  void Close();

  TcpEndpoint endpoint_;
  service::Counters* counters_;
  service::Logger* logger_;
  std::string description_;
  State state_ = State::kIdle;
  int fd_ = -1;
  io::ReconnectBackoff backoff_;
  std::string pending_;
};

}  // namespace ldst::cot
