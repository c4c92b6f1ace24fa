#pragma once
// Store rows and the gateway's domain types -> ldst.v1 messages.

#include <cstdint>

#include <google/protobuf/timestamp.pb.h>

#include "gateway/store.hpp"
#include "io/json.hpp"
#include "ldst/v1/ldst.pb.h"

namespace ldst::gateway {

google::protobuf::Timestamp TimestampOf(std::int64_t ns);
std::int64_t NsOf(const google::protobuf::Timestamp& t);
/// Seconds/nanos within the range of google.protobuf.Timestamp (0001..9999) and nanos in
/// [0, 1e9), and the value representable in int64 ns (1677..2262).
bool ValidTimestamp(const google::protobuf::Timestamp& t);

v1::ReferencePoint ToProto(const ReferencePointRow& row);

v1::AttitudeModel ModelToProto(AttitudeModel model);
/// ATTITUDE_MODEL_UNSPECIFIED -> tilt; unknown enum values -> nullopt.
std::optional<AttitudeModel> ModelFromProto(int model);

/// Fills an ObservabilityReport from a report JSON: either the whole calibration document of
/// report/calibration_json.hpp (its "report" member is used) or the report object itself.
/// Members that are missing stay at their defaults; `text` is composed when the JSON has none.
v1::ObservabilityReport ObservabilityFromJson(const io::JsonValue& json);
v1::ObservabilityReport ObservabilityFromJsonText(const std::string& text);

/// `active`: whether this row is the tracker's current calibration.
v1::Calibration ToProto(const CalibrationRow& row, bool active);

v1::CalibrationRun ToProto(const RunRow& row);
/// A network run (row.trackers set); its result comes from row.result_json (store.hpp).
v1::NetworkCalibrationRun ToNetworkProto(const RunRow& row);

v1::TargetPosition ToProto(const PositionRecord& position);
v1::PositionGap ToProto(const PositionGapRow& row);

}  // namespace ldst::gateway
