#pragma once
// Request checking for the ldst.v1 API: resource names, ids, page sizes, opaque page tokens,
// parameter lists, and the mapping of ldst::StatusCode onto gRPC status codes.
//
// Every error is an INVALID_ARGUMENT whose message starts with the field's name
// ("calibration_run.collect.count: must be >= 2, got 1").

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <grpcpp/support/status.h>

#include "base/result.hpp"
#include "model/parameters.hpp"

namespace ldst::gateway {

inline constexpr int kDefaultPageSize = 100;
inline constexpr int kMaxPageSize = 1000;
inline constexpr std::size_t kMaxIdBytes = 63;  ///< DDS Id bound (idl/ldst.idl)

/// The gRPC status for an ldst Status (kInvalidArgument -> INVALID_ARGUMENT, kNotFound ->
/// NOT_FOUND, kFailedPrecondition -> FAILED_PRECONDITION, kUnavailable -> UNAVAILABLE,
/// kAborted -> ABORTED, kIoError/kInternal -> INTERNAL, kUnauthenticated -> UNAUTHENTICATED,
/// kPermissionDenied -> PERMISSION_DENIED).
grpc::Status ToGrpc(const Status& status);
/// The google.rpc.Code number of an ldst::StatusCode value as carried by CalibrationReply.
int GrpcCodeOf(int ldst_status_code);

/// Checks a DDS id used in a resource name: 1..63 bytes, no '/', no control characters.
Status CheckId(std::string_view field, std::string_view id);
/// Checks a reference point id: [A-Za-z0-9_.-]{1,63}.
Status CheckReferencePointId(std::string_view field, std::string_view id);

/// "trackers/{tracker}" -> tracker. `allow_all` accepts "trackers/-" and returns "".
Result<std::string> ParseTrackerName(std::string_view field, std::string_view name,
                                     bool allow_all = false);
struct ChildName {
  std::string tracker;
  std::string child;
};
/// "trackers/{tracker}/{collection}/{child}".
Result<ChildName> ParseTrackerChild(std::string_view field, std::string_view name,
                                    std::string_view collection);
/// "referencePoints/{id}" -> id.
Result<std::string> ParseReferencePointName(std::string_view field, std::string_view name);

std::string TrackerName(std::string_view tracker);
std::string CalibrationName(std::string_view tracker, std::string_view calibration_id);
std::string RunName(std::string_view tracker, std::string_view run_id);
/// "networkCalibrationRuns/{run}".
std::string NetworkRunName(std::string_view run_id);
/// "networkCalibrationRuns/{run}" -> run (an id as CheckId checks it).
Result<std::string> ParseNetworkRunName(std::string_view field, std::string_view name);
std::string ReferencePointName(std::string_view id);

/// page_size: < 0 is an error; 0 = kDefaultPageSize; capped at kMaxPageSize.
Result<int> PageSize(std::int32_t page_size);

/// Opaque page tokens: base64url text of the list kind, a digest of the request's filters, a
/// digest of the keys and the keyset of the last item returned. A token from another list or
/// other filters, one that does not decode, or one changed, cut or lengthened (the keys digest
/// fails) is INVALID_ARGUMENT naming page_token. The digests catch mistakes and tampering by
/// accident, not an attacker (FNV-1a, no secret).
std::string EncodePageToken(std::string_view kind, std::string_view filter,
                            const std::vector<std::string>& keys);
/// An empty token gives an empty key list.
Result<std::vector<std::string>> DecodePageToken(std::string_view token, std::string_view kind,
                                                 std::string_view filter, std::size_t key_count);
/// Parses a decimal int64 from a decoded token key (INVALID_ARGUMENT page_token otherwise).
Result<std::int64_t> TokenInt(const std::string& key);

/// A run's parameter changes as `ldst calibrate --params` takes them: each element is a name,
/// "+name" or "-name", and elements may themselves be comma-separated lists. Returns the flat
/// list (to be sent to the calibration service) once it resolves against `model`'s default set
/// (model/param_set.hpp, which also words the errors: they name `field` and the bad item).
Result<std::vector<std::string>> ParseParamList(std::string_view field,
                                                const std::vector<std::string>& elements,
                                                AttitudeModel model);

/// A random id of 16 hex digits with a prefix ("run-1f2e...").
std::string RandomId(std::string_view prefix);

}  // namespace ldst::gateway
