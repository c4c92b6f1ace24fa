#include "gateway/web/json_api.hpp"

#include <chrono>

#include <google/protobuf/util/json_util.h>

#include "base/grpc_code_names.hpp"
#include "gateway/api_util.hpp"
#include "io/json.hpp"

namespace ldst::gateway {
namespace {

using Stub = v1::TrackerApi::Stub;
template <typename Req, typename Resp>
using StubMethod = grpc::Status (Stub::*)(grpc::ClientContext*, const Req&, Resp*);

/// The query parameters as the request's fields (strings: protobuf's JSON parser takes numbers
/// and timestamps as strings). Returns "" or the error, which names the parameter.
std::string QueryInto(const ApiRequest& r, google::protobuf::Message* message) {
  if (r.query.empty()) return "";
  io::JsonValue fields = io::JsonValue::Object{};
  for (const auto& [key, value] : r.query) {
    if (fields.Find(key) != nullptr) return "query parameter " + key + ": given twice";
    fields.Set(key, value);
  }
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status =
      google::protobuf::util::JsonStringToMessage(io::WriteJson(fields, 0), message, options);
  if (!status.ok()) return "query parameters: " + std::string(status.message());
  return "";
}

/// The reply of a call that reached the gRPC handler.
JsonReply Answer(const grpc::Status& status, const google::protobuf::Message& response) {
  JsonReply reply = status.ok() ? JsonReply{200, MessageJson(response), status}
                                : ErrorReply(status.error_code(), status.error_message());
  reply.from_rpc = true;
  return reply;
}

template <typename Req, typename Resp, StubMethod<Req, Resp> kMethod,
          void (*kFill)(const ApiRequest&, Req*)>
JsonReply Call(Stub* stub, const ApiRequest& r, std::chrono::milliseconds deadline) {
  Req request;
  if (std::string error = QueryInto(r, &request); !error.empty())
    return ErrorReply(grpc::StatusCode::INVALID_ARGUMENT, error);
  kFill(r, &request);  // the path wins over the query
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + deadline);
  if (!r.authorization.empty()) context.AddMetadata("authorization", r.authorization);
  Resp response;
  return Answer((stub->*kMethod)(&context, request, &response), response);
}

// Path captures -> request fields.
template <typename Req>
void Nothing(const ApiRequest&, Req*) {}
template <typename Req>
void Name(const ApiRequest& r, Req* q) {
  q->set_name(TrackerName(r.captures[0]));
}
template <typename Req>
void Parent(const ApiRequest& r, Req* q) {
  q->set_parent(TrackerName(r.captures[0]));
}
template <typename Req>
void CalibrationOf(const ApiRequest& r, Req* q) {
  q->set_name(CalibrationName(r.captures[0], r.captures[1]));
}
void ReferenceOf(const ApiRequest& r, v1::GetReferencePointRequest* q) {
  q->set_name(ReferencePointName(r.captures[0]));
}
void RunOf(const ApiRequest& r, v1::GetCalibrationRunRequest* q) {
  q->set_name(RunName(r.captures[0], r.captures[1]));
}
void PositionsOf(const ApiRequest& r, v1::QueryTargetPositionsRequest* q) {
  q->set_tracker(TrackerName(r.captures[0]));
}

/// POST .../calibrationRuns: the body is the CalibrationRun.
JsonReply CreateRun(Stub* stub, const ApiRequest& r, std::chrono::milliseconds deadline) {
  v1::CreateCalibrationRunRequest request;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto parsed = google::protobuf::util::JsonStringToMessage(
      r.body.empty() ? "{}" : r.body, request.mutable_calibration_run(), options);
  if (!parsed.ok())
    return ErrorReply(grpc::StatusCode::INVALID_ARGUMENT,
                      "calibration_run: " + std::string(parsed.message()));
  request.set_parent(TrackerName(r.captures[0]));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + deadline);
  if (!r.authorization.empty()) context.AddMetadata("authorization", r.authorization);
  v1::CalibrationRun response;
  return Answer(stub->CreateCalibrationRun(&context, request, &response), response);
}

// The resources the state-changing handlers' audit records name.
std::string ParentOf(const ApiRequest& r) { return TrackerName(r.captures[0]); }
std::string CalibrationNameOf(const ApiRequest& r) {
  return CalibrationName(r.captures[0], r.captures[1]);
}

constexpr const char* kId = "([^/:]+)";

}  // namespace

int HttpStatusOf(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return 200;
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::OUT_OF_RANGE:
      return 400;
    case grpc::StatusCode::UNAUTHENTICATED:
      return 401;
    case grpc::StatusCode::PERMISSION_DENIED:
      return 403;
    case grpc::StatusCode::NOT_FOUND:
      return 404;
    case grpc::StatusCode::ABORTED:
    case grpc::StatusCode::ALREADY_EXISTS:
      return 409;
    case grpc::StatusCode::FAILED_PRECONDITION:
      return 412;
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return 429;
    case grpc::StatusCode::UNAVAILABLE:
      return 503;
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return 504;
    default:
      return 500;
  }
}

JsonReply ErrorReply(grpc::StatusCode code, std::string_view message) {
  const std::string_view name = GrpcCodeName(static_cast<int>(code));
  io::JsonValue body = io::JsonValue::Object{};
  body.Set("code", name.empty() ? std::string("UNKNOWN") : std::string(name));
  body.Set("message", message);
  return {HttpStatusOf(code), io::WriteJson(body, 0), grpc::Status(code, std::string(message))};
}

std::string MessageJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string out;
  (void)google::protobuf::util::MessageToJsonString(message, &out, options);
  return out;
}

const std::vector<ApiRoute>& ApiRoutes() {
  static const std::string t = std::string("/api/v1/trackers/") + kId;
  static const std::string c = t + "/calibrations/" + kId;
  static const std::string r = t + "/calibrationRuns/" + kId;
  static const std::string p = std::string("/api/v1/referencePoints/") + kId;
  static const std::string runs = t + "/calibrationRuns";
  static const std::string cals = t + "/calibrations";
  static const std::string activate = c + ":activate";
  static const std::string positions = t + "/positions";
  static const std::string gaps = t + "/positionGaps";
  static const std::vector<ApiRoute> routes = {
      {"GET", "/api/v1/trackers", "ListTrackers",
       &Call<v1::ListTrackersRequest, v1::ListTrackersResponse, &Stub::ListTrackers,
             &Nothing<v1::ListTrackersRequest>>},
      {"GET", t.c_str(), "GetTracker",
       &Call<v1::GetTrackerRequest, v1::Tracker, &Stub::GetTracker, &Name<v1::GetTrackerRequest>>},
      {"GET", "/api/v1/referencePoints", "ListReferencePoints",
       &Call<v1::ListReferencePointsRequest, v1::ListReferencePointsResponse,
             &Stub::ListReferencePoints, &Nothing<v1::ListReferencePointsRequest>>},
      {"GET", p.c_str(), "GetReferencePoint",
       &Call<v1::GetReferencePointRequest, v1::ReferencePoint, &Stub::GetReferencePoint,
             &ReferenceOf>},
      {"GET", cals.c_str(), "ListCalibrations",
       &Call<v1::ListCalibrationsRequest, v1::ListCalibrationsResponse, &Stub::ListCalibrations,
             &Parent<v1::ListCalibrationsRequest>>},
      {"GET", c.c_str(), "GetCalibration",
       &Call<v1::GetCalibrationRequest, v1::Calibration, &Stub::GetCalibration,
             &CalibrationOf<v1::GetCalibrationRequest>>},
      {"POST", activate.c_str(), "ActivateCalibration",
       &Call<v1::ActivateCalibrationRequest, v1::Calibration, &Stub::ActivateCalibration,
             &CalibrationOf<v1::ActivateCalibrationRequest>>,
       &CalibrationNameOf},
      {"GET", runs.c_str(), "ListCalibrationRuns",
       &Call<v1::ListCalibrationRunsRequest, v1::ListCalibrationRunsResponse,
             &Stub::ListCalibrationRuns, &Parent<v1::ListCalibrationRunsRequest>>},
      {"POST", runs.c_str(), "CreateCalibrationRun", &CreateRun, &ParentOf},
      {"GET", r.c_str(), "GetCalibrationRun",
       &Call<v1::GetCalibrationRunRequest, v1::CalibrationRun, &Stub::GetCalibrationRun, &RunOf>},
      {"GET", positions.c_str(), "QueryTargetPositions",
       &Call<v1::QueryTargetPositionsRequest, v1::QueryTargetPositionsResponse,
             &Stub::QueryTargetPositions, &PositionsOf>},
      {"GET", gaps.c_str(), "ListPositionGaps",
       &Call<v1::ListPositionGapsRequest, v1::ListPositionGapsResponse, &Stub::ListPositionGaps,
             &Parent<v1::ListPositionGapsRequest>>},
  };
  return routes;
}

}  // namespace ldst::gateway
