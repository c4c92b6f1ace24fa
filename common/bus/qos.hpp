#pragma once
// The QoS profiles of lds-tracker, defined once, by name. Every topic of idl/ldst.idl names its
// profile (bus/topics.hpp); its topic, writers and readers are all created from that profile
// so that they always match. Rationale for each choice: qos.cpp, and the table below.
//
//   profile           reliability  durability       history (per instance)   other
//   kSensorData       RELIABLE     VOLATILE         KEEP_LAST 1000           -
//   kObservations     RELIABLE     TRANSIENT_LOCAL  writer, replay reader:   replay window
//   kTargetPositions  RELIABLE     (reader:         KEEP_LAST Depth() of     (bus/replay_window
//                                  VOLATILE unless  the site's window;       .hpp): durability
//                                  a replay reader) live reader: KEEP_LAST   service too; any
//                                                   LiveDepth()              number of instances
//   kCalibration      RELIABLE     TRANSIENT_LOCAL  KEEP_LAST 1              durability service
//                                                                            KEEP_LAST 1; writer
//                                                                            does not autodispose
//   kCatalog          RELIABLE     TRANSIENT_LOCAL  KEEP_LAST 1              writer does not
//                                                                            autodispose
//   kRequests         RELIABLE     VOLATILE         KEEP_LAST 8              -
//   kStatus           RELIABLE     TRANSIENT_LOCAL  KEEP_LAST 1              liveliness AUTOMATIC
//                                                                            lease 5 s, deadline 3
//                                                                            s
//
// Instances of kObservations and kTargetPositions are trackers (key tracker_id), so their
// replay window is per tracker. A VOLATILE reader matches a TRANSIENT_LOCAL writer and gets no
// history: only the readers that need the replay (the calibration service's Observation
// reader, the gateway's TargetPosition reader) are created as kReplayReader and pay for it.
//
// All RELIABLE profiles use max_blocking_time 100 ms. With KEEP_LAST, Cyclone never blocks a
// writer because of a slow reader (its write-history watermarks only throttle KEEP_ALL
// writers): a reader that falls behind by more than the depth loses the oldest samples, which
// it can see in its SAMPLE_LOST / sequence gaps, instead of stalling the publisher.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string_view>

#include <dds/dds.h>

#include "base/result.hpp"
#include "bus/replay_window.hpp"

namespace ldst::bus {

enum class QosProfile {
  kSensorData,       ///< raw 10 kHz PoseSample / RangeSample streams
  kObservations,     ///< fused Observation stream (calibration input)
  kTargetPositions,  ///< TargetPosition output
  kCalibration,      ///< CalibrationParameters: the current set per tracker, for late joiners
  kCatalog,          ///< ReferencePoint catalog: the current entry per reference_id
  kRequests,         ///< CalibrationRequest / CalibrationReply
  kStatus,           ///< ProcessStatus heartbeats
};

/// Which entity a QoS object is for: writer-only policies (writer data lifecycle) are only
/// added for kWriter, durability service only for kTopic and kWriter. kReplayReader is a reader
/// that receives the writers' replay window when it (re)joins (transient-local; only differs
/// from kReader for kObservations and kTargetPositions).
enum class QosTarget { kTopic, kWriter, kReader, kReplayReader };

/// The profile's name, exactly as spelled in code: "kSensorData", ...
std::string_view QosProfileName(QosProfile profile);
/// The profile for a name as returned by QosProfileName(); NotFound otherwise.
Result<QosProfile> QosProfileFromName(std::string_view name);

/// The numbers behind the profiles (also used by tests and documentation).
namespace qos_params {
inline constexpr int32_t kSensorDataDepth = 1000;  ///< 100 ms of a 10 kHz stream per tracker
/// History per tracker of a live (VOLATILE) Observation or TargetPosition reader at least: 100
/// ms at 10 kHz. The writers' and replay readers' depth is the site's ReplayWindow::Depth().
inline constexpr int32_t kLiveDepth = 1000;
/// The live reader's depth per tracker: the larger of kLiveDepth and the site's window depth,
/// the backlog a live reader may have before it loses the oldest samples (at the default
/// window, 6000: 0.6 s at 10 kHz per tracker, 60 s at 100 Hz).
inline int32_t LiveDepth(const ReplayWindow& replay) {
  return replay.Depth() > kLiveDepth ? replay.Depth() : kLiveDepth;
}
inline constexpr int32_t kRequestsDepth = 8;  ///< per request_id
inline constexpr std::chrono::milliseconds kMaxBlockingTime{100};
inline constexpr std::chrono::seconds kStatusPeriod{1};    ///< expected ProcessStatus period
inline constexpr std::chrono::seconds kStatusDeadline{3};  ///< 3 missed periods = deadline miss
inline constexpr std::chrono::seconds kStatusLease{5};     ///< liveliness lease duration
}  // namespace qos_params

struct QosDeleter {
  void operator()(dds_qos_t* qos) const { dds_delete_qos(qos); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

/// A new QoS object for `profile`, owned by the caller. `replay` sizes the history of
/// kObservations / kTargetPositions topics, writers and replay readers (ignored otherwise).
QosPtr MakeQos(QosProfile profile, QosTarget target = QosTarget::kTopic,
               const ReplayWindow& replay = ReplayWindow{});

}  // namespace ldst::bus
