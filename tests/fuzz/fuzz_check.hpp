#pragma once
// What every fuzz target shares: the libFuzzer entry point's signature, the input as text, and
// LDST_FUZZ_CHECK, which aborts (a finding for libFuzzer, a failed test in the replay build) when
// a property of the code under test does not hold: an error without a message, a non-finite
// value accepted, a round trip that changes the value.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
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

/// A duration an accepted config gives (`seconds`) can be added to a clock reading in int64 ns
/// since the epoch (`now + milliseconds(timeout_ms)`) without overflow: the property that every
/// config target checks for each duration member it accepts.
inline bool FitsClockNs(double seconds) {
  const double now_ns = static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                std::chrono::system_clock::now().time_since_epoch())
                                                .count());
  return seconds >= 0.0 &&
         seconds * 1e9 < static_cast<double>(std::numeric_limits<std::int64_t>::max()) - now_ns;
}
inline bool FitsClockNs(std::int64_t milliseconds) {
  return FitsClockNs(static_cast<double>(milliseconds) * 1e-3);
}

/// The stream targets' input: up to 4 bytes of read sizes, then the stream.
struct ChunkedInput {
  std::string_view chunk_sizes;  ///< each byte b is one read of b + 1 bytes, cycled
  std::string_view bytes;
};
inline ChunkedInput SplitChunkedInput(const std::uint8_t* data, std::size_t size) {
  const std::size_t header = size < 4 ? size : 4;
  return {AsText(data, header), AsText(data + header, size - header)};
}

/// Calls feed(piece) for consecutive pieces of `bytes`: all at once when `chunk_sizes` is
/// empty, else in reads of the sizes it gives.
template <typename Feed>
void FeedInChunks(std::string_view bytes, std::string_view chunk_sizes, Feed feed) {
  std::size_t at = 0, next_size = 0;
  while (at < bytes.size()) {
    std::size_t chunk = bytes.size() - at;
    if (!chunk_sizes.empty())
      chunk = 1 + static_cast<unsigned char>(chunk_sizes[next_size++ % chunk_sizes.size()]);
    if (chunk > bytes.size() - at) chunk = bytes.size() - at;
    feed(bytes.substr(at, chunk));
    at += chunk;
  }
}

/// A line framer (Feed(piece, end_of_message, on_line) and Finish(on_line)) over `bytes` in the
/// reads `chunk_sizes` gives (FeedInChunks), then finished.
template <typename Framer, typename OnLine>
void FrameInChunks(Framer& framer, std::string_view bytes, std::string_view chunk_sizes,
                   const OnLine& on_line) {
  FeedInChunks(bytes, chunk_sizes, [&](std::string_view piece) {
    framer.Feed(piece, /*end_of_message=*/false, on_line);
  });
  framer.Finish(on_line);
}

/// The input split by SplitChunkedInput; frame(bytes, chunk_sizes) (the lines and outcomes a
/// framer gives, in reads of chunk_sizes) must be the same whole and chunked. Returns the bytes.
template <typename Frame>
std::string_view CheckFramingIgnoresChunks(const std::uint8_t* data, std::size_t size,
                                           const Frame& frame) {
  const ChunkedInput input = SplitChunkedInput(data, size);
  LDST_FUZZ_CHECK(frame(input.bytes, std::string_view{}) == frame(input.bytes, input.chunk_sizes),
                  "chunking changes no line");
  return input.bytes;
}

}  // namespace ldst::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
