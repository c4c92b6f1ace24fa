#pragma once
// The tracker's error parameters: what calibration estimates and what positioning corrects.
//
// One fixed vector of 14 parameters (ParamVector), in this order, units in the names:
//   psi_e_rad, psi_n_rad, psi_u_rad        tilt attitude error, a rotation vector in ENU
//   delta_heading_rad, delta_pitch_rad,    Euler-bias attitude error: reading minus truth
//   delta_roll_rad
//   alpha_rad, beta_rad, gamma_rad         installation of the LDS in the body (rotation.hpp)
//   lever_x_m, lever_y_m, lever_z_m        LDS origin in the INS body frame m
//   range_bias_m, range_scale              LDS: reading = (1 + scale) * range + bias
//
// The attitude reading relates to the truth n_R_m by
//   EnuFromBodyRotation(reading - delta) = ExpSo3(psi) * n_R_m
// so a heading reading too large by dH is delta_heading = dH, or psi_u = -dH.
//
// Mapping of the paper (Cheng et al. 2015) onto these parameters, chosen so that its statements
// hold (condition 4: the two error kinds add to about 9 m at 1 km):
//   paper pitch error  dphi    = psi_e_rad          (a tilt about east, docs/model.md 5.3)
//   paper yaw error    dH      = -psi_u_rad         (heading reading too large by dH)
//   paper alpha               = alpha_rad           (beam tipped up by alpha)
//   paper gamma               = -gamma_rad          (paper's gamma swings the beam right)
//   paper dH_gamma = dH - gamma_paper = -psi_u_rad + gamma_rad: the heading error of the beam.

#include <array>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace ldst {

enum class Param : int {
  kPsiE = 0,
  kPsiN,
  kPsiU,
  kDeltaHeading,
  kDeltaPitch,
  kDeltaRoll,
  kAlpha,
  kBeta,
  kGamma,
  kLeverX,
  kLeverY,
  kLeverZ,
  kRangeBias,
  kRangeScale,
};
inline constexpr int kParamCount = 14;

using ParamVector = Eigen::Matrix<double, kParamCount, 1>;
using ParamMatrix = Eigen::Matrix<double, kParamCount, kParamCount>;
using ParamJacobian = Eigen::Matrix<double, 3, kParamCount>;  ///< d(ENU m)/d(parameter)

constexpr int Index(Param p) { return static_cast<int>(p); }

/// "psi_e_rad", "alpha_rad", "range_scale", ...
std::string_view ParamName(Param p);
/// Inverse of ParamName; nullopt for an unknown name.
std::optional<Param> ParamFromName(std::string_view name);
/// All 14 parameters in order.
const std::array<Param, kParamCount>& AllParams();
/// True for angles (rad), false for metres and the dimensionless scale.
bool IsAngle(Param p);

/// A parameter set: bit i set when parameter i is included.
using ParamMask = std::uint32_t;
ParamMask MaskOf(const std::vector<Param>& params);
std::vector<Param> ParamsOf(ParamMask mask);

/// Attitude-error models the estimators offer.
enum class AttitudeModel {
  kPaper,  ///< the paper's [dphi, dH_gamma, alpha] (psi_e, psi_u, alpha; psi_n and gamma held)
  kTilt,   ///< psi_e, psi_n, psi_u with alpha and gamma
  kEuler,  ///< delta heading, pitch, roll with alpha and gamma
};
std::string_view AttitudeModelName(AttitudeModel model);
std::optional<AttitudeModel> AttitudeModelFromName(std::string_view name);
/// The default parameter set of a model.
std::vector<Param> DefaultParams(AttitudeModel model);

/// Default 1-sigma priors: 1 degree for angles, 1 m for the lever arm, 1 m range bias, 1 % scale.
ParamVector DefaultPriorSigma();

/// What a tracker's positions carry when no calibration is applied (docs/model.md section 7.2):
/// its prior attitude error (tilt psi_e, psi_n, psi_u) and installation error (alpha, beta,
/// gamma), 1 sigma per parameter, independent, zero mean. Lever arm and range errors are not in
/// it (no prior is stated for them; set them by calibrating). The default, 0.2 deg, is the
/// paper's error magnitudes (0.05 to 0.2 deg), not the estimators' deliberately loose 1 deg
/// (DefaultPriorSigma): the covariance is first order, and at 1 deg the second-order shortening
/// d * theta^2 / 2 along the beam (0.6 m at 1 km) is no longer small against the range sigma.
struct UncalibratedPrior {
  double attitude_sigma_rad = 0.2 * std::numbers::pi / 180.0;      ///< default 0.2 deg
  double installation_sigma_rad = 0.2 * std::numbers::pi / 180.0;  ///< default 0.2 deg
};
/// The 14x14 covariance of UncalibratedPrior (diagonal; zero outside its six parameters).
ParamMatrix UncalibratedCovariance(const UncalibratedPrior& prior);

/// A calibration: the estimated parameters a tracker's positions are corrected with.
struct Calibration {
  std::string calibration_id;  ///< empty for "no calibration"
  std::string tracker_id;
  AttitudeModel model = AttitudeModel::kTilt;
  ParamVector values = ParamVector::Zero();      ///< rad, m, dimensionless per ParamName
  ParamMatrix covariance = ParamMatrix::Zero();  ///< of values, same units squared
  ParamMask estimated = 0;                       ///< which values were estimated
};

}  // namespace ldst
