#include "estimation/recursive_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "model/positioning.hpp"

namespace ldst {

void SetGaussMarkov(Param p, const ErrorProcessModel& model, RecursiveOptions* options) {
  const double tau = model.correlation_time_s;
  options->gauss_markov_tau_s(Index(p)) = tau;
  options->random_walk_psd(Index(p)) = tau > 0.0 ? 2.0 * model.sigma * model.sigma / tau : 0.0;
  options->prior_sigma(Index(p)) = model.sigma;
}

bool RecursiveOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& text) {
    if (error) *error = text;
    return false;
  };
  const std::vector<Param> selected = params.empty() ? DefaultParams(model) : params;
  for (Param p : selected) {
    const int i = Index(p);
    if (!(prior_sigma(i) > 0.0) || !std::isfinite(prior_sigma(i)))
      return fail("prior_sigma of " + std::string(ParamName(p)) + " must be finite and > 0");
    if (!(random_walk_psd(i) >= 0.0)) return fail("random_walk_psd must be >= 0");
    if (!(gauss_markov_tau_s(i) >= 0.0)) return fail("gauss_markov_tau_s must be >= 0");
  }
  if (!initial.allFinite()) return fail("initial must be finite");
  if (!(gate_chi2 > 0.0)) return fail("gate_chi2 must be > 0");
  if (iterations_per_update < 1) return fail("iterations_per_update must be >= 1");
  return true;
}

Result<RecursiveEstimator> RecursiveEstimator::Create(const RecursiveOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return InvalidArgument("recursive options: " + error);
  return RecursiveEstimator(options);
}

RecursiveEstimator::RecursiveEstimator(RecursiveOptions options) : options_(std::move(options)) {
  if (options_.params.empty()) options_.params = DefaultParams(options_.model);
  const Eigen::Index k = static_cast<Eigen::Index>(options_.params.size());
  x_.resize(k);
  p_ = Eigen::MatrixXd::Zero(k, k);
  for (Eigen::Index c = 0; c < k; ++c) {
    const int i = Index(options_.params[static_cast<std::size_t>(c)]);
    x_(c) = options_.initial(i);
    p_(c, c) = options_.prior_sigma(i) * options_.prior_sigma(i);
  }
}

void RecursiveEstimator::Predict(double dt_s) {
  if (dt_s <= 0.0) return;
  for (Eigen::Index c = 0; c < x_.size(); ++c) {
    const int i = Index(options_.params[static_cast<std::size_t>(c)]);
    const double q = options_.random_walk_psd(i);
    const double tau = options_.gauss_markov_tau_s(i);
    if (tau > 0.0) {
      const double phi = std::exp(-dt_s / tau);
      x_(c) *= phi;
      p_.row(c) *= phi;
      p_.col(c) *= phi;
      p_(c, c) += q * tau / 2.0 * (1.0 - phi * phi);
    } else {
      p_(c, c) += q * dt_s;
    }
  }
}

Result<RecursiveEstimator::UpdateOutcome> RecursiveEstimator::Update(
    const ReferenceSighting& sighting) {
  if (Status valid = ValidateObservation(sighting.observation); !valid.ok()) return valid;
  const double t = sighting.observation.stamp_s;
  if (started_) Predict(t - stamp_s_);
  if (!started_ || t > stamp_s_) stamp_s_ = t;
  started_ = true;

  const Eigen::Index k = x_.size();
  auto full = [&](const Eigen::VectorXd& x) {
    ParamVector theta = options_.initial;
    for (Eigen::Index c = 0; c < k; ++c)
      theta(Index(options_.params[static_cast<std::size_t>(c)])) = x(c);
    return theta;
  };
  // Iterated EKF: relinearise about the updated state, keeping the prior x_, p_.
  Eigen::VectorXd x_iter = x_;
  Eigen::MatrixXd gain;
  Eigen::Matrix<double, 3, Eigen::Dynamic> h(3, k);
  Eigen::Matrix3d noise = Eigen::Matrix3d::Zero(), innovation_cov = Eigen::Matrix3d::Identity();
  Eigen::Vector3d innovation = Eigen::Vector3d::Zero();
  for (int it = 0; it < options_.iterations_per_update; ++it) {
    const SightingResidualModel model = EvaluateSighting(sighting, TargetLocator(full(x_iter)));
    for (Eigen::Index c = 0; c < k; ++c)
      h.col(c) = model.jacobians.d_params.col(Index(options_.params[static_cast<std::size_t>(c)]));
    noise = model.noise_covariance_m2;
    // Predicted measurement is 0; r(x) ~ r(x_iter) + H (x - x_iter).
    innovation = -(model.residual_enu_m + h * (x_ - x_iter));
    innovation_cov = h * p_ * h.transpose() + noise;
    gain = p_ * h.transpose() * innovation_cov.inverse();
    x_iter = x_ + gain * innovation;
  }
  UpdateOutcome outcome;
  outcome.innovation_enu_m = innovation;
  outcome.chi2 = innovation.dot(innovation_cov.ldlt().solve(innovation));
  if (outcome.chi2 > options_.gate_chi2) {
    ++rejected_;
    return outcome;
  }
  x_ = x_iter;
  const Eigen::MatrixXd i_kh = Eigen::MatrixXd::Identity(k, k) - gain * h;
  p_ = i_kh * p_ * i_kh.transpose() + gain * noise * gain.transpose();  // Joseph form
  ++updates_;
  outcome.applied = true;
  return outcome;
}

ParamVector RecursiveEstimator::estimate() const {
  ParamVector theta = options_.initial;
  for (Eigen::Index c = 0; c < x_.size(); ++c)
    theta(Index(options_.params[static_cast<std::size_t>(c)])) = x_(c);
  return theta;
}

ParamMatrix RecursiveEstimator::covariance() const {
  ParamMatrix cov = ParamMatrix::Zero();
  for (Eigen::Index r = 0; r < x_.size(); ++r)
    for (Eigen::Index c = 0; c < x_.size(); ++c)
      cov(Index(options_.params[static_cast<std::size_t>(r)]),
          Index(options_.params[static_cast<std::size_t>(c)])) = p_(r, c);
  return cov;
}

EstimationSummary RecursiveEstimator::Summary() const {
  EstimationSummary summary;
  summary.estimator = "recursive";
  summary.model = options_.model;
  summary.estimated = options_.params;
  summary.estimate = estimate();
  summary.covariance = covariance();
  summary.sightings_used = updates_;
  summary.outliers = rejected_;
  summary.iterations = updates_;
  summary.termination = Termination::kConverged;
  summary.message =
      std::to_string(updates_) + " update(s), " + std::to_string(rejected_) + " gated out";
  // Observability from the filter, in the batch estimator's terms: a direction (prior-scaled)
  // is determined when its information reaches 10, i.e. its sigma is a tenth of the prior's.
  ObservabilityReport& report = summary.observability;
  report.parameters = static_cast<int>(x_.size());
  Eigen::VectorXd scale(x_.size());
  for (Eigen::Index c = 0; c < x_.size(); ++c)
    scale(c) = options_.prior_sigma(Index(options_.params[static_cast<std::size_t>(c)]));
  const Eigen::MatrixXd scaled =
      scale.cwiseInverse().asDiagonal() * p_ * scale.cwiseInverse().asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled);
  for (Eigen::Index c = x_.size() - 1; c >= 0; --c) {
    const double variance_ratio = eigen.eigenvalues()(c);
    // Information relative to the prior, as a singular value: sqrt(1/ratio - 1).
    const double information =
        std::sqrt(std::max(0.0, 1.0 / std::max(variance_ratio, 1e-300) - 1.0));
    report.singular_values.push_back(information);
    if (information >= 10.0) {
      ++report.rank;
      continue;
    }
    Eigen::VectorXd physical = scale.asDiagonal() * eigen.eigenvectors().col(c);
    physical /= physical.norm();
    ParamCombination combination;
    combination.singular_value = information;
    for (Eigen::Index i = 0; i < x_.size(); ++i)
      if (std::abs(physical(i)) >= 0.01)
        combination.terms.emplace_back(options_.params[static_cast<std::size_t>(i)], physical(i));
    std::sort(combination.terms.begin(), combination.terms.end(),
              [](const auto& a, const auto& b) { return std::abs(a.second) > std::abs(b.second); });
    report.undetermined.push_back(combination);
  }
  std::sort(report.singular_values.begin(), report.singular_values.end(), std::greater<>());
  report.numerical_rank = report.rank;
  summary.status = Status::Ok();
  return summary;
}

}  // namespace ldst
