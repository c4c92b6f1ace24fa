#include "line_framer.hpp"

namespace ldst::ingest {

void LineFramer::EndLine(const LineHandler& on_line) {
  if (too_long_) {
    too_long_ = false;
    line_.clear();
    return;  // already reported when it overflowed
  }
  on_line(line_, false);
  line_.clear();
}

void LineFramer::Feed(std::string_view bytes, bool end_of_message, const LineHandler& on_line) {
  for (char c : bytes) {
    if (c == '\n' || c == '\r') {
      // CR LF, LF CR, or runs of them: not reported as empty lines.
      if (line_.empty() && !too_long_) continue;
      EndLine(on_line);
      continue;
    }
    if (too_long_) continue;
    line_.push_back(c);
    if (line_.size() > max_line_bytes_) {
      on_line(line_, true);
      too_long_ = true;
      line_.clear();
    }
  }
  if (end_of_message && (!line_.empty() || too_long_)) EndLine(on_line);
}

void LineFramer::Finish(const LineHandler& on_line) {
  if (!line_.empty() || too_long_) EndLine(on_line);
}

}  // namespace ldst::ingest
