#include "estimation/batch_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <fmt/format.h>

#include "estimation/observability.hpp"

namespace ldst {
namespace {

struct Problem {
  const std::vector<ReferenceSighting>& sightings;
  std::vector<Param> params;
  Eigen::VectorXd scale;                ///< prior sigma of each selected parameter
  std::vector<Eigen::Matrix3d> whiten;  ///< L^-1 with L L^T = noise covariance
};

// Fixed-capacity blocks: no heap allocation per sighting.
using RowBlock = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kParamCount>;
using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kParamCount, kParamCount>;
using Column = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kParamCount, 1>;

// Whitened residuals e_i and whitened, prior-scaled Jacobians G_i (3 x k) at theta.
struct Linearisation {
  std::vector<Eigen::Vector3d> e;
  std::vector<RowBlock> g;
  std::vector<Eigen::Vector3d> residual_enu_m;
};

// Fills `lin` at theta. When `whiten` is empty it is first filled from each sighting's noise
// covariance at theta (the start point); a covariance that is not positive definite fails.
Status Linearise(Problem& problem, const ParamVector& theta, Linearisation* lin) {
  const TargetLocator locator(theta);
  const std::size_t n = problem.sightings.size();
  const Eigen::Index k = problem.scale.size();
  const bool fill_whitening = problem.whiten.empty();
  if (fill_whitening) problem.whiten.resize(n);
  lin->e.resize(n);
  lin->g.resize(n);
  lin->residual_enu_m.resize(n);
  RowBlock j(3, k);
  for (std::size_t i = 0; i < n; ++i) {
    const ReferenceSighting& s = problem.sightings[i];
    OffsetJacobians jac;
    const Eigen::Vector3d r =
        locator.OffsetEnu(s.observation.attitude, s.observation.range_m, &jac) - s.reference_enu_m;
    if (fill_whitening) {
      Eigen::Matrix3d noise = SightingNoiseCovariance(s.observation.sigma, jac);
      noise.diagonal().array() += s.reference_sigma_m * s.reference_sigma_m;
      Eigen::LLT<Eigen::Matrix3d> llt(noise);
      if (llt.info() != Eigen::Success)
        return InvalidArgument(
            "sighting " + std::to_string(s.source_index) +
            ": its noise covariance is not positive definite (all sigmas zero?)");
      problem.whiten[i] = llt.matrixL().solve(Eigen::Matrix3d::Identity());
    }
    lin->residual_enu_m[i] = r;
    lin->e[i] = problem.whiten[i] * r;
    for (Eigen::Index c = 0; c < k; ++c)
      j.col(c) =
          jac.d_params.col(Index(problem.params[static_cast<std::size_t>(c)])) * problem.scale(c);
    lin->g[i].noalias() = problem.whiten[i] * j;
  }
  return Status::Ok();
}

// Whitened chi2 of each sighting at theta: residuals only, no Jacobians.
std::vector<double> Chi2At(const Problem& problem, const ParamVector& theta) {
  const TargetLocator locator(theta);
  std::vector<double> chi2(problem.sightings.size());
  for (std::size_t i = 0; i < chi2.size(); ++i) {
    const ReferenceSighting& s = problem.sightings[i];
    const Eigen::Vector3d r =
        locator.OffsetEnu(s.observation.attitude, s.observation.range_m) - s.reference_enu_m;
    chi2[i] = (problem.whiten[i] * r).squaredNorm();
  }
  return chi2;
}

ParamVector Compose(const ParamVector& base, const std::vector<Param>& params,
                    const Eigen::VectorXd& scaled_delta) {
  ParamVector theta = base;
  for (std::size_t c = 0; c < params.size(); ++c)
    theta(Index(params[c])) += scaled_delta(static_cast<Eigen::Index>(c));
  return theta;
}

struct SolveState {
  Eigen::VectorXd a;            ///< coordinates in the determined basis
  Eigen::MatrixXd information;  ///< r x r, at the last linearisation
  int iterations = 0;
  bool converged = false;
};

// Gauss-Newton in the determined subspace with fixed per-sighting weights (or robust reweighting
// when loss != kNone). theta = prior + S * basis * a. `at_start`, when given, is the
// linearisation at the current state (saves one pass).
Status GaussNewton(Problem& problem, const BatchOptions& options, const Eigen::MatrixXd& basis,
                   RobustLoss loss, const std::vector<double>& fixed_weights, SolveState* state,
                   const Linearisation* at_start = nullptr) {
  const Eigen::Index r = basis.cols();
  state->converged = false;
  Linearisation lin;
  RowBlock gr(3, r);
  for (int it = 0; it < options.max_iterations; ++it) {
    const Linearisation* current = at_start;
    if (it > 0 || at_start == nullptr) {
      const ParamVector theta = Compose(options.prior_mean, problem.params,
                                        problem.scale.asDiagonal() * (basis * state->a));
      if (Status s = Linearise(problem, theta, &lin); !s.ok()) return s;
      current = &lin;
    }
    Square info = Square::Zero(r, r);
    Column gradient = Column::Zero(r);
    for (std::size_t i = 0; i < current->e.size(); ++i) {
      double w = fixed_weights[i];
      if (w == 0.0) continue;
      if (loss != RobustLoss::kNone)
        w *= RobustWeight(loss, current->e[i].squaredNorm(), options.loss_scale);
      gr.noalias() = current->g[i] * basis;
      info.noalias() += w * gr.transpose() * gr;
      gradient.noalias() += w * gr.transpose() * current->e[i];
    }
    if (options.apply_prior) {
      info += Square::Identity(r, r);
      gradient += state->a;
    }
    state->information = info;
    ++state->iterations;
    if (r == 0) {
      state->converged = true;
      return Status::Ok();
    }
    const Column step = -info.ldlt().solve(gradient);
    state->a += step;
    if (step.norm() < options.step_tolerance) {
      state->converged = true;
      return Status::Ok();
    }
  }
  return Status::Ok();
}

}  // namespace

double RobustWeight(RobustLoss loss, double chi2, double scale) {
  const double c2 = scale * scale;
  switch (loss) {
    case RobustLoss::kNone:
      return 1.0;
    case RobustLoss::kHuber:
      return chi2 <= c2 ? 1.0 : std::sqrt(c2 / chi2);
    case RobustLoss::kCauchy:
      return 1.0 / (1.0 + chi2 / c2);
  }
  return 1.0;
}

bool BatchOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& text) {
    if (error) *error = text;
    return false;
  };
  for (Param p : params) {
    if (prior_sigma(Index(p)) <= 0.0 || !std::isfinite(prior_sigma(Index(p))))
      return fail("prior_sigma of " + std::string(ParamName(p)) + " must be finite and > 0");
  }
  if (!prior_mean.allFinite()) return fail("prior_mean must be finite");
  if (!(loss_scale > 0.0)) return fail("loss_scale must be > 0");
  if (!(outlier_chi2 > 0.0)) return fail("outlier_chi2 must be > 0");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(step_tolerance > 0.0)) return fail("step_tolerance must be > 0");
  if (!(determined_threshold > 0.0)) return fail("determined_threshold must be > 0");
  return true;
}

EstimationSummary EstimateBatch(const std::vector<ReferenceSighting>& sightings,
                                const BatchOptions& options_in) {
  BatchOptions options = options_in;
  if (options.params.empty()) options.params = DefaultParams(options.model);
  EstimationSummary summary;
  summary.estimator = "batch";
  summary.model = options.model;
  summary.estimated = options.params;
  summary.estimate = options.prior_mean;
  summary.covariance = ParamMatrix::Zero();

  std::string error;
  if (!options.IsValid(&error)) {
    summary.status = InvalidArgument("batch options: " + error);
    summary.message = summary.status.message();
    return summary;
  }
  if (sightings.empty()) {
    summary.status = FailedPrecondition("no reference sightings to calibrate from");
    summary.message = summary.status.message();
    return summary;
  }

  const Eigen::Index k = static_cast<Eigen::Index>(options.params.size());
  Problem problem{sightings, options.params, Eigen::VectorXd(k), {}};
  for (Eigen::Index c = 0; c < k; ++c)
    problem.scale(c) = options.prior_sigma(Index(options.params[static_cast<std::size_t>(c)]));

  // Which directions can the data determine? Decide at the start point, where each
  // sighting's noise covariance is also evaluated, once.
  auto stacked = [&](const Linearisation& lin, const std::vector<double>& weights) {
    Eigen::MatrixXd j(static_cast<Eigen::Index>(3 * lin.g.size()), k);
    for (std::size_t i = 0; i < lin.g.size(); ++i)
      j.middleRows(static_cast<Eigen::Index>(3 * i), 3) = lin.g[i] * (weights[i] > 0 ? 1.0 : 0.0);
    // Undo the column scaling: AnalyseObservability applies the prior sigma itself.
    return Eigen::MatrixXd(j * problem.scale.cwiseInverse().asDiagonal());
  };
  std::vector<double> weights(sightings.size(), 1.0);
  Linearisation start;
  if (Status s = Linearise(problem, options.prior_mean, &start); !s.ok()) {
    summary.status = s;
    summary.message = s.message();
    return summary;
  }
  const ObservabilityAnalysis start_analysis = AnalyseObservability(
      stacked(start, weights), options.params, problem.scale, options.determined_threshold);
  const Eigen::MatrixXd& basis = start_analysis.determined_basis;
  for (const Eigen::Vector3d& e : start.e) summary.initial_cost += 0.5 * e.squaredNorm();

  SolveState state;
  state.a = Eigen::VectorXd::Zero(basis.cols());
  Status solved = GaussNewton(problem, options, basis, RobustLoss::kNone, weights, &state, &start);
  auto theta_of = [&](const Eigen::MatrixXd& in_basis, const SolveState& st) {
    return Compose(options.prior_mean, options.params,
                   problem.scale.asDiagonal() * (in_basis * st.a));
  };

  std::vector<double> chi2 = Chi2At(problem, theta_of(basis, state));
  const bool suspect =
      std::any_of(chi2.begin(), chi2.end(), [&](double c) { return c > options.outlier_chi2; });
  if (solved.ok() && suspect && options.loss != RobustLoss::kNone) {
    solved = GaussNewton(problem, options, basis, options.loss, weights, &state);
    chi2 = Chi2At(problem, theta_of(basis, state));
    for (std::size_t i = 0; i < chi2.size(); ++i)
      if (chi2[i] > options.outlier_chi2) weights[i] = 0.0;
    // Refit on the inliers for an honest covariance.
    if (solved.ok())
      solved = GaussNewton(problem, options, basis, RobustLoss::kNone, weights, &state);
  }
  // Decide the held directions once more, at this estimate on the inliers, and solve again in
  // that basis (warm-started): the report's singular values, rank and held list then all
  // describe one point, the one whose determined subspace the final estimate lives in
  // (docs/model.md section 3.8).
  ObservabilityAnalysis decision;
  SolveState final_state;
  if (solved.ok()) {
    Linearisation at_estimate;
    solved = Linearise(problem, theta_of(basis, state), &at_estimate);
    if (solved.ok()) {
      decision = AnalyseObservability(stacked(at_estimate, weights), options.params, problem.scale,
                                      options.determined_threshold);
      final_state.a = decision.determined_basis.transpose() * (basis * state.a);
      solved = GaussNewton(problem, options, decision.determined_basis, RobustLoss::kNone, weights,
                           &final_state);
      final_state.iterations += state.iterations;
    }
  }
  if (!solved.ok()) {
    summary.status = solved;
    summary.message = solved.message();
    return summary;
  }

  const ParamVector theta = theta_of(decision.determined_basis, final_state);
  Linearisation final_lin;
  if (Status s = Linearise(problem, theta, &final_lin); !s.ok()) {
    summary.status = s;
    summary.message = s.message();
    return summary;
  }
  summary.estimate = theta;
  summary.iterations = final_state.iterations;
  summary.termination =
      final_state.converged ? Termination::kConverged : Termination::kMaxIterations;

  // Covariance: determined part from the final information, undetermined part at the prior.
  const Eigen::MatrixXd cov_a = final_state.information.rows() > 0
                                    ? Eigen::MatrixXd(final_state.information.inverse())
                                    : Eigen::MatrixXd(0, 0);
  const Eigen::MatrixXd& final_basis = decision.determined_basis;
  const Eigen::MatrixXd& null_basis = decision.undetermined_basis;
  Eigen::MatrixXd cov_scaled =
      final_basis * cov_a * final_basis.transpose() + null_basis * null_basis.transpose();
  const Eigen::MatrixXd cov_selected =
      problem.scale.asDiagonal() * cov_scaled * problem.scale.asDiagonal();
  for (Eigen::Index r = 0; r < k; ++r)
    for (Eigen::Index c = 0; c < k; ++c)
      summary.covariance(Index(options.params[static_cast<std::size_t>(r)]),
                         Index(options.params[static_cast<std::size_t>(c)])) = cov_selected(r, c);
  summary.observability = std::move(decision.report);

  for (std::size_t i = 0; i < sightings.size(); ++i) {
    SightingFit fit;
    fit.source_index = sightings[i].source_index;
    fit.stamp_s = sightings[i].observation.stamp_s;
    fit.reference_id = sightings[i].observation.reference_id.value_or("");
    fit.residual_enu_m = final_lin.residual_enu_m[i];
    fit.chi2 = final_lin.e[i].squaredNorm();
    fit.weight = weights[i];
    fit.outlier = weights[i] == 0.0;
    if (fit.outlier)
      ++summary.outliers;
    else
      summary.final_cost += 0.5 * fit.chi2;
    summary.sightings.push_back(std::move(fit));
  }
  summary.sightings_used = static_cast<int>(sightings.size()) - summary.outliers;
  summary.message =
      fmt::format("{}; {} outlier(s) excluded; {} undetermined direction(s)",
                  final_state.converged ? "step below tolerance" : "iteration limit reached",
                  summary.outliers, null_basis.cols());
  summary.status = Status::Ok();
  return summary;
}

}  // namespace ldst
