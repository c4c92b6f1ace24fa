#pragma once
// The longest durations a config file may give (timeouts, periods, gaps, retry delays, ages).
// A service adds a configured duration to a clock reading in int64 nanoseconds
// (`steady_clock::now() + milliseconds(timeout_ms)`, `now_ns - max_age_s * 1e9`); an unbounded
// member (JSON allows 1e300, and integers up to 2^53) overflows that sum, which is undefined
// behaviour in C++ and a silently wrong deadline in practice. Every reader checks its duration
// members against these bounds and names the member when one is out of range.

#include <cstdint>

namespace ldst {

/// A timeout, period, gap or retry delay: at most one day.
inline constexpr std::int64_t kMaxConfigDurationMs = 86'400'000;
inline constexpr double kMaxConfigDurationS = 86'400.0;
/// An age for retention: at most 100 years of 365 days (3.2e18 ns, far from int64's 9.2e18).
inline constexpr std::int64_t kMaxConfigAgeS = 3'153'600'000;

}  // namespace ldst
