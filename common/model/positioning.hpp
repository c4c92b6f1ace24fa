#pragma once
// Exact target positioning (docs/model.md section 1.8; the paper's eq. 8/13 done right).
//
//   X_T = X_o + e_R_n(lat, lon) * n_R_m * (d * m_R_b * e_y + l)
//
// X_o: observer ECEF (m); e_R_n: ENU -> ECEF at the observer; n_R_m: the corrected attitude
// (parameters.hpp); m_R_b: the installation; d: the corrected range; l: the lever arm (body m).
// No small-angle shortcut anywhere in the position; Jacobians use exact derivatives except the
// tilt correction, whose derivative uses the SO(3) left Jacobian.

#include <Eigen/Core>

#include "base/result.hpp"
#include "geodesy/geodesy.hpp"
#include "geodesy/rotation.hpp"
#include "model/observation.hpp"
#include "model/parameters.hpp"

namespace ldst {

/// Jacobians of the corrected LDS-to-target offset (observer ENU, m).
struct OffsetJacobians {
  ParamJacobian d_params;      ///< d offset / d parameter (per ParamName units)
  Eigen::Matrix3d d_attitude;  ///< columns: d/d heading, pitch, roll reading (m/rad)
  Eigen::Vector3d d_range;     ///< d/d range reading (m/m)
};

/// Positions sightings with one set of corrections; built once per calibration.
class TargetLocator {
 public:
  explicit TargetLocator(const ParamVector& corrections = ParamVector::Zero());

  /// Target minus observer antenna in the observer's ENU (m), from a reading, corrected.
  Eigen::Vector3d OffsetEnu(const Attitude& reading, double range_reading_m) const;
  /// The same with its Jacobians.
  Eigen::Vector3d OffsetEnu(const Attitude& reading, double range_reading_m,
                            OffsetJacobians* jacobians) const;

  /// An attitude reading's rotation before the tilt correction, geo::EnuFromBodyRotation of the
  /// reading minus the attitude biases, with its derivatives. It depends on the corrections only
  /// through kDeltaHeading, kDeltaPitch and kDeltaRoll: a solver that does not estimate those
  /// computes it once per sighting and passes it to the OffsetEnu overload below.
  struct AttitudeFrame {
    Eigen::Matrix3d n_R_m = Eigen::Matrix3d::Identity();
    geo::AttitudeRotationJacobian d_n_R_m;
  };
  AttitudeFrame FrameOf(const Attitude& reading) const;
  /// OffsetEnu from a frame made by FrameOf (of a locator with the same attitude biases);
  /// Jacobians when `jacobians` is not null.
  Eigen::Vector3d OffsetEnu(const AttitudeFrame& frame, double range_reading_m,
                            OffsetJacobians* jacobians) const;

  /// The corrected attitude n_R_m for an attitude reading.
  Eigen::Matrix3d CorrectedEnuFromBody(const Attitude& reading) const;
  /// The corrected range (m) for a range reading.
  double CorrectedRange(double range_reading_m) const;

  const ParamVector& corrections() const { return corrections_; }

 private:
  ParamVector corrections_;
  Eigen::Matrix3d m_R_b_;
  Eigen::Vector3d beam_body_;  ///< m_R_b * e_y
  Eigen::Vector3d lever_body_m_;
  Eigen::Matrix3d undo_tilt_;  ///< ExpSo3(-psi)
  bool has_tilt_ = false;
  // Jacobian pieces that depend only on the corrections.
  Eigen::Matrix3d tilt_left_jacobian_;  ///< LeftJacobianSo3(-psi)
  Eigen::Vector3d d_beam_d_alpha_;
  Eigen::Vector3d d_beam_d_gamma_;
};

/// Checks a sighting before use: finite values, latitude in [-90, 90], pitch in [-90, 90] deg,
/// range in (0, 1e6] m, sigmas >= 0. The message names the offending field.
Status ValidateObservation(const Observation& observation);

/// A located target.
struct TargetFix {
  Eigen::Vector3d ecef_m = Eigen::Vector3d::Zero();
  geo::Geodetic geodetic;
  Eigen::Vector3d offset_enu_m = Eigen::Vector3d::Zero();  ///< from observer, observer's ENU
  /// Covariance (m^2) in the ENU frame at the target: sensor noise plus calibration uncertainty.
  Eigen::Matrix3d covariance_enu_m2 = Eigen::Matrix3d::Zero();
};

/// Options of LocateTarget.
struct LocateOptions {
  bool with_covariance = true;
  /// Covariance of the corrections (e.g. Calibration::covariance); null for none.
  const ParamMatrix* calibration_covariance = nullptr;
};

/// Positions one sighting. Invalid input gives InvalidArgument naming the field.
Result<TargetFix> LocateTarget(const Observation& observation, const TargetLocator& locator,
                               const LocateOptions& options = {});

/// Covariance (m^2, observer ENU) of a sighting's offset from its own noise: GNSS position,
/// attitude and range sigmas propagated through the Jacobians.
Eigen::Matrix3d SightingNoiseCovariance(const SightingSigmas& sigma, const OffsetJacobians& jac);

}  // namespace ldst
