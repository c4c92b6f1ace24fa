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
// A sighting whose stated sigma leaves the bias out (sigma < l_t d) was whitened by its white
// sigma alone: its m_i m_i^T is not subtracted, its bias still adds to s_t (and a warning says
// so). A tracker that estimates range_scale carries its bias in that parameter: none of its
// sightings enters here, and they are weighted by its range_noise_sigma_m when stated.

#include <algorithm>
#include <cmath>

#include <Eigen/LU>
#include <fmt/format.h>

#include "estimation/network_problem.hpp"

namespace ldst::network {
namespace {

bool EstimatesRangeScale(const TrackerBlock& tracker) {
  const std::vector<Param>& p = tracker.spec.params;
  return std::find(p.begin(), p.end(), Param::kRangeScale) != p.end();
}

}  // namespace

LinearityShare LinearityOf(const TrackerBlock& tracker, const Observation& o) {
  LinearityShare share;
  const double linearity = tracker.spec.lds.range_linearity;
  if (!(linearity > 0.0) || !(o.range_m > tracker.spec.lds.linearity_threshold_m)) return share;
  share.bias_m = linearity * o.range_m;
  // The reading is (1 +- l) times the true range: a sigma hypot(noise, l d) stated on the true
  // range d can be l * bias_m below l * reading.
  share.in_stated_sigma = o.sigma.range_m >= share.bias_m * (1.0 - 2.0 * linearity);
  share.estimated = EstimatesRangeScale(tracker);
  return share;
}

double WeightingRangeSigmaM(const TrackerBlock& tracker, const Observation& o) {
  const LinearityShare share = LinearityOf(tracker, o);
  if (!share.estimated || share.bias_m == 0.0 || !(tracker.spec.lds.range_noise_sigma_m > 0.0))
    return o.sigma.range_m;
  return std::min(tracker.spec.lds.range_noise_sigma_m, o.sigma.range_m);
}

std::vector<std::string> LinearityWarnings(const Layout& layout) {
  std::vector<std::string> out;
  for (std::size_t t = 0; t < layout.trackers.size(); ++t) {
    const TrackerBlock& tracker = layout.trackers[t];
    int left_out = 0, beyond = 0;
    const Observation* example = nullptr;
    for (const SightingBlock& s : layout.sightings) {
      if (static_cast<std::size_t>(s.tracker) != t) continue;
      const LinearityShare share = LinearityOf(tracker, *s.observation);
      if (share.bias_m == 0.0 || share.estimated) continue;
      ++beyond;
      if (share.in_stated_sigma) continue;
      ++left_out;
      if (example == nullptr) example = s.observation;
    }
    if (left_out == 0) continue;
    out.push_back(fmt::format(
        "tracker {}: {} of its {} sighting(s) beyond {:g} m state a range sigma below its LDS "
        "linearity bound {:g} x range (e.g. {:.4g} m at {:.1f} m): the linearity is added to "
        "them as one shared bias, on top of the stated sigma taken as white",
        tracker.spec.tracker_id, left_out, beyond, tracker.spec.lds.linearity_threshold_m,
        tracker.spec.lds.range_linearity, example->sigma.range_m, example->range_m));
  }
  return out;
}

SystematicCorrection LinearityCorrection(const Layout& layout, const State& state,
                                         const Normal& normal, const Eigen::MatrixXd& gain_a,
                                         const std::vector<double>& weights) {
  const Eigen::Index p = layout.parameters;
  const std::size_t targets = layout.targets.size();
  const Eigen::Index trackers = static_cast<Eigen::Index>(layout.trackers.size());
  SystematicCorrection out;
  std::vector<TargetMatrix> v_inv;
  for (std::size_t j = 0; j < targets; ++j) {
    const Eigen::Index d = layout.targets[j].Dim();
    out.cov_x.push_back(TargetMatrix::Zero(d, d));
    v_inv.push_back(normal.v[j].isZero(0.0) ? TargetMatrix::Zero(d, d)
                                            : InverseOfTarget(normal.v[j]));
  }
  Eigen::MatrixXd white_a = Eigen::MatrixXd::Zero(p, p);
  Eigen::MatrixXd shared_a = Eigen::MatrixXd::Zero(p, trackers);  // column t: tracker t's bias
  // Per target, column t: the direct part of the target's response to tracker t's bias.
  std::vector<Eigen::MatrixXd> shared_u;
  for (const TargetBlock& target : layout.targets)
    shared_u.push_back(Eigen::MatrixXd::Zero(target.Dim(), trackers));
  Eigen::VectorXd b_a(p), delta_a(p);
  const std::vector<TargetLocator> locators = Locators(layout, state);
  for (std::size_t i = 0; i < layout.sightings.size(); ++i) {
    const SightingBlock& s = layout.sightings[i];
    const std::size_t j = static_cast<std::size_t>(s.target);
    const TrackerBlock& tracker = layout.trackers[static_cast<std::size_t>(s.tracker)];
    const LinearityShare share = LinearityOf(tracker, *s.observation);
    const double bias_m = share.bias_m;
    if (bias_m == 0.0 || share.estimated || weights[i] == 0.0 || normal.v[j].isZero(0.0)) continue;
    OffsetJacobians jac;
    SightingOffset(s, locators[static_cast<std::size_t>(s.tracker)], &jac);
    const Eigen::Vector3d q = weights[i] * bias_m * (s.whiten * jac.d_range);
    b_a.setZero();
    for (Eigen::Index c = 0; c < tracker.size(); ++c)
      b_a(tracker.offset + c) =
          (s.whiten * jac.d_params.col(Index(tracker.spec.params[static_cast<std::size_t>(c)])))
              .dot(q) *
          tracker.scale(c);
    // d residual / d [X_0; V] = [F, F dt] (network_layout.cpp).
    TargetVector b_x(layout.targets[j].Dim());
    b_x.head<3>() = -(s.whiten * s.n_R_e).transpose() * q;
    if (b_x.size() == 6) b_x.tail<3>() = s.dt_s * b_x.head<3>();
    const TargetVector u = v_inv[j] * b_x;
    b_a.noalias() -= normal.w[j] * u;
    delta_a.noalias() = gain_a * b_a;
    const TargetVector coupled = -v_inv[j] * (normal.w[j].transpose() * delta_a);
    if (share.in_stated_sigma) {  // the fit already counted it as white: take that out
      white_a.noalias() += delta_a * delta_a.transpose();
      out.cov_x[j] -= u * u.transpose() + u * coupled.transpose() + coupled * u.transpose();
    }
    shared_a.col(s.tracker) += delta_a;
    shared_u[j].col(s.tracker) += u;
  }
  out.cov_a = shared_a * shared_a.transpose() - white_a;
  for (std::size_t j = 0; j < targets; ++j) {
    if (normal.v[j].isZero(0.0)) continue;
    const Eigen::MatrixXd coupled = -v_inv[j] * (normal.w[j].transpose() * shared_a);
    out.cov_x[j] += shared_u[j] * shared_u[j].transpose() + shared_u[j] * coupled.transpose() +
                    coupled * shared_u[j].transpose();
  }
  return out;
}

}  // namespace ldst::network
