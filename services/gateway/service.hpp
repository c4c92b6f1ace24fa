#pragma once
// Internal to the gateway: the ldst.v1.TrackerApi handlers on the gRPC callback API, one file
// per resource (tracker_handlers.cpp, reference_point_handlers.cpp, run_handlers.cpp,
// network_runs.cpp, calibration_handlers.cpp, audit_service.cpp). Every unary handler is a body
// run by CallGate::Unary (call.hpp), which checks access and writes the audit record of a
// state-changing call. Unary methods finish at once (their store work is short) except
// ActivateCalibration, which the activations finish when the calibration service has answered.

#include <cstddef>

#include "gateway/activations.hpp"
#include "gateway/call.hpp"
#include "gateway/reference_catalog.hpp"
#include "gateway/run_coordinator.hpp"
#include "gateway/store.hpp"
#include "gateway/streams.hpp"
#include "gateway/tracker_directory.hpp"
#include "ldst/v1/ldst.grpc.pb.h"
#include "service/counters.hpp"
#include "service/log.hpp"

namespace ldst::gateway {

/// The parts the handlers use (each handler reads only its own).
struct ApiParts {
  const CallGate* gate;
  Store* store;
  const TrackerDirectory* trackers;
  RunCoordinator* runs;
  Activations* activations;
  ReferenceCatalog* catalog;
  PositionHub* hub;
  service::Counters* counters;
  service::Logger* logger;
  std::size_t stream_queue_depth;  ///< positions queued per StreamTargetPositions call
};

class TrackerApiService final : public v1::TrackerApi::CallbackService {
 public:
  explicit TrackerApiService(const ApiParts& parts) : parts_(parts) {}

  grpc::ServerUnaryReactor* ListTrackers(grpc::CallbackServerContext* context,
                                         const v1::ListTrackersRequest* request,
                                         v1::ListTrackersResponse* response) override;
  grpc::ServerUnaryReactor* GetTracker(grpc::CallbackServerContext* context,
                                       const v1::GetTrackerRequest* request,
                                       v1::Tracker* response) override;
  grpc::ServerUnaryReactor* CreateReferencePoint(grpc::CallbackServerContext* context,
                                                 const v1::CreateReferencePointRequest* request,
                                                 v1::ReferencePoint* response) override;
  grpc::ServerUnaryReactor* GetReferencePoint(grpc::CallbackServerContext* context,
                                              const v1::GetReferencePointRequest* request,
                                              v1::ReferencePoint* response) override;
  grpc::ServerUnaryReactor* ListReferencePoints(grpc::CallbackServerContext* context,
                                                const v1::ListReferencePointsRequest* request,
                                                v1::ListReferencePointsResponse* response) override;
  grpc::ServerUnaryReactor* DeleteReferencePoint(
      grpc::CallbackServerContext* context, const v1::DeleteReferencePointRequest* request,
      v1::DeleteReferencePointResponse* response) override;
  grpc::ServerUnaryReactor* CreateCalibrationRun(grpc::CallbackServerContext* context,
                                                 const v1::CreateCalibrationRunRequest* request,
                                                 v1::CalibrationRun* response) override;
  grpc::ServerUnaryReactor* GetCalibrationRun(grpc::CallbackServerContext* context,
                                              const v1::GetCalibrationRunRequest* request,
                                              v1::CalibrationRun* response) override;
  grpc::ServerUnaryReactor* ListCalibrationRuns(grpc::CallbackServerContext* context,
                                                const v1::ListCalibrationRunsRequest* request,
                                                v1::ListCalibrationRunsResponse* response) override;
  grpc::ServerWriteReactor<v1::CalibrationRun>* WatchCalibrationRun(
      grpc::CallbackServerContext* context, const v1::WatchCalibrationRunRequest* request) override;
  /// network_runs.cpp.
  grpc::ServerUnaryReactor* CreateNetworkCalibrationRun(
      grpc::CallbackServerContext* context, const v1::CreateNetworkCalibrationRunRequest* request,
      v1::NetworkCalibrationRun* response) override;
  grpc::ServerUnaryReactor* GetNetworkCalibrationRun(
      grpc::CallbackServerContext* context, const v1::GetNetworkCalibrationRunRequest* request,
      v1::NetworkCalibrationRun* response) override;
  grpc::ServerUnaryReactor* ListNetworkCalibrationRuns(
      grpc::CallbackServerContext* context, const v1::ListNetworkCalibrationRunsRequest* request,
      v1::ListNetworkCalibrationRunsResponse* response) override;
  grpc::ServerUnaryReactor* GetCalibration(grpc::CallbackServerContext* context,
                                           const v1::GetCalibrationRequest* request,
                                           v1::Calibration* response) override;
  grpc::ServerUnaryReactor* ListCalibrations(grpc::CallbackServerContext* context,
                                             const v1::ListCalibrationsRequest* request,
                                             v1::ListCalibrationsResponse* response) override;
  grpc::ServerUnaryReactor* ActivateCalibration(grpc::CallbackServerContext* context,
                                                const v1::ActivateCalibrationRequest* request,
                                                v1::Calibration* response) override;
  grpc::ServerUnaryReactor* QueryTargetPositions(
      grpc::CallbackServerContext* context, const v1::QueryTargetPositionsRequest* request,
      v1::QueryTargetPositionsResponse* response) override;
  grpc::ServerWriteReactor<v1::TargetPosition>* StreamTargetPositions(
      grpc::CallbackServerContext* context,
      const v1::StreamTargetPositionsRequest* request) override;
  grpc::ServerUnaryReactor* ListPositionGaps(grpc::CallbackServerContext* context,
                                             const v1::ListPositionGapsRequest* request,
                                             v1::ListPositionGapsResponse* response) override;
  /// audit_service.cpp.
  grpc::ServerUnaryReactor* ListAuditRecords(grpc::CallbackServerContext* context,
                                             const v1::ListAuditRecordsRequest* request,
                                             v1::ListAuditRecordsResponse* response) override;

 private:
  const ApiParts parts_;
};

}  // namespace ldst::gateway
