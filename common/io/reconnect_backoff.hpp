#pragma once
// The delay before a transport tries again to reach its peer (a TCP connect, a serial device's
// open): `initial` after the first failure, doubled after each further one up to `max`, and
// back to `initial` once the peer is reached. ldst-ingest's TCP and serial inputs and ldst-cot's
// TCP outputs use it.

#include <algorithm>
#include <chrono>

namespace ldst::io {

class ReconnectBackoff {
 public:
  using Clock = std::chrono::steady_clock;

  /// `initial_s` and `max_s` in seconds, initial_s <= max_s (the configs check it).
  ReconnectBackoff(double initial_s, double max_s)
      : initial_(ToDuration(initial_s)), max_(ToDuration(max_s)), delay_(initial_) {}

  /// An attempt failed at `now`: the next one is due after the current delay (returned, for the
  /// log line), and the delay after that is doubled (at most `max`).
  Clock::duration Failed(Clock::time_point now) {
    const Clock::duration waited = delay_;
    retry_at_ = now + waited;
    delay_ = std::min(delay_ * 2, max_);
    return waited;
  }
  /// The peer was lost at `now` after it had been reached: retry after the current delay
  /// (`initial`, since reaching it reset the delay), without doubling it.
  Clock::duration Lost(Clock::time_point now) {
    retry_at_ = now + delay_;
    return delay_;
  }
  /// The peer was reached: the next failure waits `initial` again.
  void Reached() { delay_ = initial_; }

  /// When the next attempt is due (after Failed or Lost).
  Clock::time_point retry_at() const { return retry_at_; }
  /// True while no failure has doubled the delay since the peer was last reached (or ever):
  /// the next Failed() is the first of a streak.
  bool at_initial() const { return delay_ == initial_; }

  static double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

 private:
  static Clock::duration ToDuration(double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }
  Clock::duration initial_, max_, delay_;
  Clock::time_point retry_at_{};
};

}  // namespace ldst::io
