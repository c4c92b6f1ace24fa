#include "session_runner.hpp"

#include <utility>

#include "ingest_counters.hpp"
#include "io/number_text.hpp"
#include "messages/messages.hpp"

namespace ldst::ingest {
namespace {

using namespace std::chrono_literals;

constexpr std::size_t kMaxSessionBatch = 200;  // samples per loop turn (and per ack wait at max)

/// Plays a list of observations (simulated or replayed) at their recorded pace.
class SessionRunner final : public Runner {
 public:
  SessionRunner(const Shared& shared, const TrackerConfig& tracker, bool several,
                std::vector<Observation> observations, std::vector<ReferencePoint> references,
                Pace pace, std::int64_t session_start_ns, const char* source)
      : Runner(shared, tracker, several),
        observations_(std::move(observations)),
        references_(std::move(references)),
        pace_(pace),
        configured_start_ns_(session_start_ns),
        source_(source),
        simulated_(std::string(source) == "sim"),
        count_counter_(simulated_ ? counter::kSimObservations : counter::kReplayObservations) {
    wait_deadline_ =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(shared.config->wait_for_readers_s));
  }

  void Service(Clock::time_point now) override {
    if (state_ == State::kWaiting) {
      const Result<std::uint32_t> readers =
          output_.shared().bus->For(output_.tracker().tracker_id).observation->MatchedReaders();
      const bool matched =
          readers.ok() &&
          *readers >= static_cast<std::uint32_t>(output_.shared().config->wait_for_readers);
      if (!matched && now < wait_deadline_) return;
      if (!matched) {
        output_.Warn(
            "no_reader",
            {{"tracker_id", output_.tracker().tracker_id},
             {"detail", "fewer than " + std::to_string(output_.shared().config->wait_for_readers) +
                            " Observation readers matched within " +
                            io::FormatShortest(output_.shared().config->wait_for_readers_s) +
                            " s; starting anyway"}},
            "too few Observation readers matched; started anyway");
      }
      Begin(now);
    }
    if (state_ != State::kRunning) return;
    std::size_t emitted = 0;
    while (next_ < observations_.size() && emitted < kMaxSessionBatch) {
      if (!pace_.max && DueTime(next_) > now) break;
      Emit(observations_[next_]);
      ++next_;
      ++emitted;
    }
    // At max speed, let the readers' acknowledgements pace us (reliable, no loss).
    if (pace_.max && emitted > 0) output_.shared().bus->WaitForAcks(kAckWait);
    if (next_ >= observations_.size()) {
      state_ = State::kDone;
      output_.shared().log->Info("session_done",
                                 {{"tracker_id", output_.tracker().tracker_id},
                                  {"source", source_},
                                  {"observations", static_cast<double>(observations_.size())},
                                  {"last_sequence", static_cast<double>(output_.sequence())}});
    }
  }
  Clock::time_point NextWake(Clock::time_point now) const override {
    switch (state_) {
      case State::kWaiting:
        return now + 20ms;
      case State::kRunning:
        return pace_.max ? now : DueTime(next_);
      case State::kDone:
        return Clock::time_point::max();
    }
    return Clock::time_point::max();
  }
  bool finite() const override { return true; }
  bool done() const override { return state_ == State::kDone; }

 private:
  enum class State { kWaiting, kRunning, kDone };

  void Begin(Clock::time_point now) {
    state_ = State::kRunning;
    start_steady_ = now;
    session_start_ns_ = configured_start_ns_ > 0 ? configured_start_ns_ : msg::NowNs();
    first_stamp_s_ = observations_.empty() ? 0.0 : observations_.front().stamp_s;
    output_.shared().log->Info("session_start",
                               {{"tracker_id", output_.tracker().tracker_id},
                                {"source", source_},
                                {"observations", static_cast<double>(observations_.size())},
                                {"speed", PaceText(pace_)},
                                {"session_start_ns", std::to_string(session_start_ns_)}});
    for (const ReferencePoint& point : references_) {
      ldst_ReferencePoint idl{};
      Status s = msg::ReferencePointToIdl(point, false, &idl);
      if (s.ok()) s = output_.shared().bus->reference_writer->Write(idl);
      output_.CountPublish(s, counter::kReferencesPublished);
    }
  }
  Clock::time_point DueTime(std::size_t i) const {
    if (i >= observations_.size()) return Clock::time_point::max();
    const double offset_s = (observations_[i].stamp_s - first_stamp_s_) / pace_.factor;
    return start_steady_ +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(offset_s));
  }
  void Emit(const Observation& observation) {
    const std::int64_t stamp_ns =
        session_start_ns_ + static_cast<std::int64_t>(std::llround(observation.stamp_s * 1e9));
    PoseReading pose;
    pose.stamp_ns = stamp_ns;
    pose.position = observation.observer;
    pose.attitude = observation.attitude;
    pose.sigma_position_m = observation.sigma.position_m;
    pose.sigma_heading_rad = observation.sigma.heading_rad;
    pose.sigma_pitch_rad = observation.sigma.pitch_rad;
    pose.sigma_roll_rad = observation.sigma.roll_rad;
    output_.WritePose(pose, source_);
    RangeReading range;
    range.stamp_ns = stamp_ns;
    range.range_m = observation.range_m;
    range.sigma_range_m = observation.sigma.range_m;
    range.reference_id = observation.reference_id.value_or("");
    output_.OnRange(range);

    Observation mine = observation;
    mine.tracker_id = output_.tracker().tracker_id;
    if (output_.PublishObservation(mine, stamp_ns, {}, simulated_)) {
      output_.counters().Add(count_counter_);
    }
  }

  std::vector<Observation> observations_;
  std::vector<ReferencePoint> references_;
  Pace pace_;
  std::int64_t configured_start_ns_;
  const char* source_;
  const bool simulated_;  ///< the simulator (a replayed session is real data)
  const char* count_counter_;
  State state_ = State::kWaiting;
  Clock::time_point wait_deadline_;
  Clock::time_point start_steady_{};
  std::int64_t session_start_ns_ = 0;
  double first_stamp_s_ = 0.0;
  std::size_t next_ = 0;
};

}  // namespace

std::unique_ptr<Runner> MakeSessionRunner(const Shared& shared, const TrackerConfig& tracker,
                                          bool several, std::vector<Observation> observations,
                                          std::vector<ReferencePoint> references, Pace pace,
                                          std::int64_t session_start_ns, const char* source) {
  return std::make_unique<SessionRunner>(shared, tracker, several, std::move(observations),
                                         std::move(references), pace, session_start_ns, source);
}

}  // namespace ldst::ingest
