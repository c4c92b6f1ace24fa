#include "messages/observation_screen.hpp"

#include <utility>

#include <fmt/format.h>

#include "bus/strings.hpp"
#include "messages/messages.hpp"

namespace ldst::msg {
namespace {

Screening Reject(Status status) {
  Screening s;
  s.field = FieldOfMessage(status.message());
  s.status = std::move(status);
  return s;
}

}  // namespace

std::string FieldOfMessage(std::string_view message) {
  return std::string(message.substr(0, message.find_first_of(" :")));
}

ObservationScreen::ObservationScreen(ScreenOptions options)
    : options_(std::move(options)), allowed_(options_.trackers.begin(), options_.trackers.end()) {}

Screening ObservationScreen::Check(const ldst_Observation& idl, Observation* parsed,
                                   std::int64_t now_ns, const Result<std::string>& writer_tracker) {
  const std::string_view tracker = bus::ViewFixed(idl.tracker_id);
  if (!writer_tracker.ok()) {
    return Reject(InvalidArgument(fmt::format("tracker_id = \"{}\": not bound to its writer: {}",
                                              tracker, writer_tracker.status().message())));
  }
  if (!writer_tracker->empty() && *writer_tracker != tracker) {
    return Reject(InvalidArgument(
        fmt::format("tracker_id = \"{}\": its writer publishes in tracker \"{}\"'s partition",
                    tracker, *writer_tracker)));
  }
  return Check(idl, parsed, now_ns);
}

Screening ObservationScreen::Check(const ldst_Observation& idl, Observation* parsed,
                                   std::int64_t now_ns) {
  const std::string_view tracker = bus::ViewFixed(idl.tracker_id);
  if (tracker.empty()) return Reject(InvalidArgument("tracker_id: must not be empty"));
  auto last = last_.find(tracker);
  if (last == last_.end()) {
    if (!allowed_.empty() && !allowed_.contains(tracker)) {
      return Reject(InvalidArgument(
          fmt::format("tracker_id = \"{}\": not in the configured trackers", tracker)));
    }
    if (allowed_.empty() && last_.size() >= options_.max_trackers) {
      return Reject(InvalidArgument(fmt::format(
          "tracker_id = \"{}\": {} trackers already seen (max_trackers)", tracker, last_.size())));
    }
  }
  if (Status valid = ValidateIncomingObservation(idl, parsed); !valid.ok())
    return Reject(std::move(valid));
  if (idl.stamp_ns > now_ns && idl.stamp_ns - now_ns > options_.max_future_ns) {
    return Reject(InvalidArgument(
        fmt::format("stamp_ns = {}: {:.3f} s ahead of this host's clock (limit {:.3f} s)",
                    idl.stamp_ns, static_cast<double>(idl.stamp_ns - now_ns) * 1e-9,
                    static_cast<double>(options_.max_future_ns) * 1e-9)));
  }
  if (last == last_.end()) {
    last_.emplace(std::string(tracker), Last{idl.sequence, idl.stamp_ns});
    return {};
  }
  Screening verdict = CheckOrder(idl, &last->second);
  if (verdict.ok()) last->second = {idl.sequence, idl.stamp_ns};
  return verdict;
}

Screening ObservationScreen::CheckOrder(const ldst_Observation& idl, Last* last) const {
  if (idl.sequence == last->sequence) {
    return Reject(InvalidArgument(
        fmt::format("sequence = {}: duplicate (last accepted: sequence {}, stamp_ns {})",
                    idl.sequence, last->sequence, last->stamp_ns)));
  }
  // A lower sequence is a restarted writer, whatever its stamp: ldst-ingest numbers every
  // session from 1, a simulated or replayed session stamps from its own start (which may be
  // before the end of one that ran at N x speed), and a reader that matched late misses the
  // first samples. Without the writer's identity a replay of old samples looks the same; that
  // is DDS Security's to stop (docs/security.md).
  Screening accepted;
  if (idl.sequence < last->sequence) {
    accepted.restarted = true;
    return accepted;
  }
  if (idl.stamp_ns < last->stamp_ns) {
    return Reject(InvalidArgument(
        fmt::format("stamp_ns = {}: goes backwards (last accepted: stamp_ns {}, sequence {})",
                    idl.stamp_ns, last->stamp_ns, last->sequence)));
  }
  if (idl.sequence > last->sequence + 1) accepted.skipped = idl.sequence - last->sequence - 1;
  return accepted;
}

}  // namespace ldst::msg
