// The network estimator's answer from its final state: covariances of every tracker and target,
// per-tracker summaries, sighting fits, targets that constrain nothing (network_problem.hpp).

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <fmt/format.h>

#include "estimation/network_problem.hpp"
#include "estimation/observability.hpp"
#include "geodesy/geodesy.hpp"

namespace ldst::network {
namespace {

// A matrix J with J^T J = m (m symmetric positive semi-definite).
Eigen::MatrixXd SquareRoot(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(m);
  const Eigen::VectorXd root = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return root.asDiagonal() * eigen.eigenvectors().transpose();
}

EstimationSummary TrackerSummary(const Layout& layout, std::size_t t, const State& state,
                                 const Eigen::MatrixXd& cov_a, const Normal& final_normal,
                                 const std::vector<double>& start_chi2,
                                 const std::vector<double>& weights, double threshold) {
  const TrackerBlock& tracker = layout.trackers[t];
  EstimationSummary s;
  s.estimator = "network";
  s.model = tracker.spec.model;
  s.estimated = tracker.spec.params;
  s.estimate = TrackerTheta(tracker, state.a);
  const Eigen::Index o = tracker.offset, k = tracker.size();
  const Eigen::MatrixXd block = cov_a.block(o, o, k, k);
  const Eigen::MatrixXd physical = tracker.scale.asDiagonal() * block * tracker.scale.asDiagonal();
  for (Eigen::Index r = 0; r < k; ++r)
    for (Eigen::Index c = 0; c < k; ++c)
      s.covariance(Index(tracker.spec.params[static_cast<std::size_t>(r)]),
                   Index(tracker.spec.params[static_cast<std::size_t>(c)])) = physical(r, c);
  // This tracker's marginal information from the data: inverse covariance minus the prior.
  const Eigen::MatrixXd info = Eigen::MatrixXd(block.inverse()) - Eigen::MatrixXd::Identity(k, k);
  s.observability = AnalyseObservability(SquareRoot(0.5 * (info + info.transpose())) *
                                             tracker.scale.cwiseInverse().asDiagonal(),
                                         tracker.spec.params, tracker.scale, threshold)
                        .report;
  for (std::size_t i = 0; i < layout.sightings.size(); ++i) {
    const SightingBlock& b = layout.sightings[i];
    if (static_cast<std::size_t>(b.tracker) != t) continue;
    SightingFit fit;
    fit.source_index = b.source_index;
    fit.stamp_s = b.observation->stamp_s;
    fit.reference_id = layout.targets[static_cast<std::size_t>(b.target)].Label();
    fit.chi2 = final_normal.chi2[i];
    fit.residual_enu_m = final_normal.residual_enu_m[i];
    fit.weight = weights[i];
    fit.outlier = weights[i] == 0.0;
    s.initial_cost += 0.5 * start_chi2[i];
    if (fit.outlier)
      ++s.outliers;
    else
      s.final_cost += 0.5 * fit.chi2;
    s.sightings.push_back(std::move(fit));
  }
  s.sightings_used = static_cast<int>(s.sightings.size()) - s.outliers;
  s.status = tracker.sightings > 0
                 ? Status::Ok()
                 : FailedPrecondition(fmt::format("tracker {} has no sightings of common targets "
                                                  "or reference points",
                                                  tracker.spec.tracker_id));
  s.termination = Termination::kConverged;
  s.message = fmt::format("network estimate over {} tracker(s); {} sighting(s) of this tracker",
                          layout.trackers.size(), s.sightings_used);
  return s;
}

NetworkTargetEstimate TargetEstimate(const Layout& layout, std::size_t j, const State& state,
                                     const Eigen::MatrixXd& cov_a,
                                     const Eigen::Matrix3d& systematic_cov_x, const Normal& n,
                                     const std::vector<double>& weights) {
  const TargetBlock& target = layout.targets[j];
  NetworkTargetEstimate est;
  est.target_id = target.target_id;
  est.is_reference = target.is_reference;
  est.epoch = target.epoch;
  est.ecef_m = state.x[j];
  est.geodetic = geo::GeodeticFromEcef(est.ecef_m);
  std::set<int> trackers;
  for (std::size_t i : target.sightings) {
    est.stamp_s += layout.sightings[i].observation->stamp_s;
    if (weights[i] == 0.0) continue;
    ++est.sightings;
    trackers.insert(layout.sightings[i].tracker);
  }
  est.stamp_s /= static_cast<double>(target.sightings.size());
  est.trackers = static_cast<int>(trackers.size());
  if (n.v[j].isZero(0.0)) {  // every sighting of it excluded
    est.covariance_ecef_m2.setConstant(std::numeric_limits<double>::quiet_NaN());
    est.covariance_enu_m2 = est.covariance_ecef_m2;
    est.constrains_trackers = false;
    return est;
  }
  const Eigen::Matrix3d v_inv = n.v[j].inverse();
  const Eigen::MatrixXd dx_da = -v_inv * n.w[j].transpose();  // 3 x P
  est.covariance_ecef_m2 = v_inv + dx_da * cov_a * dx_da.transpose() + systematic_cov_x;
  const Eigen::Matrix3d e_R_t =
      geo::EcefFromEnuRotation(est.geodetic.lat_deg, est.geodetic.lon_deg);
  est.covariance_enu_m2 = e_R_t.transpose() * est.covariance_ecef_m2 * e_R_t;
  // What this target tells about the trackers: its share of the reduced information.
  const Eigen::MatrixXd share = n.u_by_target[j] - n.w[j] * v_inv * n.w[j].transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (share + share.transpose()),
                                                       Eigen::EigenvaluesOnly);
  const double largest = eigen.eigenvalues().size() > 0 ? eigen.eigenvalues().maxCoeff() : 0.0;
  est.constrains_trackers = std::sqrt(std::max(0.0, largest)) >= 1.0;  // more than the prior
  return est;
}

}  // namespace

void FillSolution(const Layout& layout, const State& state, const Eigen::MatrixXd& determined,
                  const Eigen::MatrixXd& held, const std::vector<double>& weights,
                  const std::vector<double>& start_chi2, double threshold,
                  NetworkSolution* solution) {
  const Normal n = BuildNormal(layout, state, weights, /*per_target=*/true);
  solution->final_cost = n.cost;
  const Eigen::Index r = determined.cols();
  const Eigen::MatrixXd info_c =
      determined.transpose() * ReducedInformation(n) * determined + Eigen::MatrixXd::Identity(r, r);
  const Eigen::MatrixXd gain_a =
      determined * Eigen::MatrixXd(info_c.inverse()) * determined.transpose();
  // The trackers' shared LDS linearity biases (network_linearity.cpp).
  const SystematicCorrection linearity = LinearityCorrection(layout, state, n, gain_a, weights);
  const Eigen::MatrixXd cov_a = gain_a + held * held.transpose() + linearity.cov_a;
  for (std::size_t t = 0; t < layout.trackers.size(); ++t)
    solution->trackers.push_back(
        {layout.trackers[t].spec.tracker_id,
         TrackerSummary(layout, t, state, cov_a, n, start_chi2, weights, threshold)});
  for (std::size_t t = 0; t < solution->trackers.size(); ++t)
    solution->trackers[t].summary.iterations = solution->iterations;
  for (std::size_t j = 0; j < layout.targets.size(); ++j) {
    solution->targets.push_back(
        TargetEstimate(layout, j, state, cov_a, linearity.cov_x[j], n, weights));
    if (!solution->targets.back().constrains_trackers)
      solution->unconstraining_targets.push_back(layout.targets[j].Label());
  }
  std::sort(solution->targets.begin(), solution->targets.end(),
            [](const NetworkTargetEstimate& a, const NetworkTargetEstimate& b) {
              return std::tie(a.is_reference, a.target_id, a.epoch) <
                     std::tie(b.is_reference, b.target_id, b.epoch);
            });
  for (std::size_t i = 0; i < layout.sightings.size(); ++i) {
    const SightingBlock& b = layout.sightings[i];
    NetworkSightingFit fit;
    fit.source_index = b.source_index;
    fit.tracker_id = layout.trackers[static_cast<std::size_t>(b.tracker)].spec.tracker_id;
    fit.target_id = layout.targets[static_cast<std::size_t>(b.target)].Label();
    fit.stamp_s = b.observation->stamp_s;
    fit.chi2 = n.chi2[i];
    fit.residual_enu_m = n.residual_enu_m[i];
    fit.outlier = weights[i] == 0.0;
    if (fit.outlier) solution->outliers.push_back(b.source_index);
    solution->sightings.push_back(std::move(fit));
  }
}

}  // namespace ldst::network
