#pragma once
// The names of the gRPC status codes (google.rpc.Code, as grpc::StatusCode numbers them): the one
// table the web view's JSON errors (services/gateway/web/json_api.cpp) and ldstctl's messages
// (services/ldstctl/exit_codes.cpp) print. No gRPC dependency: codes are plain ints here.

#include <array>
#include <string_view>

namespace ldst {

/// "INVALID_ARGUMENT" for 3, ...; "" for a number that is no gRPC code.
inline std::string_view GrpcCodeName(int code) {
  static constexpr std::array<std::string_view, 17> kNames = {"OK",
                                                              "CANCELLED",
                                                              "UNKNOWN",
                                                              "INVALID_ARGUMENT",
                                                              "DEADLINE_EXCEEDED",
                                                              "NOT_FOUND",
                                                              "ALREADY_EXISTS",
                                                              "PERMISSION_DENIED",
                                                              "RESOURCE_EXHAUSTED",
                                                              "FAILED_PRECONDITION",
                                                              "ABORTED",
                                                              "OUT_OF_RANGE",
                                                              "UNIMPLEMENTED",
                                                              "INTERNAL",
                                                              "UNAVAILABLE",
                                                              "DATA_LOSS",
                                                              "UNAUTHENTICATED"};
  if (code < 0 || code >= static_cast<int>(kNames.size())) return {};
  return kNames[static_cast<std::size_t>(code)];
}

}  // namespace ldst
