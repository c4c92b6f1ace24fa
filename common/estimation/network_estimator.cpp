#include "estimation/network_estimator.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <fmt/format.h>

#include "estimation/network_problem.hpp"

namespace ldst {
namespace {

using network::Layout;
using network::Normal;
using network::State;

// The determined (P x r) and held (P x g) bases of the reduced information, and the report.
struct Split {
  Eigen::MatrixXd determined, held;
};
Split SplitObservability(const Eigen::MatrixXd& reduced, double threshold,
                         NetworkObservability* report) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(reduced);
  const Eigen::Index p = reduced.rows();
  std::vector<Eigen::Index> determined, held;
  report->parameters = static_cast<int>(p);
  report->singular_values.clear();
  for (Eigen::Index i = p - 1; i >= 0; --i) {  // descending
    const double s = std::sqrt(std::max(0.0, eigen.eigenvalues()(i)));
    report->singular_values.push_back(s);
    (s >= threshold ? determined : held).push_back(i);
  }
  report->rank = static_cast<int>(determined.size());
  report->condition_number =
      determined.empty()
          ? 0.0
          : report->singular_values.front() / report->singular_values[determined.size() - 1];
  Split split{Eigen::MatrixXd(p, static_cast<Eigen::Index>(determined.size())),
              Eigen::MatrixXd(p, static_cast<Eigen::Index>(held.size()))};
  for (std::size_t c = 0; c < determined.size(); ++c)
    split.determined.col(static_cast<Eigen::Index>(c)) = eigen.eigenvectors().col(determined[c]);
  for (std::size_t c = 0; c < held.size(); ++c)
    split.held.col(static_cast<Eigen::Index>(c)) = eigen.eigenvectors().col(held[c]);
  return split;
}

// 0.5 * (weighted chi2 + reference priors + tracker prior) at a state, residuals only; each
// sighting's chi2 into `chi2`.
double CostAt(const Layout& layout, const State& state, const std::vector<double>& weights,
              std::vector<double>* chi2) {
  const std::vector<Eigen::Vector3d> e = network::WhitenedResiduals(layout, state);
  chi2->resize(e.size());
  double cost = 0.5 * state.a.squaredNorm();
  for (std::size_t i = 0; i < e.size(); ++i) {
    (*chi2)[i] = e[i].squaredNorm();
    cost += 0.5 * weights[i] * (*chi2)[i];
  }
  for (std::size_t j = 0; j < layout.targets.size(); ++j) {
    const network::TargetBlock& t = layout.targets[j];
    if (t.is_reference)
      cost +=
          0.5 * (state.x[j] - t.prior_ecef_m).squaredNorm() / (t.prior_sigma_m * t.prior_sigma_m);
  }
  return cost;
}

// One damped step: Schur complement on the target blocks, back-substitution.
State DampedStep(const Normal& n, const Eigen::MatrixXd& basis, const State& state, double lambda) {
  const Eigen::Index r = basis.cols();
  Eigen::MatrixXd s = basis.transpose() * n.u * basis + Eigen::MatrixXd::Identity(r, r);
  Eigen::VectorXd rhs = -(basis.transpose() * (n.g_a + state.a));
  s.diagonal() *= 1.0 + lambda;
  std::vector<network::TargetMatrix> v_inv(n.v.size());
  std::vector<Eigen::MatrixXd> wb(n.v.size());
  for (std::size_t j = 0; j < n.v.size(); ++j) {
    network::TargetMatrix v = n.v[j];
    if (v.isZero(0.0)) continue;
    v.diagonal() *= 1.0 + lambda;
    v_inv[j] = network::InverseOfTarget(v);
    wb[j] = basis.transpose() * n.w[j];
    s.noalias() -= wb[j] * v_inv[j] * wb[j].transpose();
    rhs.noalias() += wb[j] * (v_inv[j] * n.g_x[j]);
  }
  const Eigen::VectorXd dc = r > 0 ? Eigen::VectorXd(s.ldlt().solve(rhs)) : Eigen::VectorXd(0);
  State next = state;
  next.a += basis * dc;
  for (std::size_t j = 0; j < n.v.size(); ++j) {
    if (n.v[j].isZero(0.0)) continue;
    network::TargetVector b = -n.g_x[j];
    if (r > 0) b.noalias() -= wb[j].transpose() * dc;
    const network::TargetVector step = v_inv[j] * b;
    next.x[j] += step.head<3>();
    if (step.size() == 6) next.v[j] += step.tail<3>();
  }
  return next;
}

// Norm of a step: prior-scaled parameters, metres of positions, m/s of velocities.
double StepNorm(const State& a, const State& b) {
  double sq = (a.a - b.a).squaredNorm();
  for (std::size_t j = 0; j < a.x.size(); ++j)
    sq += (a.x[j] - b.x[j]).squaredNorm() + (a.v[j] - b.v[j]).squaredNorm();
  return std::sqrt(sq);
}

// How a Levenberg-Marquardt stage ended.
enum class Stop {
  kConverged,  ///< a step (accepted or rejected) shorter than the tolerance at low damping
  kIterationLimit,
  kStalled,  ///< no descent at any damping tried while the step was still above the tolerance
};

// A step shorter than the tolerance (accepted, or rejected: "at the minimum to rounding") means
// convergence only while the damping is low: under heavy damping every step is short, whether
// or not the state is optimal.
constexpr double kLowDamping = 1e-3;

// Levenberg-Marquardt in the determined subspace; robust weights (when loss != kNone) are
// refreshed from each accepted state's residuals.
Stop Solve(const Layout& layout, const NetworkOptions& options, const Eigen::MatrixXd& basis,
           RobustLoss loss, const std::vector<double>& base_weights, double tolerance, State* state,
           int* iterations) {
  double lambda = options.initial_lambda;
  std::vector<double> chi2, next_chi2;
  if (loss != RobustLoss::kNone) CostAt(layout, *state, base_weights, &chi2);
  for (int it = 0; it < options.max_iterations; ++it) {
    ++*iterations;
    std::vector<double> weights = base_weights;
    if (loss != RobustLoss::kNone)
      for (std::size_t i = 0; i < weights.size(); ++i)
        weights[i] *= RobustWeight(loss, chi2[i], options.loss_scale);
    const Normal n = network::BuildNormal(layout, *state, weights);
    const double cost = n.cost + 0.5 * state->a.squaredNorm();
    bool accepted = false;
    for (int attempt = 0; attempt < 12 && !accepted; ++attempt) {
      State next = DampedStep(n, basis, *state, lambda);
      const double step = StepNorm(next, *state);
      if (CostAt(layout, next, weights, &next_chi2) <= cost) {
        *state = std::move(next);
        chi2.swap(next_chi2);
        const bool low_damping = lambda <= kLowDamping;
        lambda = std::max(lambda / 10.0, 1e-12);
        accepted = true;
        if (step < tolerance && low_damping) return Stop::kConverged;
      } else {
        if (step < tolerance && lambda <= kLowDamping) return Stop::kConverged;
        lambda = std::max(lambda * 10.0, 1e-6);
      }
    }
    if (!accepted) return Stop::kStalled;
  }
  return Stop::kIterationLimit;
}

const char* StopText(Stop stop) {
  switch (stop) {
    case Stop::kConverged:
      return "step below tolerance";
    case Stop::kIterationLimit:
      return "iteration limit reached";
    case Stop::kStalled:
      return "no descent at any damping tried (step still above tolerance)";
  }
  return "?";
}

}  // namespace

bool NetworkOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* text) {
    if (error) *error = text;
    return false;
  };
  if (!(loss_scale > 0.0) || !std::isfinite(loss_scale)) return fail("loss_scale must be > 0");
  if (!(outlier_chi2 > 0.0)) return fail("outlier_chi2 must be > 0");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(step_tolerance > 0.0)) return fail("step_tolerance must be > 0");
  if (!(determined_threshold > 0.0)) return fail("determined_threshold must be > 0");
  if (!(initial_lambda >= 0.0)) return fail("initial_lambda must be >= 0");
  return true;
}

NetworkSolution EstimateNetwork(const NetworkProblem& problem, const NetworkOptions& options) {
  NetworkSolution solution;
  auto fail = [&solution](Status status) {
    solution.status = std::move(status);
    solution.message = solution.status.message();
    return solution;
  };
  std::string error;
  if (!options.IsValid(&error)) return fail(InvalidArgument("network options: " + error));
  State state;
  Result<Layout> built = network::BuildLayout(problem, &state);
  if (!built.ok()) return fail(built.status());
  const Layout& layout = *built;

  // Observability at the start, where the whitening is also evaluated.
  std::vector<double> weights(layout.sightings.size(), 1.0);
  const Normal start = network::BuildNormal(layout, state, weights);
  solution.initial_cost = start.cost;
  Split split = SplitObservability(network::ReducedInformation(start), options.determined_threshold,
                                   &solution.observability);

  const double tol = options.step_tolerance;
  Stop stop = Solve(layout, options, split.determined, RobustLoss::kNone, weights, tol, &state,
                    &solution.iterations);
  std::vector<Eigen::Vector3d> e = network::WhitenedResiduals(layout, state);
  const bool suspect = std::any_of(e.begin(), e.end(), [&](const Eigen::Vector3d& r) {
    return r.squaredNorm() > options.outlier_chi2;
  });
  if (suspect && options.loss != RobustLoss::kNone) {
    // The robust stage only sorts the sightings; the refit on the inliers is the estimate.
    Solve(layout, options, split.determined, options.loss, weights, std::max(tol, 1e-4), &state,
          &solution.iterations);
    e = network::WhitenedResiduals(layout, state);
    for (std::size_t i = 0; i < e.size(); ++i)
      if (e[i].squaredNorm() > options.outlier_chi2) weights[i] = 0.0;
    // The excluded sightings took their information with them: the determined and held
    // directions are those of the inliers, at the state the refit starts from.
    split = SplitObservability(
        network::ReducedInformation(network::BuildNormal(layout, state, weights)),
        options.determined_threshold, &solution.observability);
    stop = Solve(layout, options, split.determined, RobustLoss::kNone, weights, tol, &state,
                 &solution.iterations);
  }
  solution.observability.undetermined =
      network::NameGauge(layout, state, split.held,
                         network::ReducedInformation(network::BuildNormal(layout, state, weights)));
  const bool converged = stop == Stop::kConverged;
  solution.termination = converged ? Termination::kConverged : Termination::kMaxIterations;
  network::FillSolution(layout, state, split.determined, split.held, weights, start.chi2,
                        options.determined_threshold, &solution);
  solution.warnings = layout.warnings;
  solution.message = fmt::format(
      "{}; {} outlier(s) excluded; {} undetermined direction(s) held at the prior; {} target(s) "
      "constrain nothing",
      StopText(stop), solution.outliers.size(), split.held.cols(),
      solution.unconstraining_targets.size());
  solution.status = Status::Ok();
  return solution;
}

}  // namespace ldst
