#pragma once
// The web view's JSON read API and its two state-changing calls: each route is one
// ldst.v1.TrackerApi method, called through the gateway's own gRPC server on an in-process
// channel, so the JSON answers are the gRPC handlers' answers (same checks, same errors, same
// numbers) in protobuf's JSON mapping with the proto field names (int64 as strings).
//
//   GET  /api/v1/trackers                                      ListTrackers
//   GET  /api/v1/trackers/{t}                                  GetTracker
//   GET  /api/v1/referencePoints                               ListReferencePoints
//   GET  /api/v1/referencePoints/{r}                           GetReferencePoint
//   GET  /api/v1/trackers/{t}/calibrations                     ListCalibrations
//   GET  /api/v1/trackers/{t}/calibrations/{c}                 GetCalibration
//   POST /api/v1/trackers/{t}/calibrations/{c}:activate        ActivateCalibration
//   GET  /api/v1/trackers/{t|-}/calibrationRuns                ListCalibrationRuns
//   POST /api/v1/trackers/{t}/calibrationRuns                  CreateCalibrationRun (body: a
//                                                              CalibrationRun in JSON)
//   GET  /api/v1/trackers/{t}/calibrationRuns/{r}              GetCalibrationRun
//   GET  /api/v1/trackers/{t}/positions                        QueryTargetPositions
//   GET  /api/v1/trackers/{t|-}/positionGaps                   ListPositionGaps
// Query parameters are the request's other fields by proto name (page_size, page_token,
// target_id, start_time and end_time as RFC 3339); an unknown one is a 400 naming it.
// Errors: {"code": "INVALID_ARGUMENT", "message": ...} with the HTTP status of the gRPC code.

#include <chrono>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "ldst/v1/ldst.grpc.pb.h"

namespace ldst::gateway {

/// An HTTP answer: status and JSON body.
struct JsonReply {
  JsonReply() = default;
  JsonReply(int http, std::string json, grpc::Status answer = grpc::Status::OK)
      : http_status(http), body(std::move(json)), status(std::move(answer)) {}

  int http_status = 200;
  std::string body;
  /// The gRPC answer it stands for: the rpc's, or the one the web view gave itself.
  grpc::Status status;
  bool from_rpc = false;  ///< the gRPC handler answered (and audited) it
};

/// The HTTP status of a gRPC status code (INVALID_ARGUMENT 400, UNAUTHENTICATED 401,
/// PERMISSION_DENIED 403, NOT_FOUND 404, ABORTED/ALREADY_EXISTS 409, FAILED_PRECONDITION 412,
/// UNAVAILABLE 503, DEADLINE_EXCEEDED 504, others 500).
int HttpStatusOf(grpc::StatusCode code);
JsonReply ErrorReply(grpc::StatusCode code, std::string_view message);

/// A request as the router hands it over.
struct ApiRequest {
  std::vector<std::string> captures;                       ///< the route's path captures
  std::vector<std::pair<std::string, std::string>> query;  ///< query parameters, in order
  std::string body;                                        ///< POST body (JSON)
  std::string authorization;                               ///< forwarded as gRPC metadata
};

struct ApiRoute {
  const char* http_method;  ///< "GET" or "POST"
  const char* pattern;      ///< std::regex over the path; groups are the captures
  const char* rpc;          ///< the ldst.v1.TrackerApi method (access checks use it)
  JsonReply (*call)(v1::TrackerApi::Stub* stub, const ApiRequest& request,
                    std::chrono::milliseconds deadline);
  /// A state-changing route: the resource its gRPC handler's audit record names (for the
  /// record the web view writes when it answers the request itself); nullptr for reads.
  std::string (*resource)(const ApiRequest& request) = nullptr;
};

/// Every route above.
const std::vector<ApiRoute>& ApiRoutes();

/// protobuf JSON of a message as the API writes it (proto names, defaults printed).
std::string MessageJson(const google::protobuf::Message& message);

}  // namespace ldst::gateway
