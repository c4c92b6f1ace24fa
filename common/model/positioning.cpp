#include "model/positioning.hpp"

#include <cmath>
#include <string>

#include <fmt/format.h>

namespace ldst {
namespace {

using geo::Skew;

// Left Jacobian of SO(3): d/d(phi) [ExpSo3(phi) v] = -[ExpSo3(phi) v x] * LeftJacobian(phi).
Eigen::Matrix3d LeftJacobianSo3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const Eigen::Matrix3d k = Skew(phi);
  double a = 0.5;        // (1 - cos t)/t^2
  double b = 1.0 / 6.0;  // (t - sin t)/t^3
  if (angle < 1e-4) {
    a = 0.5 - angle * angle / 24.0;
    b = 1.0 / 6.0 - angle * angle / 120.0;
  } else {
    a = (1.0 - std::cos(angle)) / (angle * angle);
    b = (angle - std::sin(angle)) / (angle * angle * angle);
  }
  return Eigen::Matrix3d::Identity() + a * k + b * k * k;
}

Attitude DebiasedAttitude(const Attitude& reading, const ParamVector& c) {
  return {reading.heading_rad - c(Index(Param::kDeltaHeading)),
          reading.pitch_rad - c(Index(Param::kDeltaPitch)),
          reading.roll_rad - c(Index(Param::kDeltaRoll))};
}

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

TargetLocator::TargetLocator(const ParamVector& corrections) : corrections_(corrections) {
  const geo::Installation installation{corrections(Index(Param::kAlpha)),
                                       corrections(Index(Param::kBeta)),
                                       corrections(Index(Param::kGamma))};
  m_R_b_ = geo::BodyFromLdsRotation(installation);
  beam_body_ = m_R_b_.col(1);
  lever_body_m_ = corrections.segment<3>(Index(Param::kLeverX));
  const Eigen::Vector3d psi = corrections.segment<3>(Index(Param::kPsiE));
  has_tilt_ = psi.squaredNorm() > 0.0;
  undo_tilt_ = geo::ExpSo3(-psi);
  tilt_left_jacobian_ = LeftJacobianSo3(-psi);
  // m_R_b = Rz(g) Rx(a) Ry(b): derivatives of the beam m_R_b * e_y.
  d_beam_d_alpha_ = geo::Rz(installation.gamma_rad) *
                    (Skew(Eigen::Vector3d::UnitX()) * geo::Rx(installation.alpha_rad).col(1));
  d_beam_d_gamma_ = Skew(Eigen::Vector3d::UnitZ()) * beam_body_;
}

Eigen::Matrix3d TargetLocator::CorrectedEnuFromBody(const Attitude& reading) const {
  const Eigen::Matrix3d debiased =
      geo::EnuFromBodyRotation(DebiasedAttitude(reading, corrections_));
  return has_tilt_ ? Eigen::Matrix3d(undo_tilt_ * debiased) : debiased;
}

double TargetLocator::CorrectedRange(double range_reading_m) const {
  return (range_reading_m - corrections_(Index(Param::kRangeBias))) /
         (1.0 + corrections_(Index(Param::kRangeScale)));
}

Eigen::Vector3d TargetLocator::OffsetEnu(const Attitude& reading, double range_reading_m) const {
  const Eigen::Vector3d body = CorrectedRange(range_reading_m) * beam_body_ + lever_body_m_;
  return CorrectedEnuFromBody(reading) * body;
}

TargetLocator::AttitudeFrame TargetLocator::FrameOf(const Attitude& reading) const {
  AttitudeFrame frame;
  geo::EnuFromBodyRotationWithJacobian(DebiasedAttitude(reading, corrections_), &frame.n_R_m,
                                       &frame.d_n_R_m);
  return frame;
}

Eigen::Vector3d TargetLocator::OffsetEnu(const Attitude& reading, double range_reading_m,
                                         OffsetJacobians* jac) const {
  if (jac == nullptr) {
    const Eigen::Vector3d body = CorrectedRange(range_reading_m) * beam_body_ + lever_body_m_;
    const Eigen::Matrix3d m = geo::EnuFromBodyRotation(DebiasedAttitude(reading, corrections_));
    return has_tilt_ ? Eigen::Vector3d(undo_tilt_ * (m * body)) : Eigen::Vector3d(m * body);
  }
  return OffsetEnu(FrameOf(reading), range_reading_m, jac);
}

Eigen::Vector3d TargetLocator::OffsetEnu(const AttitudeFrame& frame, double range_reading_m,
                                         OffsetJacobians* jac) const {
  const double scale = 1.0 + corrections_(Index(Param::kRangeScale));
  const double range_m = (range_reading_m - corrections_(Index(Param::kRangeBias))) / scale;
  const Eigen::Vector3d body = range_m * beam_body_ + lever_body_m_;
  const Eigen::Matrix3d& m = frame.n_R_m;
  if (jac == nullptr)
    return has_tilt_ ? Eigen::Vector3d(undo_tilt_ * (m * body)) : Eigen::Vector3d(m * body);
  const geo::AttitudeRotationJacobian& dm = frame.d_n_R_m;
  const Eigen::Matrix3d n_R_m = has_tilt_ ? Eigen::Matrix3d(undo_tilt_ * m) : m;
  Eigen::Vector3d offset = n_R_m * body;

  // offset = ExpSo3(-psi) * u, u = m * body: d/dpsi = [offset x] * LeftJacobian(-psi).
  jac->d_params.block<3, 3>(0, Index(Param::kPsiE)) = Skew(offset) * tilt_left_jacobian_;

  const Eigen::Matrix3d& undo = undo_tilt_;
  jac->d_attitude.col(0) = undo * (dm.d_heading * body);
  jac->d_attitude.col(1) = undo * (dm.d_pitch * body);
  jac->d_attitude.col(2) = undo * (dm.d_roll * body);
  jac->d_params.block<3, 3>(0, Index(Param::kDeltaHeading)) = -jac->d_attitude;

  jac->d_params.col(Index(Param::kAlpha)) = range_m * (n_R_m * d_beam_d_alpha_);
  jac->d_params.col(Index(Param::kBeta)).setZero();  // a roll about the beam moves nothing
  jac->d_params.col(Index(Param::kGamma)) = range_m * (n_R_m * d_beam_d_gamma_);

  jac->d_params.block<3, 3>(0, Index(Param::kLeverX)) = n_R_m;
  const Eigen::Vector3d beam_enu = n_R_m * beam_body_;
  jac->d_params.col(Index(Param::kRangeBias)) = -beam_enu / scale;
  jac->d_params.col(Index(Param::kRangeScale)) = -beam_enu * (range_m / scale);
  jac->d_range = beam_enu / scale;
  return offset;
}

Status ValidateObservation(const Observation& o) {
  auto bad = [](const char* field, double value, const char* rule) {
    return InvalidArgument(fmt::format("{} = {}: {}", field, value, rule));
  };
  if (!Finite(o.observer.lat_deg) || std::abs(o.observer.lat_deg) > 90.0)
    return bad("lat_deg", o.observer.lat_deg, "must be finite and in [-90, 90]");
  if (!Finite(o.observer.lon_deg)) return bad("lon_deg", o.observer.lon_deg, "must be finite");
  if (!Finite(o.observer.height_m) || std::abs(o.observer.height_m) > 1e6)
    return bad("height_m", o.observer.height_m, "must be finite and within 1000 km");
  if (!Finite(o.attitude.heading_rad))
    return bad("heading_rad", o.attitude.heading_rad, "must be finite");
  if (!Finite(o.attitude.pitch_rad) || std::abs(o.attitude.pitch_rad) > geo::kPi / 2)
    return bad("pitch_rad", o.attitude.pitch_rad, "must be finite and in [-pi/2, pi/2]");
  if (!Finite(o.attitude.roll_rad)) return bad("roll_rad", o.attitude.roll_rad, "must be finite");
  if (!Finite(o.range_m) || o.range_m <= 0.0 || o.range_m > 1e6)
    return bad("range_m", o.range_m, "must be finite and in (0, 1e6]");
  const SightingSigmas& s = o.sigma;
  for (auto [name, value] :
       {std::pair{"sigma_position_m", s.position_m}, std::pair{"sigma_heading_rad", s.heading_rad},
        std::pair{"sigma_pitch_rad", s.pitch_rad}, std::pair{"sigma_roll_rad", s.roll_rad},
        std::pair{"sigma_range_m", s.range_m}}) {
    if (!Finite(value) || value < 0.0) return bad(name, value, "must be finite and >= 0");
  }
  return Status::Ok();
}

Eigen::Matrix3d SightingNoiseCovariance(const SightingSigmas& s, const OffsetJacobians& jac) {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * (s.position_m * s.position_m);
  const Eigen::Vector3d attitude_var(s.heading_rad * s.heading_rad, s.pitch_rad * s.pitch_rad,
                                     s.roll_rad * s.roll_rad);
  cov += jac.d_attitude * attitude_var.asDiagonal() * jac.d_attitude.transpose();
  cov += (s.range_m * s.range_m) * jac.d_range * jac.d_range.transpose();
  return cov;
}

Result<TargetFix> LocateTarget(const Observation& observation, const TargetLocator& locator,
                               const LocateOptions& options) {
  if (Status valid = ValidateObservation(observation); !valid.ok()) return valid;
  Eigen::Vector3d observer_ecef_m;
  Eigen::Matrix3d e_R_n;
  geo::EcefAndRotation(observation.observer, &observer_ecef_m, &e_R_n);

  TargetFix fix;
  OffsetJacobians jac;
  fix.offset_enu_m = locator.OffsetEnu(observation.attitude, observation.range_m,
                                       options.with_covariance ? &jac : nullptr);
  fix.ecef_m = observer_ecef_m + e_R_n * fix.offset_enu_m;
  fix.geodetic = geo::GeodeticFromEcef(fix.ecef_m);
  if (options.with_covariance) {
    Eigen::Matrix3d cov = SightingNoiseCovariance(observation.sigma, jac);
    if (options.calibration_covariance != nullptr) {
      cov += jac.d_params * (*options.calibration_covariance) * jac.d_params.transpose();
    }
    // Observer ENU -> target ENU.
    const Eigen::Matrix3d t_R_o =
        geo::EcefFromEnuRotation(fix.geodetic.lat_deg, fix.geodetic.lon_deg).transpose() * e_R_n;
    fix.covariance_enu_m2 = t_R_o * cov * t_R_o.transpose();
  }
  return fix;
}

}  // namespace ldst
