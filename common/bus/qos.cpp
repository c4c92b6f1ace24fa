#include "bus/qos.hpp"

#include <array>
#include <string>
#include <utility>

namespace ldst::bus {
namespace {

constexpr std::array<std::pair<QosProfile, std::string_view>, 7> kNames{{
    {QosProfile::kSensorData, "kSensorData"},
    {QosProfile::kObservations, "kObservations"},
    {QosProfile::kTargetPositions, "kTargetPositions"},
    {QosProfile::kCalibration, "kCalibration"},
    {QosProfile::kCatalog, "kCatalog"},
    {QosProfile::kRequests, "kRequests"},
    {QosProfile::kStatus, "kStatus"},
}};

dds_duration_t Ns(std::chrono::nanoseconds d) { return static_cast<dds_duration_t>(d.count()); }

void Reliable(dds_qos_t* qos) {
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, Ns(qos_params::kMaxBlockingTime));
}

// The replay window of kObservations / kTargetPositions. Cyclone keeps a transient-local
// writer's samples for late joiners up to the durability service's history depth (KEEP_LAST 1
// by default), not the writer's own history: the window needs both. Depth() per tracker bounds
// the window per instance; the number of instances is not limited in DDS, so no tracker is ever
// refused and no tracker's sample can stall a reliable writer that carries others: a Cyclone
// reader refuses (and makes a reliable writer retry, holding back every later sample) a sample
// of an instance beyond its max_instances or beyond its max_samples, while a KEEP_LAST reader
// never refuses a sample for max_samples_per_instance = depth (it drops the instance's oldest).
// The writers' resource limits are not enforced by Cyclone 0.10 (a write of an instance beyond
// them returns OK, neither blocks nor fails: checked with 0.10.2), so they are left unlimited
// too rather than pretend a bound. The memory bound is ReplayWindow's: Depth() shrinks with the
// site's max_trackers, and services count trackers beyond it (service::ReplayTrackers). A live
// reader is VOLATILE (it gets no history when it joins) and keeps LiveDepth(replay) per tracker:
// a Cyclone KEEP_LAST reader drops an instance's oldest unread sample once `depth` are waiting,
// so the depth is the backlog a reader may have before it loses; it allocates per sample
// received, never the depth ahead, so a reader that keeps up pays nothing for it (bus_bench: a
// positioning process descheduled for > 100 ms by other load lost observations at 1000 per
// tracker).
void Windowed(dds_qos_t* qos, QosTarget target, const ReplayWindow& replay) {
  Reliable(qos);
  if (target == QosTarget::kReader) {
    dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, qos_params::LiveDepth(replay));
    // Explicit, or the topic's limits (the window's) would be merged in.
    dds_qset_resource_limits(qos, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
    return;
  }
  const int32_t depth = replay.Depth();
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_resource_limits(qos, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, depth);
  if (target == QosTarget::kReplayReader) return;
  dds_qset_durability_service(qos, 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, depth);
}

}  // namespace

std::string_view QosProfileName(QosProfile profile) {
  for (const auto& [p, name] : kNames) {
    if (p == profile) return name;
  }
  return "unknown";
}

Result<QosProfile> QosProfileFromName(std::string_view name) {
  for (const auto& [p, n] : kNames) {
    if (n == name) return p;
  }
  return NotFound("no QoS profile named '" + std::string(name) + "'");
}

QosPtr MakeQos(QosProfile profile, QosTarget target, const ReplayWindow& replay) {
  QosPtr qos(dds_create_qos());
  dds_qos_t* q = qos.get();
  const bool writer = target == QosTarget::kWriter;
  const bool topic_or_writer = target == QosTarget::kTopic || target == QosTarget::kWriter;
  switch (profile) {
    case QosProfile::kSensorData:
      // 10 kHz raw streams, one process on the same host consuming them. RELIABLE + KEEP_LAST
      // rather than BEST_EFFORT: on loopback the only loss is a reader socket overflow during a
      // burst, and recovering it costs one NACK/retransmit; every RangeSample is a sighting.
      // KEEP_LAST (not KEEP_ALL) so that a stalled positioning process can never block
      // sensor-ingest: it loses the oldest samples beyond 100 ms instead (stale pose/range data
      // is useless for interpolation anyway).
      Reliable(q);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, qos_params::kSensorDataDepth);
      break;
    case QosProfile::kObservations:
      // The calibration input: no loss wanted, but positioning must not be throttled by a busy
      // estimator either. The ingest writer keeps the site's replay window per tracker; the
      // calibration service's reader is the replay reader, so a restarted calibration service
      // collects the reference sightings of its outage. Positioning and the gateway read it
      // live (VOLATILE): they do not want the past replayed.
      Windowed(q, target, replay);
      break;
    case QosProfile::kTargetPositions:
      // Output for the gateway; instances are trackers. The positioning writer keeps the
      // site's replay window per tracker; the gateway's reader is the replay reader with the
      // same depth (so the replay burst is not overwritten before the gateway takes it), it
      // stores each position once (idempotent) and records a gap past the window. Other
      // readers (bench, monitors) are live.
      Windowed(q, target, replay);
      break;
    case QosProfile::kCalibration:
      // The current parameter set per tracker, delivered to processes started later (the
      // writer keeps it: TRANSIENT_LOCAL). The durability-service policy only matters for
      // TRANSIENT/PERSISTENT with a durability service; set for completeness/compatibility.
      // No autodispose: the last calibration stays valid when the calibration process stops.
      Reliable(q);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      if (topic_or_writer) {
        dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 1, DDS_LENGTH_UNLIMITED,
                                    DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
      }
      if (writer) dds_qset_writer_data_lifecycle(q, false);
      break;
    case QosProfile::kCatalog:
      // Reference-point catalog: state, not a stream; late joiners get every live entry.
      Reliable(q);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      if (writer) dds_qset_writer_data_lifecycle(q, false);
      break;
    case QosProfile::kRequests:
      // Commands: reliable, but VOLATILE so a restarted calibration process does not replay
      // old requests. A requester waits for a matched reader before writing (Writer::
      // WaitForReaders). Each request is its own instance (key request_id).
      Reliable(q);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, qos_params::kRequestsDepth);
      break;
    case QosProfile::kStatus:
      // Heartbeats about every kStatusPeriod. TRANSIENT_LOCAL keep-last 1 so a monitor started
      // later sees every process at once; AUTOMATIC liveliness with a lease detects a dead
      // process (instance goes NOT_ALIVE_NO_WRITERS), the deadline a hung one.
      Reliable(q);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, Ns(qos_params::kStatusLease));
      dds_qset_deadline(q, Ns(qos_params::kStatusDeadline));
      break;
  }
  return qos;
}

}  // namespace ldst::bus
