#include "bus/replay_window.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

#include <fmt/format.h>

namespace ldst::bus {
namespace {

// A finite number in (0, max] from `name`; `value` unchanged when the variable is unset/empty.
Status ReadPositive(const char* name, double max, double* value) {
  const char* text = std::getenv(name);
  if (text == nullptr || *text == '\0') return Status::Ok();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !std::isfinite(v) || v <= 0 || v > max) {
    return InvalidArgument(fmt::format("{}: '{}' is not a number in (0, {}]", name, text, max));
  }
  *value = v;
  return Status::Ok();
}

}  // namespace

std::int32_t ReplayWindow::Depth() const {
  const double depth = std::ceil(window_s * rate_hz);
  if (!(depth >= 1)) return 1;
  if (depth >= static_cast<double>(kMaxReplayDepth))
    return static_cast<std::int32_t>(kMaxReplayDepth);
  return static_cast<std::int32_t>(depth);
}

Status ValidateReplayWindow(const ReplayWindow& window) {
  if (!(window.window_s > 0 && window.window_s <= 3600)) {
    return InvalidArgument(
        fmt::format("{}: {} s is not in (0, 3600]", kReplayWindowVariable, window.window_s));
  }
  if (!(window.rate_hz > 0 && window.rate_hz <= 100000)) {
    return InvalidArgument(
        fmt::format("{}: {} Hz is not in (0, 100000]", kReplayRateVariable, window.rate_hz));
  }
  if (window.max_trackers < 1 || window.max_trackers > 100000) {
    return InvalidArgument(fmt::format("{}: {} is not in [1, 100000]", kReplayMaxTrackersVariable,
                                       window.max_trackers));
  }
  if (std::ceil(window.window_s * window.rate_hz) > static_cast<double>(kMaxReplayDepth) ||
      window.MaxSamples() > kMaxReplaySamples) {
    return InvalidArgument(fmt::format(
        "{} * {} * {}: a window of {} s at {} Hz for {} trackers is {:.0f} samples; at most {} "
        "per tracker and {} in all (about {} MiB)",
        kReplayWindowVariable, kReplayRateVariable, kReplayMaxTrackersVariable, window.window_s,
        window.rate_hz, window.max_trackers,
        std::ceil(window.window_s * window.rate_hz) * window.max_trackers, kMaxReplayDepth,
        kMaxReplaySamples, kMaxReplayBytes >> 20));
  }
  return Status::Ok();
}

Result<ReplayWindow> ReplayWindowFromEnvironment() {
  ReplayWindow window;
  if (Status s = ReadPositive(kReplayWindowVariable, 3600, &window.window_s); !s.ok()) return s;
  if (Status s = ReadPositive(kReplayRateVariable, 100000, &window.rate_hz); !s.ok()) return s;
  double trackers = window.max_trackers;
  if (Status s = ReadPositive(kReplayMaxTrackersVariable, 100000, &trackers); !s.ok()) return s;
  if (trackers != std::floor(trackers)) {
    return InvalidArgument(
        fmt::format("{}: {} is not a whole number", kReplayMaxTrackersVariable, trackers));
  }
  window.max_trackers = static_cast<std::int32_t>(trackers);
  if (Status s = ValidateReplayWindow(window); !s.ok()) return s;
  return window;
}

}  // namespace ldst::bus
