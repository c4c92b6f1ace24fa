#include "estimation/paper_estimator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <fmt/format.h>

#include "estimation/observability.hpp"
#include "geodesy/geodesy.hpp"

namespace ldst {
namespace {

// Applying correction theta removes the residual: Z(0) = -J_theta * theta to first order.
// x = [dphi, dH_gamma, alpha] = [psi_e, -psi_u, alpha].
Eigen::Matrix3d ObservationMatrix(const OffsetJacobians& jac) {
  Eigen::Matrix3d c;
  c.col(0) = -jac.d_params.col(Index(Param::kPsiE));
  c.col(1) = jac.d_params.col(Index(Param::kPsiU));
  c.col(2) = -jac.d_params.col(Index(Param::kAlpha));
  return c;
}

const std::vector<Param>& PaperParams() {
  static const std::vector<Param> params = DefaultParams(AttitudeModel::kPaper);
  return params;
}

}  // namespace

Eigen::Matrix3d PaperObservationMatrix(const Observation& observation) {
  OffsetJacobians jac;
  TargetLocator().OffsetEnu(observation.attitude, observation.range_m, &jac);
  return ObservationMatrix(jac);
}

Eigen::Vector3d PaperUnknownsOf(const ParamVector& estimate) {
  return {estimate(Index(Param::kPsiE)),
          -estimate(Index(Param::kPsiU)) + estimate(Index(Param::kGamma)),
          estimate(Index(Param::kAlpha))};
}

EstimationSummary EstimatePaper(const std::vector<ReferenceSighting>& sightings) {
  EstimationSummary summary;
  summary.estimator = "paper";
  summary.model = AttitudeModel::kPaper;
  summary.estimated = PaperParams();
  summary.termination = Termination::kFailed;

  const Eigen::Index n = static_cast<Eigen::Index>(sightings.size());
  Eigen::MatrixXd c(3 * n, 3), whitened(3 * n, 3);
  Eigen::VectorXd z(3 * n);
  std::vector<Eigen::Matrix3d> noise(sightings.size());
  const TargetLocator nominal;
  for (Eigen::Index i = 0; i < n; ++i) {
    const SightingResidualModel model =
        EvaluateSighting(sightings[static_cast<std::size_t>(i)], nominal);
    const Eigen::Matrix3d ci = ObservationMatrix(model.jacobians);
    c.middleRows(3 * i, 3) = ci;
    z.segment<3>(3 * i) = model.residual_enu_m;
    noise[static_cast<std::size_t>(i)] = model.noise_covariance_m2;
    Eigen::LLT<Eigen::Matrix3d> llt(model.noise_covariance_m2);
    whitened.middleRows(3 * i, 3) =
        llt.info() == Eigen::Success ? Eigen::Matrix3d(llt.matrixL().solve(ci)) : ci;
  }
  // Observability of [dphi, dH_gamma, alpha] in the same terms as the batch estimator.
  // Columns of `whitened` are d Z/dx; x's prior scale is the default angle prior.
  const Eigen::Vector3d prior_sigma = Eigen::Vector3d::Constant(DefaultPriorSigma()(0));
  summary.observability = AnalyseObservability(whitened, PaperParams(), prior_sigma).report;
  summary.sightings_used = static_cast<int>(n);

  if (n < 2) {
    summary.status = FailedPrecondition(
        "the paper's estimator needs at least two reference sightings (one gives det C = 0)");
    summary.message = summary.status.message();
    return summary;
  }
  // Singular means: the observability analysis above finds fewer than three determined
  // directions (docs/model.md section 3.8), not a tiny rcond of C^T C. With attitude noise two
  // sightings on one bearing give a C^T C that is invertible in floating point but carries no
  // usable information along the third direction.
  if (summary.observability.rank < 3) {
    summary.status = FailedPrecondition(fmt::format(
        "the sightings determine {} of the paper's 3 unknowns (observability rank < 3; all on "
        "one bearing?): {}",
        summary.observability.rank, summary.observability.ToString()));
    summary.message = summary.status.message();
    return summary;
  }
  const Eigen::Matrix3d ctc = c.transpose() * c;
  const Eigen::Matrix3d ctc_inv = ctc.inverse();
  const Eigen::Vector3d x = ctc_inv * c.transpose() * z;

  // Covariance of the unweighted solve: (C^T C)^-1 C^T Sigma C (C^T C)^-1.
  Eigen::Matrix3d middle = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Matrix3d ci = c.middleRows(3 * i, 3);
    middle += ci.transpose() * noise[static_cast<std::size_t>(i)] * ci;
  }
  const Eigen::Matrix3d cov_x = ctc_inv * middle * ctc_inv;
  const Eigen::Vector3d sign(1.0, -1.0, 1.0);  // x -> (psi_e, psi_u, alpha)
  const std::vector<Param>& params = PaperParams();
  for (int r = 0; r < 3; ++r) {
    summary.estimate(Index(params[static_cast<std::size_t>(r)])) = sign(r) * x(r);
    for (int col = 0; col < 3; ++col)
      summary.covariance(Index(params[static_cast<std::size_t>(r)]),
                         Index(params[static_cast<std::size_t>(col)])) =
          sign(r) * sign(col) * cov_x(r, col);
  }

  const Eigen::VectorXd fitted = z - c * x;
  for (Eigen::Index i = 0; i < n; ++i) {
    const ReferenceSighting& s = sightings[static_cast<std::size_t>(i)];
    SightingFit fit;
    fit.source_index = s.source_index;
    fit.stamp_s = s.observation.stamp_s;
    fit.reference_id = s.observation.reference_id.value_or("");
    fit.residual_enu_m = fitted.segment<3>(3 * i);
    fit.chi2 =
        fit.residual_enu_m.dot(noise[static_cast<std::size_t>(i)].ldlt().solve(fit.residual_enu_m));
    summary.initial_cost +=
        0.5 * z.segment<3>(3 * i).dot(noise[static_cast<std::size_t>(i)].ldlt().solve(
                  Eigen::Vector3d(z.segment<3>(3 * i))));
    summary.final_cost += 0.5 * fit.chi2;
    summary.sightings.push_back(std::move(fit));
  }
  summary.iterations = 1;
  summary.termination = Termination::kLinearSolution;
  summary.message = "stacked linear least squares (eq. 27)";
  summary.status = Status::Ok();
  return summary;
}

Eigen::Vector3d PaperCompensatedEcef(const Observation& observation,
                                     const Eigen::Vector3d& paper_estimate_rad) {
  Eigen::Vector3d observer_ecef_m;
  Eigen::Matrix3d e_R_n;
  geo::EcefAndRotation(observation.observer, &observer_ecef_m, &e_R_n);
  OffsetJacobians jac;
  const Eigen::Vector3d offset =
      TargetLocator().OffsetEnu(observation.attitude, observation.range_m, &jac);
  const Eigen::Vector3d deviation = ObservationMatrix(jac) * paper_estimate_rad;
  return observer_ecef_m + e_R_n * (offset - deviation);
}

}  // namespace ldst
