#include "service/screen_config.hpp"

#include <fmt/format.h>

namespace ldst::service {

Status ReadScreenConfig(io::ConfigReader& config, const std::string& where,
                        msg::ScreenOptions* options) {
  const io::JsonValue* member = config.Child("observations");
  if (member == nullptr) return Status::Ok();
  io::ConfigReader reader(*member, where + ".observations");
  double max_future_s = static_cast<double>(options->max_future_ns) * 1e-9;
  std::int64_t max_trackers = static_cast<std::int64_t>(options->max_trackers);
  reader.Strings("trackers", &options->trackers)
      .Number("max_future_s", &max_future_s)
      .Integer("max_trackers", &max_trackers);
  if (Status s = reader.Finish(); !s.ok()) return s;
  if (!(max_future_s >= 0.0 && max_future_s <= 31'622'400.0)) {
    return InvalidArgument(fmt::format(
        "{}.observations.max_future_s = {}: must be in [0, 31622400]", where, max_future_s));
  }
  if (max_trackers < 1 || max_trackers > 1'000'000) {
    return InvalidArgument(fmt::format("{}.observations.max_trackers = {}: must be in [1, 1000000]",
                                       where, max_trackers));
  }
  options->max_future_ns = static_cast<std::int64_t>(max_future_s * 1e9);
  options->max_trackers = static_cast<std::size_t>(max_trackers);
  return Status::Ok();
}

Status ValidateScreenConfig(const msg::ScreenOptions& options, const std::string& where) {
  for (const std::string& id : options.trackers) {
    if (id.empty() || id.size() > 63) {
      return InvalidArgument(
          fmt::format("{}.observations.trackers: \"{}\" must be 1 to 63 bytes (an Id)", where, id));
    }
  }
  return Status::Ok();
}

const char* ScreenConfigHelp() {
  return "    \"observations\": {               checks of every received Observation:\n"
         "      \"trackers\": [],               allow-list of tracker ids ([] = any id)\n"
         "      \"max_future_s\": 86400,        stamps further ahead of this clock are rejected\n"
         "      \"max_trackers\": 4096}         distinct ids kept when trackers is []\n";
}

}  // namespace ldst::service
