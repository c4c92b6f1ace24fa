#pragma once
// Store rows and the gateway's domain types -> ldst.v1 messages.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <google/protobuf/timestamp.pb.h>

#include "bus/topics.hpp"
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
/// A network run (row.kind kNetwork); its result comes from row.network_result_pb (store.hpp).
v1::NetworkCalibrationRun ToNetworkProto(const RunRow& row);

v1::TargetPosition ToProto(const PositionRecord& position);
/// The target as NetworkCalibrationRun.targets holds it.
v1::NetworkTarget ToProto(const ldst_NetworkTargetResult& target);

/// Sets sigma_east_m, sigma_north_m and sigma_up_m of `p` (a TargetPosition or NetworkTarget)
/// from the diagonal of its ENU covariance (m^2, row-major 3x3); a negative variance gives 0.
template <typename P>
void SetEnuSigmas(const double* cov_enu_m2_row_major, P* p) {
  const auto sigma = [&](int i) { return std::sqrt(std::max(0.0, cov_enu_m2_row_major[i * 4])); };
  p->set_sigma_east_m(sigma(0));
  p->set_sigma_north_m(sigma(1));
  p->set_sigma_up_m(sigma(2));
}
v1::PositionGap ToProto(const PositionGapRow& row);

}  // namespace ldst::gateway
