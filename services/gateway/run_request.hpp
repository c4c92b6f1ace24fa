#pragma once
// The request members CreateCalibrationRun and CreateNetworkCalibrationRun share (model,
// params, window or collect), checked into a RunRow. Errors are INVALID_ARGUMENT naming the
// field under `prefix` ("calibration_run.collect.count: must be >= 2, got 1").

#include <cstdint>
#include <string>
#include <string_view>

#include <google/protobuf/repeated_ptr_field.h>
#include <grpcpp/support/status.h>

#include "gateway/store.hpp"
#include "ldst/v1/ldst.pb.h"

namespace ldst::gateway {

/// model (an AttitudeModel value) and params (ParseParamList) into row->model, row->params.
grpc::Status ReadRunModel(std::string_view prefix, int model,
                          const google::protobuf::RepeatedPtrField<std::string>& params,
                          RunRow* row);

/// Exactly one of window / collect (nullptr = not set) into the row's window or collect
/// fields: a window's unset end is `now_ns`; collect.count >= min_count, its unset timeout
/// 60 s, at most 24 h.
grpc::Status ReadRunSightings(std::string_view prefix, const v1::TimeWindow* window,
                              const v1::CollectSightings* collect, std::uint32_t min_count,
                              std::int64_t now_ns, RunRow* row);

}  // namespace ldst::gateway
