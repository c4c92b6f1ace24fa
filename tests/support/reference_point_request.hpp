#pragma once
// The CreateReferencePoint request for a simulated reference point (WGS-84 lat/lon in degrees,
// ellipsoidal height in metres, 1-sigma in metres): shared by the gateway tests and grpc_bench.

#include "ldst/v1/ldst.pb.h"
#include "model/observation.hpp"

namespace ldst::gateway_test {

inline v1::CreateReferencePointRequest ReferencePointRequest(const ReferencePoint& r) {
  v1::CreateReferencePointRequest request;
  request.set_reference_point_id(r.reference_id);
  v1::ReferencePoint* point = request.mutable_reference_point();
  point->set_lat_deg(r.position.lat_deg);
  point->set_lon_deg(r.position.lon_deg);
  point->set_height_m(r.position.height_m);
  point->set_sigma_m(r.sigma_m);
  return request;
}

}  // namespace ldst::gateway_test
