#pragma once
// Internal to the gateway: its DDS entities on one participant (what it reads, what it writes,
// the wait set of the DDS loop). Members are destroyed in reverse order: readers and writers
// before their topics, everything before the participant.

#include <cstdint>
#include <optional>
#include <vector>

#include "base/result.hpp"
#include "bus/bus.hpp"

namespace ldst::gateway {

template <typename T>
struct Inbound {
  std::optional<bus::Topic<T>> topic;
  std::optional<bus::Reader<T>> reader;
};

template <typename T>
struct Outbound {
  std::optional<bus::Topic<T>> topic;
  std::optional<bus::Writer<T>> writer;
};

/// The wait-set token of the stop guard; each reader's read condition has its own from 1 up.
inline constexpr dds_attach_t kStopToken = 0;

struct GatewayBus {
  std::optional<bus::Participant> participant;
  Inbound<ldst_TargetPosition> positions;  ///< a replay reader (bus::Reader::CreateReplay)
  Inbound<ldst_Observation> observations;
  Inbound<ldst_CalibrationParameters> calibrations;
  Inbound<ldst_CalibrationReply> replies;
  Inbound<ldst_ProcessStatus> status;
  Outbound<ldst_CalibrationRequest> requests;
  Outbound<ldst_ReferencePoint> references;
  std::optional<bus::GuardCondition> stop_guard;
  std::optional<bus::WaitSet> waitset;  ///< every reader's read condition and stop_guard
  std::vector<bus::ReadCondition> conditions;
};

/// Joins DDS domain `domain` and creates every entity of GatewayBus.
Status CreateGatewayBus(std::int64_t domain, GatewayBus* bus);

}  // namespace ldst::gateway
