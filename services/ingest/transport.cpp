#include "transport.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include "io/reconnect_backoff.hpp"

namespace ldst::ingest {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kReadBuffer = 65536;
constexpr int kMaxReadsPerService = 16;

std::string Errno(int err) { return std::strerror(err); }

Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

void CloseFd(int* fd) {
  if (*fd >= 0) ::close(*fd);
  *fd = -1;
}

void Emit(const TransportEvents& events, std::string_view event, const std::string& detail,
          int port, bool is_error) {
  if (events.on_event) events.on_event(event, detail, port, is_error);
}

struct BaudEntry {
  int baud;
  speed_t code;
};
constexpr BaudEntry kBauds[] = {
    {1200, B1200},     {2400, B2400},     {4800, B4800},     {9600, B9600},
    {19200, B19200},   {38400, B38400},   {57600, B57600},   {115200, B115200},
    {230400, B230400}, {460800, B460800}, {921600, B921600},
};

// ---------------------------------------------------------------------------------------------
class UdpTransport final : public ByteTransport {
 public:
  UdpTransport(const TransportConfig& config, TransportEvents events)
      : config_(config), events_(std::move(events)) {}
  ~UdpTransport() override { CloseFd(&fd_); }

  Status Bind() {
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(config_.port));
    if (::inet_pton(AF_INET, config_.bind_address.c_str(), &addr.sin_addr) != 1) {
      return InvalidArgument("bind_address '" + config_.bind_address + "' is not an IPv4 address");
    }
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) return IoError("udp socket: " + Errno(errno));
    const int buffer = 4 << 20;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      const int err = errno;
      CloseFd(&fd_);
      return IoError("udp bind " + config_.bind_address + ":" + std::to_string(config_.port) +
                     ": " + Errno(err));
    }
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    Emit(events_, "udp_listening", description(), port_, false);
    return Status::Ok();
  }

  int poll_fd() const override { return fd_; }
  short poll_events() const override { return POLLIN; }
  void Service(SteadyTime, const ChunkHandler& on_chunk) override {
    for (int i = 0; i < 4 * kMaxReadsPerService; ++i) {
      const ssize_t n = ::recv(fd_, buffer_, sizeof buffer_, 0);
      if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
          Emit(events_, "udp_error", "recv: " + Errno(errno), port_, true);
        }
        return;
      }
      bytes_in_ += static_cast<std::uint64_t>(n);
      on_chunk(std::string_view(buffer_, static_cast<std::size_t>(n)), true);
    }
  }
  SteadyTime wake_time() const override { return SteadyTime::max(); }
  bool finished() const override { return false; }
  bool connected() const override { return true; }
  int bound_port() const override { return port_; }
  std::string description() const override {
    return "udp " + config_.bind_address + ":" + std::to_string(port_);
  }

 private:
  TransportConfig config_;
  TransportEvents events_;
  int fd_ = -1;
  int port_ = 0;
  char buffer_[kReadBuffer]{};
};

// ---------------------------------------------------------------------------------------------
class TcpClientTransport final : public ByteTransport {
 public:
  TcpClientTransport(const TransportConfig& config, TransportEvents events)
      : config_(config),
        events_(std::move(events)),
        backoff_(config.reconnect_initial_s, config.reconnect_max_s) {}
  ~TcpClientTransport() override { CloseFd(&fd_); }

  Status Resolve() {
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* result = nullptr;
    const int rc =
        ::getaddrinfo(config_.host.c_str(), std::to_string(config_.port).c_str(), &hints, &result);
    if (rc != 0 || result == nullptr) {
      return InvalidArgument("host '" + config_.host +
                             "' cannot be resolved: " + ::gai_strerror(rc));
    }
    std::memcpy(&address_, result->ai_addr, sizeof address_);
    ::freeaddrinfo(result);
    StartConnect(Clock::now());
    return Status::Ok();
  }

  int poll_fd() const override { return state_ == State::kWaiting ? -1 : fd_; }
  short poll_events() const override { return state_ == State::kConnecting ? POLLOUT : POLLIN; }

  void Service(SteadyTime now, const ChunkHandler& on_chunk) override {
    switch (state_) {
      case State::kWaiting:
        if (now >= backoff_.retry_at()) StartConnect(now);
        return;
      case State::kConnecting: {
        pollfd p{fd_, POLLOUT, 0};
        if (::poll(&p, 1, 0) <= 0) {
          if (now >= connect_deadline_) Fail(now, "connect timed out");
          return;
        }
        int err = 0;
        socklen_t len = sizeof err;
        ::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &len);
        if (err != 0) {
          Fail(now, "connect: " + Errno(err));
          return;
        }
        Connected();
        [[fallthrough]];
      }
      case State::kConnected:
        for (int i = 0; i < kMaxReadsPerService; ++i) {
          const ssize_t n = ::recv(fd_, buffer_, sizeof buffer_, 0);
          if (n > 0) {
            bytes_in_ += static_cast<std::uint64_t>(n);
            on_chunk(std::string_view(buffer_, static_cast<std::size_t>(n)), false);
            continue;
          }
          if (n == 0) {
            Disconnected(now, "server closed the connection");
          } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
            Disconnected(now, "recv: " + Errno(errno));
          }
          return;
        }
        return;
    }
  }
  SteadyTime wake_time() const override {
    if (state_ == State::kWaiting) return backoff_.retry_at();
    if (state_ == State::kConnecting) return connect_deadline_;
    return SteadyTime::max();
  }
  bool finished() const override { return false; }
  bool connected() const override { return state_ == State::kConnected; }
  std::string description() const override {
    return "tcp " + config_.host + ":" + std::to_string(config_.port);
  }

 private:
  enum class State { kWaiting, kConnecting, kConnected };

  void StartConnect(SteadyTime now) {
    CloseFd(&fd_);
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) {
      Fail(now, "socket: " + Errno(errno));
      return;
    }
    const int rc = ::connect(fd_, reinterpret_cast<const sockaddr*>(&address_), sizeof address_);
    if (rc == 0) {
      Connected();
      return;
    }
    if (errno != EINPROGRESS) {
      Fail(now, "connect: " + Errno(errno));
      return;
    }
    state_ = State::kConnecting;
    connect_deadline_ = now + std::chrono::seconds(5);
  }
  void Connected() {
    state_ = State::kConnected;
    backoff_.Reached();
    Emit(events_, "tcp_connected", description(), config_.port, false);
  }
  // A connection attempt failed: retry after the backoff, which then doubles.
  void Fail(SteadyTime now, const std::string& why) {
    CloseFd(&fd_);
    state_ = State::kWaiting;
    const double retry_s = io::ReconnectBackoff::Seconds(backoff_.Failed(now));
    Emit(events_, "tcp_connect_failed",
         description() + ": " + why + "; retrying in " + std::to_string(retry_s) + " s",
         config_.port, true);
  }
  void Disconnected(SteadyTime now, const std::string& why) {
    CloseFd(&fd_);
    state_ = State::kWaiting;
    backoff_.Lost(now);
    Emit(events_, "tcp_disconnected", description() + ": " + why, config_.port, true);
  }

  TransportConfig config_;
  TransportEvents events_;
  sockaddr_in address_{};
  int fd_ = -1;
  State state_ = State::kWaiting;
  io::ReconnectBackoff backoff_;
  SteadyTime connect_deadline_{};
  char buffer_[kReadBuffer]{};
};

// ---------------------------------------------------------------------------------------------
class SerialTransport final : public ByteTransport {
 public:
  SerialTransport(const TransportConfig& config, TransportEvents events)
      : config_(config),
        events_(std::move(events)),
        backoff_(config.reconnect_initial_s, config.reconnect_max_s) {}
  ~SerialTransport() override { CloseFd(&fd_); }

  /// First open; a device that is missing is retried, one that is not a terminal is an error.
  Status Start() {
    Status s = TryOpen(Clock::now());
    if (s.code() == StatusCode::kInvalidArgument) return s;
    return Status::Ok();
  }

  int poll_fd() const override { return fd_; }
  short poll_events() const override { return POLLIN; }
  void Service(SteadyTime now, const ChunkHandler& on_chunk) override {
    if (fd_ < 0) {
      if (now >= backoff_.retry_at()) TryOpen(now);
      if (fd_ < 0) return;
    }
    for (int i = 0; i < kMaxReadsPerService; ++i) {
      const ssize_t n = ::read(fd_, buffer_, sizeof buffer_);
      if (n > 0) {
        bytes_in_ += static_cast<std::uint64_t>(n);
        on_chunk(std::string_view(buffer_, static_cast<std::size_t>(n)), false);
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return;
      if (n == 0) {
        // VMIN = 0: no data. A hang-up shows as POLLHUP with read() == 0 (or EIO on a pty).
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLERR)) != 0) {
          Lost(now, "device hung up");
        }
        return;
      }
      Lost(now, "read: " + Errno(errno));
      return;
    }
  }
  SteadyTime wake_time() const override {
    return fd_ < 0 ? backoff_.retry_at() : SteadyTime::max();
  }
  bool finished() const override { return false; }
  bool connected() const override { return fd_ >= 0; }
  std::string description() const override {
    return "serial " + config_.device + " " + std::to_string(config_.baud) + " " +
           std::to_string(config_.data_bits) + config_.parity + std::to_string(config_.stop_bits);
  }

 private:
  Status TryOpen(SteadyTime now) {
    fd_ = ::open(config_.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) {
      const std::string why = "open " + config_.device + ": " + Errno(errno);
      Retry(now, why);
      return {StatusCode::kUnavailable, why};
    }
    termios tio{};
    if (::tcgetattr(fd_, &tio) != 0) {
      const std::string why = config_.device + " is not a serial device: " + Errno(errno);
      CloseFd(&fd_);
      Retry(now, why);
      return InvalidArgument(why);
    }
    ::cfmakeraw(&tio);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
    switch (config_.data_bits) {
      case 5:
        tio.c_cflag |= CS5;
        break;
      case 6:
        tio.c_cflag |= CS6;
        break;
      case 7:
        tio.c_cflag |= CS7;
        break;
      default:
        tio.c_cflag |= CS8;
        break;
    }
    if (config_.parity == 'E' || config_.parity == 'O') {
      tio.c_cflag |= PARENB;
      if (config_.parity == 'O') tio.c_cflag |= PARODD;
      tio.c_iflag |= INPCK;
    }
    if (config_.stop_bits == 2) tio.c_cflag |= CSTOPB;
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    speed_t speed = B9600;
    for (const BaudEntry& b : kBauds) {
      if (b.baud == config_.baud) speed = b.code;
    }
    ::cfsetispeed(&tio, speed);
    ::cfsetospeed(&tio, speed);
    if (::tcsetattr(fd_, TCSANOW, &tio) != 0) {
      const std::string why = "tcsetattr " + config_.device + ": " + Errno(errno);
      CloseFd(&fd_);
      Retry(now, why);
      return InvalidArgument(why);
    }
    backoff_.Reached();
    Emit(events_, "serial_opened", description(), 0, false);
    return Status::Ok();
  }
  void Retry(SteadyTime now, const std::string& why) {
    const double retry_s = io::ReconnectBackoff::Seconds(backoff_.Failed(now));
    Emit(events_, "serial_unavailable", why + "; retrying in " + std::to_string(retry_s) + " s", 0,
         true);
  }
  void Lost(SteadyTime now, const std::string& why) {
    CloseFd(&fd_);
    Emit(events_, "serial_lost", config_.device + ": " + why, 0, true);
    backoff_.Lost(now);
  }

  TransportConfig config_;
  TransportEvents events_;
  int fd_ = -1;
  io::ReconnectBackoff backoff_;
  char buffer_[kReadBuffer]{};
};

// ---------------------------------------------------------------------------------------------
class FileTransport final : public ByteTransport {
 public:
  FileTransport(const TransportConfig& config, TransportEvents events)
      : config_(config), events_(std::move(events)) {}
  ~FileTransport() override { CloseFd(&fd_); }

  Status OpenFile() {
    fd_ = ::open(config_.path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) return IoError("cannot open '" + config_.path + "': " + Errno(errno));
    Emit(events_, "file_opened", description(), 0, false);
    wake_ = Clock::now();
    return Status::Ok();
  }

  int poll_fd() const override { return -1; }
  short poll_events() const override { return 0; }
  void Service(SteadyTime now, const ChunkHandler& on_chunk) override {
    if (finished_ || now < wake_) return;
    for (int i = 0; i < 4; ++i) {
      const ssize_t n = ::read(fd_, buffer_, sizeof buffer_);
      if (n > 0) {
        bytes_in_ += static_cast<std::uint64_t>(n);
        on_chunk(std::string_view(buffer_, static_cast<std::size_t>(n)), false);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        Emit(events_, "file_error", "read '" + config_.path + "': " + Errno(errno), 0, true);
        finished_ = true;
        CloseFd(&fd_);
        return;
      }
      // End of file.
      if (config_.follow) {
        wake_ = now + Seconds(config_.follow_poll_s);
      } else {
        finished_ = true;
        CloseFd(&fd_);
        Emit(events_, "file_eof", description() + ": " + std::to_string(bytes_in_) + " bytes", 0,
             false);
      }
      return;
    }
    wake_ = now;  // more to read: come back at once, after the other inputs had their turn
  }
  SteadyTime wake_time() const override { return finished_ ? SteadyTime::max() : wake_; }
  bool finished() const override { return finished_; }
  bool connected() const override { return !finished_; }
  std::string description() const override {
    return "file " + config_.path + (config_.follow ? " (follow)" : "");
  }

 private:
  TransportConfig config_;
  TransportEvents events_;
  int fd_ = -1;
  bool finished_ = false;
  SteadyTime wake_{};
  char buffer_[kReadBuffer]{};
};

}  // namespace

const char* TransportTypeName(TransportConfig::Type type) {
  switch (type) {
    case TransportConfig::Type::kUdp:
      return "udp";
    case TransportConfig::Type::kTcp:
      return "tcp";
    case TransportConfig::Type::kSerial:
      return "serial";
    case TransportConfig::Type::kFile:
      return "file";
  }
  return "?";
}

bool IsSupportedBaud(int baud) {
  return std::any_of(std::begin(kBauds), std::end(kBauds),
                     [baud](const BaudEntry& b) { return b.baud == baud; });
}

Result<std::unique_ptr<ByteTransport>> ByteTransport::Open(const TransportConfig& config,
                                                           TransportEvents events) {
  switch (config.type) {
    case TransportConfig::Type::kUdp: {
      auto t = std::make_unique<UdpTransport>(config, std::move(events));
      if (Status s = t->Bind(); !s.ok()) return s;
      return std::unique_ptr<ByteTransport>(std::move(t));
    }
    case TransportConfig::Type::kTcp: {
      auto t = std::make_unique<TcpClientTransport>(config, std::move(events));
      if (Status s = t->Resolve(); !s.ok()) return s;
      return std::unique_ptr<ByteTransport>(std::move(t));
    }
    case TransportConfig::Type::kSerial: {
      auto t = std::make_unique<SerialTransport>(config, std::move(events));
      if (Status s = t->Start(); !s.ok()) return s;
      return std::unique_ptr<ByteTransport>(std::move(t));
    }
    case TransportConfig::Type::kFile: {
      auto t = std::make_unique<FileTransport>(config, std::move(events));
      if (Status s = t->OpenFile(); !s.ok()) return s;
      return std::unique_ptr<ByteTransport>(std::move(t));
    }
  }
  return InvalidArgument("unknown transport type");
}

}  // namespace ldst::ingest
