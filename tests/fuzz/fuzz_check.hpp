#pragma once
// What every fuzz target shares: the libFuzzer entry point's signature, the input as text, and
// LDST_FUZZ_CHECK, which aborts (a finding for libFuzzer, a failed test in the replay build) when
// a property of the code under test does not hold: an error without a message, a non-finite
// value accepted, a round trip that changes the value.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#define LDST_FUZZ_CHECK(condition, what)                                                 \
  do {                                                                                   \
    if (!(condition)) {                                                                  \
      std::fprintf(stderr, "%s:%d: fuzz property failed: %s (%s)\n", __FILE__, __LINE__, \
                   #condition, what);                                                    \
      std::abort();                                                                      \
    }                                                                                    \
  } while (false)

namespace ldst::fuzz {

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace ldst::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
