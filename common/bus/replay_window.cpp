#include "bus/replay_window.hpp"

#include <algorithm>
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
  double depth = std::ceil(window_s * rate_hz);
  if (max_trackers >= 1 && max_mib >= 1) {
    const std::int64_t per_tracker = (max_mib << 20) / (kReplaySampleBytes * max_trackers);
    depth = std::min(depth, static_cast<double>(per_tracker));
  }
  if (!(depth >= 1)) return 1;
  if (depth >= static_cast<double>(kMaxReplayDepth))
    return static_cast<std::int32_t>(kMaxReplayDepth);
  return static_cast<std::int32_t>(depth);
}

std::string ReplayWindow::Describe() const {
  return fmt::format("{:g} s at {:g} Hz: {} samples per tracker for {} trackers, {} MiB at most",
                     WindowS(), rate_hz, Depth(), max_trackers, MaxBytes() >> 20);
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
  if (window.max_mib < 16 || window.max_mib > kMaxReplayMib) {
    return InvalidArgument(fmt::format("{}: {} is not in [16, {}]", kReplayMaxMibVariable,
                                       window.max_mib, kMaxReplayMib));
  }
  const double wanted = std::ceil(window.window_s * window.rate_hz);
  if (wanted > static_cast<double>(kMaxReplayDepth)) {
    return InvalidArgument(
        fmt::format("{} * {}: {} s at {} Hz is {:.0f} samples per tracker; at "
                    "most {}",
                    kReplayWindowVariable, kReplayRateVariable, window.window_s, window.rate_hz,
                    wanted, kMaxReplayDepth));
  }
  // At least 1 s of the window (or all of a shorter one) must survive the memory bound.
  if (window.Depth() < std::min(wanted, std::ceil(window.rate_hz))) {
    return InvalidArgument(fmt::format(
        "{} / {}: {} MiB for {} trackers leaves {} samples per tracker, {:g} s at {} Hz ({}); "
        "at least 1 s is needed: raise {} or lower {} or {}",
        kReplayMaxMibVariable, kReplayMaxTrackersVariable, window.max_mib, window.max_trackers,
        window.Depth(), window.WindowS(), window.rate_hz, kReplayRateVariable,
        kReplayMaxMibVariable, kReplayMaxTrackersVariable, kReplayRateVariable));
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
  double mib = static_cast<double>(window.max_mib);
  if (Status s = ReadPositive(kReplayMaxMibVariable, kMaxReplayMib, &mib); !s.ok()) return s;
  if (mib != std::floor(mib)) {
    return InvalidArgument(fmt::format("{}: {} is not a whole number", kReplayMaxMibVariable, mib));
  }
  window.max_mib = static_cast<std::int64_t>(mib);
  if (Status s = ValidateReplayWindow(window); !s.ok()) return s;
  return window;
}

}  // namespace ldst::bus
