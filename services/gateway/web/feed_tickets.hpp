#pragma once
// Single-use tickets for the web view's live feed. A browser's EventSource cannot set headers,
// and a token in a URL ends up in access logs, proxies and browser history; so the page asks
// for a ticket with its token in the Authorization header (POST /api/v1/events/tickets) and
// opens the feed with ?ticket=TICKET. A ticket is 32 random bytes (hex), stands for the
// Authorization value it was issued for, works once, and expires after its lifetime: a ticket
// copied out of a log is already spent or stale. At most `capacity` tickets are outstanding;
// expired ones are pruned on every Issue. Only SHA-256 digests of tickets are kept, so the
// look-up leaks nothing about a ticket through its timing.

#include <array>
#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <string>

#include "base/result.hpp"

namespace ldst::gateway {

class FeedTickets {
 public:
  using Clock = std::chrono::steady_clock;
  FeedTickets(std::size_t capacity, std::chrono::milliseconds lifetime)
      : capacity_(capacity), lifetime_(lifetime) {}

  /// A new ticket for `authorization` ("" = anonymous), valid until now + lifetime.
  /// kUnavailable (HTTP 503) when `capacity` unexpired tickets are outstanding; kInternal when the
  /// random generator fails.
  Result<std::string> Issue(const std::string& authorization, Clock::time_point now);
  /// The Authorization value the ticket was issued for; the ticket is spent. kUnauthenticated
  /// (naming "ticket") when it is unknown, already used or expired.
  Result<std::string> Redeem(const std::string& ticket, Clock::time_point now);
  std::chrono::milliseconds lifetime() const { return lifetime_; }
  /// Unexpired, unused tickets (as of the last Issue's pruning).
  std::size_t outstanding() const;

 private:
  struct Entry {
    std::string authorization;
    Clock::time_point expires;
  };
  const std::size_t capacity_;
  const std::chrono::milliseconds lifetime_;
  mutable std::mutex mutex_;
  std::map<std::array<unsigned char, 32>, Entry> tickets_;  // by SHA-256 of the ticket
};

}  // namespace ldst::gateway
