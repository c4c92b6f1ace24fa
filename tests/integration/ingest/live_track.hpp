#pragma once
// A live NMEA session for the ingest integration tests: a slow straight 10 Hz track (GGA + PASHR,
// RMC for the date) stamped around a UTC instant, sent as UDP datagrams, and LDS lines sent from
// a TCP server; the sockets talk to 127.0.0.1 only.

#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include "nmea_test_util.hpp"

namespace ldst::ingest::testing {

// A UDP socket that sends to 127.0.0.1:port.
class UdpSender {
 public:
  explicit UdpSender(int port) : fd_(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)) {
    addr_.sin_family = AF_INET;
    addr_.sin_port = htons(static_cast<std::uint16_t>(port));
    addr_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~UdpSender() { ::close(fd_); }
  bool Send(const std::string& datagram) {
    return ::sendto(fd_, datagram.data(), datagram.size(), 0,
                    reinterpret_cast<const sockaddr*>(&addr_),
                    sizeof addr_) == static_cast<ssize_t>(datagram.size());
  }

 private:
  int fd_;
  sockaddr_in addr_{};
};

class TcpServer {
 public:
  TcpServer() : fd_(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0)) {
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const int one = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    EXPECT_EQ(::listen(fd_, 4), 0);
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
  }
  ~TcpServer() {
    CloseClient();
    ::close(fd_);
  }
  int port() const { return port_; }
  bool Accept(std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
    client_ = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
    return client_ >= 0;
  }
  bool Send(const std::string& bytes) {
    return ::send(client_, bytes.data(), bytes.size(), MSG_NOSIGNAL) ==
           static_cast<ssize_t>(bytes.size());
  }
  void CloseClient() {
    if (client_ >= 0) ::close(client_);
    client_ = -1;
  }

 private:
  int fd_;
  int client_ = -1;
  int port_ = 0;
};

inline std::string NmeaLatLon(double deg, bool lat) {
  const double a = std::abs(deg);
  const int whole = static_cast<int>(a);
  char text[48];
  std::snprintf(text, sizeof text, lat ? "%02d%09.6f,%c" : "%03d%09.6f,%c", whole,
                (a - whole) * 60.0, lat ? (deg >= 0 ? 'N' : 'S') : (deg >= 0 ? 'E' : 'W'));
  return text;
}

/// The generated epochs (the truth: the values the NMEA text carries exactly) and the datagrams.
struct LiveTrack {
  struct Epoch {
    std::int64_t stamp_ns;
    double lat_deg, lon_deg, height_m, heading_deg;
  };
  std::vector<Epoch> epochs;
  std::vector<std::string> datagrams;
};

/// 61 epochs at 10 Hz from 1 s before now_ns (rounded to 0.1 s), one datagram each; with
/// `moving` false the tracker stands still at the first epoch's position with heading 40 deg
/// (then every instant of the track has the same pose).
inline LiveTrack MakeLiveTrack(std::int64_t now_ns, bool moving = true) {
  // Poses at 10 Hz from 1 s ago to 5 s ahead, stamped in UTC now: a slow straight track.
  const std::int64_t epoch_ns = (now_ns / 100'000'000) * 100'000'000 - 1'000'000'000;
  const std::time_t epoch_s = static_cast<std::time_t>(epoch_ns / 1'000'000'000);
  std::tm day{};
  gmtime_r(&epoch_s, &day);
  LiveTrack out;
  for (int step = 0; step <= 60; ++step) {
    const std::int64_t t = epoch_ns + step * 100'000'000LL;
    const int k = moving ? step : 0;
    const std::time_t ts = static_cast<std::time_t>(t / 1'000'000'000);
    std::tm tm{};
    gmtime_r(&ts, &tm);
    char hms[40];
    std::snprintf(hms, sizeof hms, "%02d%02d%02d.%02d", tm.tm_hour, tm.tm_min, tm.tm_sec,
                  static_cast<int>((t / 10'000'000) % 100));
    // Minutes with 6 decimals are exact in the text: use the parsed values as the truth.
    const std::string lat = NmeaLatLon(45.0 + (30.0 + k * 0.0001) / 60.0, true);
    const std::string lon = NmeaLatLon(-(120.0 + (15.0 + k * 0.0002) / 60.0), false);
    const double height = 100.0 + 0.01 * k + 20.0;
    const double heading = moving ? 10.0 + 1.0 * k : 40.0;
    out.epochs.push_back({t, 45.0 + (30.0 + k * 0.0001) / 60.0,
                          -(120.0 + (15.0 + k * 0.0002) / 60.0), height, heading});
    std::string datagram;
    if (step == 0) {
      char date[32];
      std::snprintf(date, sizeof date, "%02d%02d%02d", day.tm_mday, day.tm_mon + 1,
                    day.tm_year % 100);
      datagram +=
          nmea::testing::WithChecksum("GPRMC," + std::string(hms) + ",A," + lat + "," + lon +
                                      (moving ? ",0.1,0.0," : ",0.0,0.0,") + date + ",,,A") +
          "\r\n";
    }
    char alt[32];
    std::snprintf(alt, sizeof alt, "%.2f", 100.0 + 0.01 * k);
    datagram += nmea::testing::WithChecksum("GNGGA," + std::string(hms) + "," + lat + "," + lon +
                                            ",4,12,0.8," + alt + ",M,20.00,M,,") +
                "\r\n";
    char pashr[96];
    std::snprintf(pashr, sizeof pashr, "PASHR,%s,%06.2f,T,+00.50,-00.30,0.00,0.020,0.020,0.050,2,1",
                  hms, heading);
    datagram += nmea::testing::WithChecksum(pashr) + "\r\n";
    out.datagrams.push_back(std::move(datagram));
  }
  return out;
}

}  // namespace ldst::ingest::testing
