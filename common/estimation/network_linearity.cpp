// The trackers' LDS linearity biases in the network covariances (network_problem.hpp,
// docs/model.md 11.5). A sighting beyond its tracker's linearity threshold carries the range
// error l_t * d with one fraction l_t per tracker (|l_t| <= range_linearity, taken as 1 sigma
// as section 2.4 does). The fit whitens it as if it were white (it is inside the stated range
// sigma); the covariance of the resulting estimate is the sandwich
//   H^-1 (sum_i J_i^T L_i^-1 Sigma_white,i L_i^-T J_i + prior) H^-1 + sum_t s_t s_t^T
// with s_t the response of the estimate to tracker t's bias at 1 sigma. Because the fit's
// whitening makes L^-1 Sigma_stated L^-T = I, this is H^-1 - sum_i m_i m_i^T + sum_t s_t s_t^T
// with m_i the response to sighting i's bias alone and s_t = sum over t's sightings of m_i.
// Every response is one Schur back-substitution: d_a = K (b_a - W_j V_j^-1 b_x),
// d_x_k = V_k^-1 b_x,k + D_k d_a with D_k = -V_k^-1 W_k^T.

#include <algorithm>

#include <Eigen/LU>

#include "estimation/network_problem.hpp"

namespace ldst::network {
namespace {

// The bias of sighting s at one sigma (m along the beam), 0 when its tracker states none.
double LinearityBiasM(const TrackerBlock& tracker, const Observation& o) {
  const double linearity = tracker.spec.range_linearity;
  if (!(linearity > 0.0) || !(o.range_m > tracker.spec.linearity_threshold_m)) return 0.0;
  // Never more than the stated sigma: the white share that remains is >= 0.
  return std::min(linearity * o.range_m, o.sigma.range_m);
}

}  // namespace

SystematicCorrection LinearityCorrection(const Layout& layout, const State& state,
                                         const Normal& normal, const Eigen::MatrixXd& gain_a,
                                         const std::vector<double>& weights) {
  const Eigen::Index p = layout.parameters;
  const std::size_t targets = layout.targets.size();
  const Eigen::Index trackers = static_cast<Eigen::Index>(layout.trackers.size());
  SystematicCorrection out;
  out.cov_x.assign(targets, Eigen::Matrix3d::Zero());
  std::vector<Eigen::Matrix3d> v_inv(targets, Eigen::Matrix3d::Zero());
  for (std::size_t j = 0; j < targets; ++j)
    if (!normal.v[j].isZero(0.0)) v_inv[j] = normal.v[j].inverse();
  Eigen::MatrixXd white_a = Eigen::MatrixXd::Zero(p, p);
  Eigen::MatrixXd shared_a = Eigen::MatrixXd::Zero(p, trackers);  // column t: tracker t's bias
  // Per target, column t: the direct part of the target's response to tracker t's bias.
  std::vector<Eigen::Matrix3Xd> shared_u(targets, Eigen::Matrix3Xd::Zero(3, trackers));
  Eigen::VectorXd b_a(p), delta_a(p);
  const std::vector<TargetLocator> locators = Locators(layout, state);
  for (std::size_t i = 0; i < layout.sightings.size(); ++i) {
    const SightingBlock& s = layout.sightings[i];
    const std::size_t j = static_cast<std::size_t>(s.target);
    const TrackerBlock& tracker = layout.trackers[static_cast<std::size_t>(s.tracker)];
    const double bias_m = LinearityBiasM(tracker, *s.observation);
    if (bias_m == 0.0 || weights[i] == 0.0 || normal.v[j].isZero(0.0)) continue;
    OffsetJacobians jac;
    locators[static_cast<std::size_t>(s.tracker)].OffsetEnu(s.observation->attitude,
                                                            s.observation->range_m, &jac);
    const Eigen::Vector3d q = weights[i] * bias_m * (s.whiten * jac.d_range);
    b_a.setZero();
    for (Eigen::Index c = 0; c < tracker.size(); ++c)
      b_a(tracker.offset + c) =
          (s.whiten * jac.d_params.col(Index(tracker.spec.params[static_cast<std::size_t>(c)])))
              .dot(q) *
          tracker.scale(c);
    const Eigen::Vector3d b_x = -(s.whiten * s.n_R_e).transpose() * q;
    const Eigen::Vector3d u = v_inv[j] * b_x;
    b_a.noalias() -= normal.w[j] * u;
    delta_a.noalias() = gain_a * b_a;
    const Eigen::Vector3d coupled = -v_inv[j] * (normal.w[j].transpose() * delta_a);
    white_a.noalias() += delta_a * delta_a.transpose();
    out.cov_x[j] -= u * u.transpose() + u * coupled.transpose() + coupled * u.transpose();
    shared_a.col(s.tracker) += delta_a;
    shared_u[j].col(s.tracker) += u;
  }
  out.cov_a = shared_a * shared_a.transpose() - white_a;
  for (std::size_t j = 0; j < targets; ++j) {
    if (normal.v[j].isZero(0.0)) continue;
    const Eigen::Matrix3Xd coupled = -v_inv[j] * (normal.w[j].transpose() * shared_a);
    out.cov_x[j] += shared_u[j] * shared_u[j].transpose() + shared_u[j] * coupled.transpose() +
                    coupled * shared_u[j].transpose();
  }
  return out;
}

}  // namespace ldst::network
