#include "gateway/web/feed_tickets.hpp"

#include <fmt/format.h>
#include <openssl/evp.h>
#include <openssl/rand.h>

namespace ldst::gateway {
namespace {

constexpr std::size_t kTicketBytes = 32;

std::array<unsigned char, 32> DigestOf(const std::string& ticket) {
  std::array<unsigned char, 32> digest{};
  unsigned int size = 0;
  EVP_Digest(ticket.data(), ticket.size(), digest.data(), &size, EVP_sha256(), nullptr);
  return digest;
}

}  // namespace

Result<std::string> FeedTickets::Issue(const std::string& authorization, Clock::time_point now) {
  std::array<unsigned char, kTicketBytes> random{};
  if (RAND_bytes(random.data(), static_cast<int>(random.size())) != 1)
    return Status{StatusCode::kInternal, "ticket: the random generator failed"};
  std::string ticket;
  for (unsigned char byte : random) ticket += fmt::format("{:02x}", byte);
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = tickets_.begin(); it != tickets_.end();)
    it = it->second.expires <= now ? tickets_.erase(it) : std::next(it);
  if (tickets_.size() >= capacity_)
    return Status{StatusCode::kUnavailable,
                  fmt::format("ticket: {} feed tickets are outstanding (the most allowed); each "
                              "expires {} ms after it was issued",
                              capacity_, lifetime_.count())};
  tickets_[DigestOf(ticket)] = Entry{authorization, now + lifetime_};
  return ticket;
}

Result<std::string> FeedTickets::Redeem(const std::string& ticket, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = tickets_.find(DigestOf(ticket));
  if (it == tickets_.end())
    return Status{StatusCode::kUnauthenticated,
                  "ticket: unknown or already used (a feed ticket works once: POST "
                  "/api/v1/events/tickets for a new one)"};
  Entry entry = std::move(it->second);
  tickets_.erase(it);
  if (entry.expires <= now)
    return Status{StatusCode::kUnauthenticated,
                  fmt::format("ticket: expired (a feed ticket is valid {} ms: POST "
                              "/api/v1/events/tickets for a new one)",
                              lifetime_.count())};
  return entry.authorization;
}

std::size_t FeedTickets::outstanding() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return tickets_.size();
}

}  // namespace ldst::gateway
