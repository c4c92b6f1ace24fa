// The flags ldstctl runs create and network-runs create share.
#include "run_flags.hpp"

#include <google/protobuf/util/time_util.h>

#include "options.hpp"

namespace ldst::ctl {

using google::protobuf::util::TimeUtil;

Result<v1::AttitudeModel> ModelFromName(const std::string& text) {
  if (text.empty() || text == "unspecified") return v1::ATTITUDE_MODEL_UNSPECIFIED;
  if (text == "paper") return v1::ATTITUDE_MODEL_PAPER;
  if (text == "tilt") return v1::ATTITUDE_MODEL_TILT;
  if (text == "euler") return v1::ATTITUDE_MODEL_EULER;
  return InvalidArgument("--model: must be paper, tilt or euler, got '" + text + "'");
}

Status ReadSightings(const Session& s, const SightingFlags& f,
                     std::optional<v1::CollectSightings>* collect_out,
                     std::optional<v1::TimeWindow>* window_out) {
  const bool collect = s.Given("--collect");
  const bool window = s.Given("--window-start") || s.Given("--window-end");
  if (collect == window)
    return InvalidArgument("give either --collect N or --window-start and --window-end");
  if (collect) {
    v1::CollectSightings& c = collect_out->emplace();
    c.set_count(static_cast<std::uint32_t>(f.collect));
    if (!s.Given("--collect-timeout")) return Status::Ok();
    Result<std::optional<Nanos>> timeout = ParseDuration(f.collect_timeout, "--collect-timeout");
    if (!timeout.ok()) return timeout.status();
    if (timeout->has_value())
      *c.mutable_timeout() = TimeUtil::NanosecondsToDuration((*timeout)->count());
    return Status::Ok();
  }
  if (!s.Given("--window-start") || !s.Given("--window-end"))
    return InvalidArgument("a window needs both --window-start and --window-end");
  const auto now = std::chrono::system_clock::now();
  Result<google::protobuf::Timestamp> start = ParseTime(f.window_start, "--window-start", now);
  if (!start.ok()) return start.status();
  Result<google::protobuf::Timestamp> end = ParseTime(f.window_end, "--window-end", now);
  if (!end.ok()) return end.status();
  v1::TimeWindow& w = window_out->emplace();
  *w.mutable_start_time() = *start;
  *w.mutable_end_time() = *end;
  return Status::Ok();
}

std::vector<std::string> SplitParams(const std::string& text) {
  std::vector<std::string> out;
  if (text.empty()) return out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    out.push_back(
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

void AddSightingFlags(CLI::App* verb, SightingFlags* f, const std::string& collect_help) {
  verb->add_option("--collect", f->collect, collect_help)
      ->check(CLI::Range(0LL, 4294967295LL))
      ->default_str("");
  verb->add_option("--collect-timeout", f->collect_timeout,
                   "give up collecting after this long (default: the server's, 60s)");
  verb->add_option("--window-start", f->window_start,
                   "use stored sightings from this time (RFC 3339, now, now-5m)");
  verb->add_option("--window-end", f->window_end, "... to this time, exclusive");
}

}  // namespace ldst::ctl
