#pragma once
// TopicTraits for the types of idl/ldst.idl: default topic name, QoS profile, descriptor.

#include <string_view>

#include "bus/traits.hpp"
#include "ldst.h"

namespace ldst::bus {

#define LDST_BUS_TOPIC(Type, Name, Profile, HasHeap)                           \
  template <>                                                                  \
  struct TopicTraits<Type> {                                                   \
    static const dds_topic_descriptor_t* Descriptor() { return &Type##_desc; } \
    static constexpr std::string_view kName = Name;                            \
    static constexpr QosProfile kProfile = QosProfile::Profile;                \
    static constexpr bool kHasHeapMembers = HasHeap;                           \
  }

// Type                        topic name                    QoS profile        heap members
LDST_BUS_TOPIC(ldst_PoseSample, "ldst/PoseSample", kSensorData, false);
LDST_BUS_TOPIC(ldst_RangeSample, "ldst/RangeSample", kSensorData, false);
LDST_BUS_TOPIC(ldst_Observation, "ldst/Observation", kObservations, false);
LDST_BUS_TOPIC(ldst_TargetPosition, "ldst/TargetPosition", kTargetPositions, false);
LDST_BUS_TOPIC(ldst_CalibrationParameters, "ldst/CalibrationParameters", kCalibration, true);
LDST_BUS_TOPIC(ldst_ReferencePoint, "ldst/ReferencePoint", kCatalog, false);
LDST_BUS_TOPIC(ldst_CalibrationRequest, "ldst/CalibrationRequest", kRequests, true);
LDST_BUS_TOPIC(ldst_CalibrationReply, "ldst/CalibrationReply", kRequests, true);
LDST_BUS_TOPIC(ldst_ProcessStatus, "ldst/ProcessStatus", kStatus, true);

#undef LDST_BUS_TOPIC

// The topics a tracker's ingest writes in its own partition (bus/tracker_partition.hpp).
template <>
inline constexpr bool kPerTrackerTopic<ldst_PoseSample> = true;
template <>
inline constexpr bool kPerTrackerTopic<ldst_RangeSample> = true;
template <>
inline constexpr bool kPerTrackerTopic<ldst_Observation> = true;

}  // namespace ldst::bus
