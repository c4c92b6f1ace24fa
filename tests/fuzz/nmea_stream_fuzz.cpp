// libFuzzer target: a byte stream through nmea::NmeaStreamParser, fed whole and again in chunks
// whose sizes come from the input. Properties: the split of the bytes into reads does not change
// what is parsed (sentences and every counter), and each yielded sentence is counted once.

#include <string_view>
#include <vector>

#include "fuzz_check.hpp"
#include "nmea/stream_parser.hpp"

namespace {

using namespace ldst::nmea;

struct Run {
  std::size_t sentences = 0;
  StreamCounters counters;
};

Run Parse(std::string_view bytes, std::string_view chunk_sizes) {
  NmeaStreamParser parser;
  std::vector<Sentence> out;
  ldst::fuzz::FeedInChunks(bytes, chunk_sizes,
                           [&](std::string_view piece) { parser.Feed(piece, &out); });
  parser.Finish(&out);
  LDST_FUZZ_CHECK(parser.recent_errors().size() <= NmeaStreamParser::kRecentErrors,
                  "recent errors are bounded");
  return {out.size(), parser.counters()};
}

bool SameCounters(const StreamCounters& a, const StreamCounters& b) {
  return a.sentences_ok == b.sentences_ok && a.checksum_errors == b.checksum_errors &&
         a.malformed == b.malformed && a.unsupported == b.unsupported &&
         a.no_fix_skipped == b.no_fix_skipped && a.empty_field_skipped == b.empty_field_skipped &&
         a.comment_lines == b.comment_lines;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto [chunk_sizes, bytes] = ldst::fuzz::SplitChunkedInput(data, size);
  const Run whole = Parse(bytes, {});
  const Run chunked = Parse(bytes, chunk_sizes);
  LDST_FUZZ_CHECK(whole.sentences == whole.counters.sentences_ok, "every sentence counted");
  LDST_FUZZ_CHECK(whole.sentences == chunked.sentences, "chunking changes no sentence");
  LDST_FUZZ_CHECK(SameCounters(whole.counters, chunked.counters), "chunking changes no counter");
  return 0;
}
