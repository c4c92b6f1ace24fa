#include "probe.hpp"

#include <algorithm>
#include <map>

#include <fmt/format.h>

#include "bus/bus.hpp"
#include "messages/messages.hpp"
#include "service/config.hpp"

namespace ldst::probe {
namespace {

bool Matches(const ProbeOptions& o, const ldst_ProcessStatus& s) {
  return (o.process_id.empty() || o.process_id == s.process_id) &&
         (o.kind.empty() || o.kind == s.process_kind) &&
         (o.tracker.empty() || o.tracker == s.tracker_id);
}

bool Healthy(const ProcessSeen& p) { return p.alive && (p.state == 0 || p.state == 1); }

const char* StateName(int32_t state) {
  switch (state) {
    case 0:
      return "running";
    case 1:
      return "degraded";
    case 2:
      return "stopping";
    default:
      return "unknown";
  }
}

}  // namespace

Status ValidateProbeOptions(const ProbeOptions& options) {
  if (options.domain < 0 || options.domain > service::kMaxDomainId) {
    return InvalidArgument(
        fmt::format("--domain must be in [0, {}], got {}", service::kMaxDomainId, options.domain));
  }
  if (options.timeout.count() <= 0) return InvalidArgument("--timeout must be positive");
  return Status::Ok();
}

Result<std::vector<ProcessSeen>> Probe(const ProbeOptions& options) {
  if (Status s = ValidateProbeOptions(options); !s.ok()) return s;
  auto participant = bus::Participant::Create(static_cast<dds_domainid_t>(options.domain));
  if (!participant.ok()) return participant.status();
  auto topic = bus::Topic<ldst_ProcessStatus>::Create(*participant);
  if (!topic.ok()) return topic.status();
  auto reader = bus::Reader<ldst_ProcessStatus>::Create(*participant, *topic);
  if (!reader.ok()) return reader.status();
  auto condition = bus::ReadCondition::Create(*reader);
  if (!condition.ok()) return condition.status();
  auto waitset = bus::WaitSet::Create(*participant);
  if (!waitset.ok()) return waitset.status();
  if (Status s = waitset->Attach(*condition, 1); !s.ok()) return s;

  std::map<std::string, ProcessSeen> seen;  // by process_id: the last report of each
  const auto deadline = std::chrono::steady_clock::now() + options.timeout;
  for (;;) {
    auto taken = reader->TakeWithInfo();
    if (!taken.ok()) return taken.status();
    for (const auto& r : *taken) {
      const ldst_ProcessStatus& s = r.data;
      if (!Matches(options, s)) continue;
      ProcessSeen& p = seen[s.process_id];
      p.process_id = s.process_id;
      p.alive = r.info.instance_state == DDS_IST_ALIVE;
      if (!r.info.valid_data) continue;
      p.process_kind = s.process_kind;
      p.tracker_id = s.tracker_id;
      p.state = static_cast<int32_t>(s.state);
      p.stamp_ns = s.stamp_ns;
      p.source_ns = r.info.source_timestamp;
      p.received_ns = msg::NowNs();
    }
    const bool found = std::any_of(seen.begin(), seen.end(),
                                   [](const auto& entry) { return Healthy(entry.second); });
    const auto left = deadline - std::chrono::steady_clock::now();
    if ((found && !options.list) || left <= std::chrono::nanoseconds::zero()) {
      std::vector<ProcessSeen> out;
      for (auto& [id, p] : seen) out.push_back(std::move(p));
      if (!found) {
        return Status{StatusCode::kUnavailable,
                      fmt::format("no live matching ProcessStatus within {} ms ({} seen, none "
                                  "alive and running)",
                                  options.timeout.count(), out.size())};
      }
      return out;
    }
    (void)waitset->Wait(std::min<std::chrono::nanoseconds>(left, std::chrono::milliseconds(200)));
  }
}

void PrintProcesses(const std::vector<ProcessSeen>& seen, std::ostream& out) {
  for (const ProcessSeen& p : seen) {
    const double offset_ms = static_cast<double>(p.received_ns - p.source_ns) / 1e6;
    out << fmt::format("{} kind={} tracker={} state={} alive={} received_minus_source_ms={:.3f}\n",
                       p.process_id, p.process_kind, p.tracker_id.empty() ? "-" : p.tracker_id,
                       StateName(p.state), p.alive ? "yes" : "no", offset_ms);
  }
}

}  // namespace ldst::probe
