#pragma once
// Time bounds under the sanitizers. A bound the product promises (a service exits within 2 s of
// SIGTERM) is checked as such in build/; the sanitized builds of deploy/test.sh run the same
// tests several times slower (TSan's documentation: 5x-15x; ASan about 2x), so there a bound is
// scaled by kSanitizerSlowdown: still a bound (a hang fails), no longer the promise.

namespace ldst::testing {

#if defined(__SANITIZE_THREAD__)
inline constexpr double kSanitizerSlowdown = 5.0;
#elif defined(__SANITIZE_ADDRESS__)
inline constexpr double kSanitizerSlowdown = 2.0;
#else
inline constexpr double kSanitizerSlowdown = 1.0;
#endif

}  // namespace ldst::testing
