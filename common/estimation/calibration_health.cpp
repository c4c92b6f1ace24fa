#include "estimation/calibration_health.hpp"

#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include "estimation/chi_square.hpp"

namespace ldst {

HealthSighting ReferenceHealthSighting(const ReferenceSighting& sighting,
                                       const TargetLocator& locator) {
  HealthSighting out;
  const Observation& o = sighting.observation;
  out.stamp_ns = std::llround(o.stamp_s * 1e9);
  out.point_id = "reference:" + *o.reference_id;
  OffsetJacobians jacobians;
  out.residual_enu_m =
      locator.OffsetEnu(o.attitude, o.range_m, &jacobians) - sighting.reference_enu_m;
  out.noise_covariance_m2 = SightingNoiseCovariance(o.sigma, jacobians);
  out.point_covariance_m2 =
      Eigen::Matrix3d::Identity() * (sighting.reference_sigma_m * sighting.reference_sigma_m);
  out.d_params = jacobians.d_params;
  return out;
}

Status ValidateHealthOptions(const HealthOptions& options) {
  if (options.window < 1 || options.window > 64) {
    return InvalidArgument("window = " + std::to_string(options.window) +
                           ": must be in [1, 64] sightings");
  }
  if (!(options.false_alarm_probability > 0.0) || !(options.false_alarm_probability <= 0.01)) {
    return InvalidArgument(
        "false_alarm_probability = " + std::to_string(options.false_alarm_probability) +
        ": must be in (0, 0.01]");
  }
  return Status::Ok();
}

CalibrationHealthTest::CalibrationHealthTest(const HealthOptions& options) : options_(options) {
  for (int n = 1; n <= options.window; ++n)
    thresholds_.push_back(ChiSquareUpperQuantile(options.false_alarm_probability, 3 * n));
}

Result<CalibrationHealthTest> CalibrationHealthTest::Create(const HealthOptions& options) {
  if (Status valid = ValidateHealthOptions(options); !valid.ok()) return valid;
  return CalibrationHealthTest(options);
}

void CalibrationHealthTest::Reset(const ParamMatrix& calibration_covariance) {
  calibration_covariance_ = calibration_covariance;
  window_.clear();
  flagged_ = false;
  alarm_verdict_ = HealthVerdict{};
}

Result<HealthVerdict> CalibrationHealthTest::Add(const HealthSighting& sighting) {
  if (!sighting.residual_enu_m.allFinite())
    return InvalidArgument("residual_enu_m: must be finite");
  if (!sighting.noise_covariance_m2.allFinite())
    return InvalidArgument("noise_covariance_m2: must be finite");
  if (!sighting.point_covariance_m2.allFinite())
    return InvalidArgument("point_covariance_m2: must be finite");
  if (!sighting.d_params.allFinite()) return InvalidArgument("d_params: must be finite");
  window_.push_back(sighting);
  while (window_.size() > static_cast<std::size_t>(options_.window)) window_.pop_front();

  const int n = static_cast<int>(window_.size());
  Eigen::VectorXd r(3 * n);
  Eigen::MatrixXd s(3 * n, 3 * n);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const HealthSighting& a = window_[static_cast<std::size_t>(i)];
    r.segment<3>(3 * i) = a.residual_enu_m;
    sum += a.residual_enu_m;
    const Eigen::Matrix<double, 3, kParamCount> jp = a.d_params * calibration_covariance_;
    for (int j = 0; j <= i; ++j) {
      const HealthSighting& b = window_[static_cast<std::size_t>(j)];
      Eigen::Matrix3d block = jp * b.d_params.transpose();
      if (i == j) block += a.noise_covariance_m2;
      if (a.point_id == b.point_id) block += a.point_covariance_m2;
      s.block<3, 3>(3 * i, 3 * j) = block;
      s.block<3, 3>(3 * j, 3 * i) = block.transpose();
    }
  }
  HealthVerdict verdict;
  verdict.sightings = n;
  verdict.dof = 3 * n;
  verdict.mean_residual_m = (sum / n).norm();
  verdict.threshold = thresholds_[static_cast<std::size_t>(n - 1)];
  verdict.flagged = flagged_;
  const Eigen::LLT<Eigen::MatrixXd> llt(s);
  if (llt.info() != Eigen::Success) return verdict;  // tested = false
  verdict.tested = true;
  verdict.statistic = llt.matrixL().solve(r).squaredNorm();
  if (verdict.statistic > verdict.threshold && !flagged_) {
    flagged_ = true;
    verdict.alarm = true;
    verdict.flagged = true;
    alarm_verdict_ = verdict;
  }
  return verdict;
}

}  // namespace ldst
