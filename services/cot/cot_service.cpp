#include "cot_service.hpp"

#include <algorithm>
#include <chrono>
#include <utility>

#include "base/status_macros.hpp"
#include "bus/bus.hpp"
#include "messages/messages.hpp"
#include "service/status.hpp"

namespace ldst::cot {
namespace {

using namespace std::chrono_literals;

constexpr dds_attach_t kStopToken = 0;
constexpr dds_attach_t kPositionToken = 1;
constexpr dds_attach_t kObservationToken = 2;
constexpr dds_attach_t kWritersMatchedToken = 3;
constexpr std::uint32_t kTakeBatch = 1024;
/// The longest the loop sleeps: the TCP outputs' connect and reconnect are serviced this often.
constexpr std::chrono::milliseconds kServicePeriod{100};
/// Refused positions logged per second at most (all are counted: cot_invalid).
constexpr std::int64_t kInvalidLogPerS = 10;

}  // namespace

struct CotService::Bus {
  bus::Participant participant;
  bus::Topic<ldst_TargetPosition> position_topic;
  bus::Topic<ldst_Observation> observation_topic;
  bus::Reader<ldst_TargetPosition> positions;
  bus::Reader<ldst_Observation> observations;
  bus::ReadCondition position_ready;
  bus::ReadCondition observation_ready;
  std::unique_ptr<bus::ShutdownSignal> stop;
  bus::WaitSet waitset;
  std::unique_ptr<service::StatusPublisher> status;
};

CotService::CotService(const CotConfig& config, service::Logger* logger)
    : config_(config), logger_(logger), limiter_(config.min_interval_ms * 1'000'000) {
  for (const char* name : {"positions_in", "observations_in", "cot_events", "cot_rate_limited",
                           "cot_invalid", "cot_events_sent_udp", "cot_send_errors_udp",
                           "cot_events_sent_tcp", "cot_tcp_dropped", "cot_rate_table_resets"})
    counters_.Get(name);
}

CotService::~CotService() = default;

Result<std::unique_ptr<CotService>> CotService::Create(const CotConfig& config,
                                                       service::Logger* logger) {
  if (Status valid = ValidateCotConfig(config); !valid.ok()) return valid;
  std::unique_ptr<CotService> self(new CotService(config, logger));
  for (const UdpEndpoint& endpoint : config.udp) {
    LDST_ASSIGN_OR_RETURN(auto out, UdpOutput::Open(endpoint));
    self->udp_.push_back(std::move(out));
  }
  for (const TcpEndpoint& endpoint : config.tcp)
    self->tcp_.push_back(std::make_unique<TcpOutput>(endpoint, &self->counters_, logger));
  LDST_ASSIGN_OR_RETURN(auto participant,
                        bus::Participant::Create(static_cast<dds_domainid_t>(config.domain)));
  LDST_ASSIGN_OR_RETURN(auto position_topic, bus::Topic<ldst_TargetPosition>::Create(participant));
  LDST_ASSIGN_OR_RETURN(auto observation_topic, bus::Topic<ldst_Observation>::Create(participant));
  // Live readers (volatile, keep-last LiveDepth() per tracker): CoT is the live picture; a
  // restart of this process sends nothing of its own outage.
  LDST_ASSIGN_OR_RETURN(auto positions,
                        bus::Reader<ldst_TargetPosition>::Create(participant, position_topic));
  LDST_ASSIGN_OR_RETURN(auto observations,
                        bus::Reader<ldst_Observation>::Create(participant, observation_topic));
  LDST_ASSIGN_OR_RETURN(auto position_ready, bus::ReadCondition::Create(positions));
  LDST_ASSIGN_OR_RETURN(auto observation_ready, bus::ReadCondition::Create(observations));
  LDST_ASSIGN_OR_RETURN(auto stop, bus::ShutdownSignal::Install(participant));
  LDST_ASSIGN_OR_RETURN(auto waitset, bus::WaitSet::Create(participant));
  const std::string process_id = config.process_id.empty()
                                     ? service::StatusPublisher::DefaultProcessId("cot")
                                     : config.process_id;
  LDST_ASSIGN_OR_RETURN(auto status, service::StatusPublisher::Create(
                                         participant, "cot", process_id, "", &self->counters_,
                                         std::chrono::milliseconds(config.status_period_ms)));
  if (Status s = waitset.Attach(stop->guard(), kStopToken); !s.ok()) return s;
  if (Status s = waitset.Attach(position_ready, kPositionToken); !s.ok()) return s;
  if (config.trackers) {
    if (Status s = waitset.Attach(observation_ready, kObservationToken); !s.ok()) return s;
    self->matched_writers_.Watch("observation_writers", observations.handle());
  }
  self->matched_writers_.Watch("position_writers", positions.handle());
  if (Status s = self->matched_writers_.WakeOn(&waitset, kWritersMatchedToken); !s.ok()) return s;
  self->options_.site = config.site.empty() ? participant.site() : config.site;
  self->options_.target_type = config.target_type;
  self->options_.tracker_type = config.tracker_type;
  self->options_.stale_s = config.stale_s;
  self->bus_.reset(new Bus{
      std::move(participant), std::move(position_topic), std::move(observation_topic),
      std::move(positions), std::move(observations), std::move(position_ready),
      std::move(observation_ready), std::move(stop), std::move(waitset), std::move(status)});
  return self;
}

void CotService::Stop() {
  if (bus_ != nullptr && bus_->stop != nullptr) bus_->stop->Request();
}

Status CotService::Run() {
  std::vector<std::string> outputs;
  for (const auto& out : udp_) outputs.push_back(out->description());
  for (const auto& out : tcp_) outputs.push_back(out->description());
  std::string joined;
  for (const std::string& o : outputs) joined += (joined.empty() ? "" : ", ") + o;
  logger_->Info("started", {{"domain", config_.domain},
                            {"site", options_.site.empty() ? "default" : options_.site},
                            {"outputs", joined},
                            {"min_interval_ms", config_.min_interval_ms}});
  if (Status s = bus_->status->Publish(service::ProcessState::kRunning, "started"); !s.ok())
    logger_->Warn("status_publish_failed", {{"reason", s.ToString()}});
  const auto period = std::min<std::chrono::milliseconds>(
      kServicePeriod, std::chrono::milliseconds(config_.status_period_ms));
  while (!bus_->stop->requested()) {
    Result<std::vector<dds_attach_t>> woke = bus_->waitset.Wait(period);
    if (!woke.ok()) return woke.status();
    if (bus_->stop->requested()) break;
    matched_writers_.Note(*woke, logger_);
    const SteadyTime now = std::chrono::steady_clock::now();
    for (auto& out : tcp_) out->Service(now);
    if (Status s = DrainPositions(); !s.ok()) return s;
    if (config_.trackers) {
      if (Status s = DrainObservations(); !s.ok()) return s;
    }
    if (Status s = bus_->status->MaybePublish(service::ProcessState::kRunning, ""); !s.ok())
      logger_->Warn("status_publish_failed", {{"reason", s.ToString()}});
  }
  logger_->Info("stopping", {{"signal", bus_->stop->signal_number()},
                             {"cot_events", counters_.Value("cot_events")},
                             {"cot_events_sent_udp", counters_.Value("cot_events_sent_udp")},
                             {"cot_events_sent_tcp", counters_.Value("cot_events_sent_tcp")}});
  (void)bus_->status->Publish(service::ProcessState::kStopping, "stopping");
  return Status::Ok();
}

Status CotService::DrainPositions() {
  for (;;) {
    auto taken = bus_->positions.Take(kTakeBatch);
    if (!taken.ok()) return taken.status();
    if (taken->empty()) return Status::Ok();
    for (const ldst_TargetPosition& position : *taken) {
      counters_.Increment("positions_in");
      const std::string tracker = bus::FromFixed(position.tracker_id);
      calibration_of_[tracker] =
          CalibrationRef{bus::FromFixed(position.calibration_id), position.calibration_version,
                         (position.flags & ldst_TARGET_CALIBRATED) != 0};
      Emit(TargetEvent(position, options_));
    }
    if (taken->size() < kTakeBatch) return Status::Ok();
  }
}

Status CotService::DrainObservations() {
  static const CalibrationRef kNone;
  for (;;) {
    auto taken = bus_->observations.Take(kTakeBatch);
    if (!taken.ok()) return taken.status();
    if (taken->empty()) return Status::Ok();
    for (const ldst_Observation& observation : *taken) {
      counters_.Increment("observations_in");
      const auto calibration = calibration_of_.find(bus::ViewFixed(observation.tracker_id));
      Emit(TrackerEvent(observation,
                        calibration == calibration_of_.end() ? kNone : calibration->second,
                        options_));
    }
    if (taken->size() < kTakeBatch) return Status::Ok();
  }
}

void CotService::Emit(const CotEvent& event) {
  if (Status s = CheckEvent(event); !s.ok()) {
    counters_.Increment("cot_invalid");
    const std::int64_t now = msg::NowNs();
    if (now - invalid_logged_window_start_ns_ >= 1'000'000'000) {
      invalid_logged_window_start_ns_ = now;
      invalid_logged_in_window_ = 0;
    }
    if (invalid_logged_in_window_++ < kInvalidLogPerS) {
      logger_->Warn("cot_event_refused", {{"uid", event.uid},
                                          {"stamp_ns", static_cast<double>(event.stamp_ns)},
                                          {"reason", s.message()}});
    }
    return;
  }
  const std::uint64_t resets = limiter_.resets();
  const bool allowed = limiter_.Allow(event.uid, event.stamp_ns);
  if (limiter_.resets() != resets) counters_.Increment("cot_rate_table_resets");
  if (!allowed) {
    counters_.Increment("cot_rate_limited");
    return;
  }
  counters_.Increment("cot_events");
  const std::string xml = WriteCotXml(event);
  for (auto& out : udp_) {
    if (Status s = out->Send(xml); s.ok()) {
      counters_.Increment("cot_events_sent_udp");
    } else {
      counters_.Increment("cot_send_errors_udp");
      logger_->Debug("udp_send_failed", {{"reason", s.message()}});
    }
  }
  const SteadyTime now = std::chrono::steady_clock::now();
  for (auto& out : tcp_) {
    if (out->Send(xml, now)) {
      counters_.Increment("cot_events_sent_tcp");
    } else {
      counters_.Increment("cot_tcp_dropped");
    }
  }
}

}  // namespace ldst::cot
