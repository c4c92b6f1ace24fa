#include "recorded_runner.hpp"

#include <optional>

#include "ingest_counters.hpp"
#include "sensor_pipeline.hpp"

namespace ldst::ingest {
namespace {

using namespace std::chrono_literals;

constexpr std::size_t kMaxBatch = 500;  // lines per loop turn (and per ack wait at max)

class RecordedRunner final : public Runner {
 public:
  RecordedRunner(const Shared& shared, const TrackerConfig& tracker, bool several,
                 RecordingReader reader, Pace pace, const nmea::GeoidModel* pose_geoid,
                 const nmea::GeoidModel* position_geoid)
      : Runner(shared, tracker, several),
        pipeline_(tracker, pose_geoid, position_geoid, &output_),
        reader_(std::move(reader)),
        pace_(pace),
        wait_deadline_(Clock::now() +
                       std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(shared.config->wait_for_readers_s))) {}

  void Service(Clock::time_point now) override;
  Clock::time_point NextWake(Clock::time_point now) const override {
    if (state_ == State::kWaiting) return now + 20ms;
    if (state_ == State::kDone) return Clock::time_point::max();
    return pace_.max || !next_ ? now : DueTime(next_->receive_ns);
  }
  bool finite() const override { return true; }
  bool done() const override { return state_ == State::kDone; }
  void Stop() override {
    if (state_ != State::kDone) Finish();
  }

 private:
  enum class State { kWaiting, kRunning, kDone };

  Clock::time_point DueTime(std::int64_t receive_ns) const {
    const double offset_s =
        static_cast<double>(receive_ns - reader_.manifest().start_ns) * 1e-9 / pace_.factor;
    return start_steady_ +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(offset_s));
  }
  // Reads ahead to this tracker's next record; false at the end (or on an error, logged).
  bool Peek();
  void Finish();

  SensorPipeline pipeline_;
  RecordingReader reader_;
  Pace pace_;
  State state_ = State::kWaiting;
  Clock::time_point wait_deadline_;
  Clock::time_point start_steady_{};
  std::optional<RecordedLine> next_;
};

bool RecordedRunner::Peek() {
  while (!next_) {
    Result<std::optional<RecordedLine>> line = reader_.Next();
    if (!line.ok()) {
      output_.Warn(
          "recording_error",
          {{"tracker_id", output_.tracker().tracker_id}, {"reason", line.status().message()}},
          "recording: " + line.status().message());
      return false;
    }
    if (!*line) return false;
    if ((*line)->tracker_id == output_.tracker().tracker_id) next_ = std::move(*line);
  }
  return true;
}

void RecordedRunner::Service(Clock::time_point now) {
  if (state_ == State::kWaiting) {
    const Result<std::uint32_t> readers =
        output_.shared().bus->For(output_.tracker().tracker_id).observation->MatchedReaders();
    const auto wanted = static_cast<std::uint32_t>(output_.shared().config->wait_for_readers);
    if (!(readers.ok() && *readers >= wanted) && now < wait_deadline_) return;
    state_ = State::kRunning;
    start_steady_ = now;
  }
  if (state_ != State::kRunning) return;
  std::size_t fed = 0;
  while (fed < kMaxBatch && Peek()) {
    if (!pace_.max && DueTime(next_->receive_ns) > now) return;
    if (next_->end_of_stream) {
      pipeline_.EndOfStream(next_->channel);
    } else {
      pipeline_.FeedLine(next_->channel, next_->text, next_->receive_ns);
    }
    output_.counters().Add(counter::kRecordingLinesReplayed);
    next_.reset();
    ++fed;
  }
  if (pace_.max && fed > 0) (void)output_.shared().bus->WaitForAcks(kAckWait);
  if (fed < kMaxBatch) Finish();
}

void RecordedRunner::Finish() {
  state_ = State::kDone;
  pipeline_.Flush();
  output_.shared().log->Info("recording_done",
                             {{"tracker_id", output_.tracker().tracker_id},
                              {"observations", static_cast<double>(output_.sequence())}});
}

}  // namespace

Result<std::unique_ptr<Runner>> MakeRecordedRunner(const Shared& shared,
                                                   const TrackerConfig& tracker, bool several,
                                                   const RecordedSourceConfig& recorded,
                                                   const nmea::GeoidModel* pose_geoid,
                                                   const nmea::GeoidModel* position_geoid) {
  Result<RecordingReader> reader = RecordingReader::Open(recorded.dir);
  if (!reader.ok()) return reader.status();
  return std::unique_ptr<Runner>(
      std::make_unique<RecordedRunner>(shared, tracker, several, std::move(reader).value(),
                                       recorded.speed, pose_geoid, position_geoid));
}

}  // namespace ldst::ingest
