#include "messages/messages.hpp"

#include <chrono>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "bus/strings.hpp"
#include "geodesy/geodesy.hpp"
#include "messages/row_major.hpp"

namespace ldst::msg {

using bus::CopyToFixed;
using bus::FromFixed;

// CalibrationParameters.values[] and covariance are indexed by the IDL's CAL_* constants and
// filled here by ldst::Param: the two orders must be one.
static_assert(ldst_CAL_PSI_E == Index(Param::kPsiE));
static_assert(ldst_CAL_PSI_N == Index(Param::kPsiN));
static_assert(ldst_CAL_PSI_U == Index(Param::kPsiU));
static_assert(ldst_CAL_DELTA_HEADING == Index(Param::kDeltaHeading));
static_assert(ldst_CAL_DELTA_PITCH == Index(Param::kDeltaPitch));
static_assert(ldst_CAL_DELTA_ROLL == Index(Param::kDeltaRoll));
static_assert(ldst_CAL_ALPHA == Index(Param::kAlpha));
static_assert(ldst_CAL_BETA == Index(Param::kBeta));
static_assert(ldst_CAL_GAMMA == Index(Param::kGamma));
static_assert(ldst_CAL_LEVER_X == Index(Param::kLeverX));
static_assert(ldst_CAL_LEVER_Y == Index(Param::kLeverY));
static_assert(ldst_CAL_LEVER_Z == Index(Param::kLeverZ));
static_assert(ldst_CAL_RANGE_BIAS == Index(Param::kRangeBias));
static_assert(ldst_CAL_RANGE_SCALE == Index(Param::kRangeScale));
static_assert(ldst_CAL_PARAMETER_COUNT == kParamCount);
static_assert(sizeof(ldst_CalibrationParameters::values) == kParamCount * sizeof(double));
static_assert(sizeof(ldst_CalibrationParameters::covariance) ==
              kParamCount * kParamCount * sizeof(double));

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Observation ObservationFromIdl(const ldst_Observation& idl) {
  Observation o;
  o.stamp_s = static_cast<double>(idl.stamp_ns) * 1e-9;
  o.tracker_id = FromFixed(idl.tracker_id);
  o.observer = {idl.lat_deg, idl.lon_deg, idl.height_m};
  o.attitude = {idl.heading_rad, idl.pitch_rad, idl.roll_rad};
  o.range_m = idl.range_m;
  if (std::string ref = FromFixed(idl.reference_id); !ref.empty()) o.reference_id = std::move(ref);
  if (std::string target = FromFixed(idl.target_id); !target.empty())
    o.target_id = std::move(target);
  // With an empty target_id: an untagged common-target sighting (to be associated, issue 24).
  o.common_target = (idl.flags & ldst_OBS_COMMON_TARGET) != 0 && !o.reference_id.has_value();
  o.sigma = {idl.sigma_position_m, idl.sigma_heading_rad, idl.sigma_pitch_rad, idl.sigma_roll_rad,
             idl.sigma_range_m};
  return o;
}

Status ValidateIncomingObservation(const ldst_Observation& idl, Observation* parsed) {
  if (bus::ViewFixed(idl.tracker_id).empty())
    return InvalidArgument("tracker_id: must not be empty");
  if (idl.stamp_ns <= 0) {
    return InvalidArgument(
        fmt::format("stamp_ns = {}: must be > 0 (UTC ns since the Unix epoch)", idl.stamp_ns));
  }
  *parsed = ObservationFromIdl(idl);
  if (Status valid = ValidateObservation(*parsed); !valid.ok()) return valid;
  // Domains a reading from the bus must be in (the core accepts any finite longitude and angle).
  auto bad = [](const char* field, double value, const char* rule) {
    return InvalidArgument(fmt::format("{} = {}: {}", field, value, rule));
  };
  if (std::abs(idl.lon_deg) > 180.0) return bad("lon_deg", idl.lon_deg, "must be in [-180, 180]");
  if (std::abs(idl.heading_rad) > 2.0 * geo::kPi)
    return bad("heading_rad", idl.heading_rad, "must be in [-2 pi, 2 pi]");
  if (std::abs(idl.roll_rad) > geo::kPi)
    return bad("roll_rad", idl.roll_rad, "must be in [-pi, pi]");
  return Status::Ok();
}

Status ObservationToIdl(const Observation& o, std::uint64_t sequence, ldst_Observation* idl,
                        std::int64_t stamp_ns) {
  *idl = {};
  if (Status s = CopyToFixed(idl->tracker_id, o.tracker_id, "tracker_id"); !s.ok()) return s;
  if (Status s = CopyToFixed(idl->reference_id, o.reference_id.value_or(""), "reference_id");
      !s.ok())
    return s;
  if (Status s = CopyToFixed(idl->target_id, o.target_id.value_or(""), "target_id"); !s.ok())
    return s;
  idl->stamp_ns =
      stamp_ns >= 0 ? stamp_ns : static_cast<std::int64_t>(std::llround(o.stamp_s * 1e9));
  idl->lat_deg = o.observer.lat_deg;
  idl->lon_deg = o.observer.lon_deg;
  idl->height_m = o.observer.height_m;
  idl->heading_rad = o.attitude.heading_rad;
  idl->pitch_rad = o.attitude.pitch_rad;
  idl->roll_rad = o.attitude.roll_rad;
  idl->range_m = o.range_m;
  idl->sigma_position_m = o.sigma.position_m;
  idl->sigma_heading_rad = o.sigma.heading_rad;
  idl->sigma_pitch_rad = o.sigma.pitch_rad;
  idl->sigma_roll_rad = o.sigma.roll_rad;
  idl->sigma_range_m = o.sigma.range_m;
  idl->sequence = sequence;
  if (o.common_target && !o.reference_id) idl->flags |= ldst_OBS_COMMON_TARGET;
  return Status::Ok();
}

ReferencePoint ReferencePointFromIdl(const ldst_ReferencePoint& idl) {
  return {FromFixed(idl.reference_id), {idl.lat_deg, idl.lon_deg, idl.height_m}, idl.sigma_m};
}

Status ReferencePointToIdl(const ReferencePoint& point, bool deleted, ldst_ReferencePoint* idl) {
  *idl = {};
  if (Status s = CopyToFixed(idl->reference_id, point.reference_id, "reference_id"); !s.ok())
    return s;
  idl->lat_deg = point.position.lat_deg;
  idl->lon_deg = point.position.lon_deg;
  idl->height_m = point.position.height_m;
  idl->sigma_m = point.sigma_m;
  idl->deleted = deleted;
  return Status::Ok();
}

// The IDL's AttitudeModel is the core's by value.
static_assert(static_cast<int>(AttitudeModel::kPaper) == ldst_ATTITUDE_MODEL_PAPER);
static_assert(static_cast<int>(AttitudeModel::kTilt) == ldst_ATTITUDE_MODEL_TILT);
static_assert(static_cast<int>(AttitudeModel::kEuler) == ldst_ATTITUDE_MODEL_EULER);

ldst_AttitudeModel ModelToIdl(AttitudeModel model) {
  return static_cast<ldst_AttitudeModel>(model);
}

Result<AttitudeModel> ModelFromIdl(ldst_AttitudeModel model, std::string_view field) {
  switch (model) {
    case ldst_ATTITUDE_MODEL_PAPER:
    case ldst_ATTITUDE_MODEL_TILT:
    case ldst_ATTITUDE_MODEL_EULER:
      return static_cast<AttitudeModel>(model);
  }
  return InvalidArgument(std::string(field) + ": unknown AttitudeModel value " +
                         std::to_string(static_cast<int>(model)) + " (0 paper, 1 tilt, 2 euler)");
}

PublishedCalibration CalibrationFromIdl(const ldst_CalibrationParameters& idl) {
  PublishedCalibration p;
  p.calibration.tracker_id = FromFixed(idl.tracker_id);
  p.calibration.calibration_id = FromFixed(idl.calibration_id);
  p.calibration.model = AttitudeModelFromName(FromFixed(idl.model)).value_or(AttitudeModel::kTilt);
  for (int i = 0; i < kParamCount; ++i) p.calibration.values(i) = idl.values[i];
  FromRowMajor(idl.covariance, &p.calibration.covariance);
  p.calibration.estimated = idl.estimated_mask;
  p.version = idl.version;
  p.created_ns = idl.created_ns;
  p.report_json = bus::FromDds(idl.observability_report);
  p.rank = idl.rank;
  p.condition_number = idl.condition_number;
  p.sightings_used = idl.sightings_used;
  return p;
}

Status CalibrationToIdl(const PublishedCalibration& p, ldst_CalibrationParameters* idl) {
  const Calibration& c = p.calibration;
  if (Status s = CopyToFixed(idl->tracker_id, c.tracker_id, "tracker_id"); !s.ok()) return s;
  if (Status s = CopyToFixed(idl->calibration_id, c.calibration_id, "calibration_id"); !s.ok())
    return s;
  if (Status s = CopyToFixed(idl->model, AttitudeModelName(c.model), "model"); !s.ok()) return s;
  idl->version = p.version;
  idl->created_ns = p.created_ns;
  for (int i = 0; i < kParamCount; ++i) idl->values[i] = c.values(i);
  ToRowMajor(c.covariance, idl->covariance);
  idl->estimated_mask = c.estimated;
  if (Status s = bus::AssignDds(idl->observability_report, p.report_json); !s.ok()) return s;
  idl->rank = p.rank;
  idl->condition_number = p.condition_number;
  idl->sightings_used = p.sightings_used;
  return Status::Ok();
}

std::uint32_t TargetFlagsOf(std::uint32_t observation_flags) {
  std::uint32_t flags = 0;
  if (observation_flags & ldst_OBS_POSE_EXTRAPOLATED) flags |= ldst_TARGET_POSE_EXTRAPOLATED;
  if (observation_flags & ldst_OBS_WEAK_SIGNAL) flags |= ldst_TARGET_WEAK_SIGNAL;
  if (observation_flags & ldst_OBS_SIMULATED) flags |= ldst_TARGET_SIMULATED;
  return flags;
}

Status TargetPositionToIdl(const TargetFix& fix, const ldst_Observation& observation,
                           const PublishedCalibration* applied, std::uint32_t extra_flags,
                           ldst_TargetPosition* idl) {
  *idl = {};
  std::memcpy(idl->tracker_id, observation.tracker_id, sizeof idl->tracker_id);
  std::memcpy(idl->target_id, observation.target_id, sizeof idl->target_id);
  idl->stamp_ns = observation.stamp_ns;
  idl->lat_deg = fix.geodetic.lat_deg;
  idl->lon_deg = fix.geodetic.lon_deg;
  idl->height_m = fix.geodetic.height_m;
  idl->ecef_x_m = fix.ecef_m.x();
  idl->ecef_y_m = fix.ecef_m.y();
  idl->ecef_z_m = fix.ecef_m.z();
  ToRowMajor(fix.covariance_enu_m2, idl->cov_enu_m2);
  idl->flags = extra_flags | TargetFlagsOf(observation.flags) | ldst_TARGET_COVARIANCE_VALID;
  if (applied != nullptr) {
    if (Status s =
            CopyToFixed(idl->calibration_id, applied->calibration.calibration_id, "calibration_id");
        !s.ok())
      return s;
    idl->calibration_version = applied->version;
    idl->flags |= ldst_TARGET_CALIBRATED;
  }
  idl->observation_sequence = observation.sequence;
  return Status::Ok();
}

Eigen::Matrix3d CovarianceOf(const ldst_TargetPosition& idl) {
  Eigen::Matrix3d cov;
  FromRowMajor(idl.cov_enu_m2, &cov);
  return cov;
}

}  // namespace ldst::msg
