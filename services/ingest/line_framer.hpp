#pragma once
// LineFramer: splits a byte stream (chunks split anywhere) into lines ended by CR, LF or any run
// of them (so CR LF and LF CR end one line, and no empty line is reported between them). The
// range channel's parsers (lds_line.hpp, rangefinder_sentence.hpp) take its lines.

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace ldst::ingest {

class LineFramer {
 public:
  /// `too_long`: the line passed max_line_bytes; `line` is then its first max_line_bytes + 1
  /// bytes, reported once, and the rest of it up to its end is skipped.
  using LineHandler = std::function<void(std::string_view line, bool too_long)>;

  explicit LineFramer(std::size_t max_line_bytes) : max_line_bytes_(max_line_bytes) {}

  /// Consumes a chunk. `end_of_message`: the chunk is a whole message (a UDP datagram), so an
  /// unterminated last line ends with it.
  void Feed(std::string_view bytes, bool end_of_message, const LineHandler& on_line);
  /// End of stream: a last line without CR/LF is handed out.
  void Finish(const LineHandler& on_line);

 private:
  void EndLine(const LineHandler& on_line);
  std::size_t max_line_bytes_;
  std::string line_;
  bool too_long_ = false;
};

}  // namespace ldst::ingest
