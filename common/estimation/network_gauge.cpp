// Naming the directions the network data cannot see (docs/model.md section 11.4).
//
// A candidate motion is a small rotation of every target about an axis through a point X_c
// (a baseline between two trackers, or the vertical/east/north axis through one tracker). It
// leaves every residual unchanged when each tracker's parameters can turn its beams by the same
// rotation and the tracker itself sits on the axis. The parameter change that turns tracker t's
// beams best is a least-squares fit over its sightings:
//   delta_a_t = argmin sum_i | G_i delta_a_t - W_i n_R_e (u x (X_j - X_c)) |^2
// and the candidate is a gauge direction when at least 90 % of it lies in the held subspace.

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <fmt/format.h>

#include "estimation/network_problem.hpp"

namespace ldst::network {
namespace {

struct Candidate {
  std::string description;
  Eigen::Vector3d axis_ecef;     ///< unit
  Eigen::Vector3d point_ecef_m;  ///< a point on the axis
};

std::vector<Candidate> Candidates(const Layout& layout) {
  std::vector<Candidate> out;
  const auto& trk = layout.trackers;
  for (std::size_t a = 0; a < trk.size(); ++a)
    for (std::size_t b = a + 1; b < trk.size(); ++b) {
      if (trk[a].sightings == 0 || trk[b].sightings == 0) continue;
      const Eigen::Vector3d baseline = trk[b].mean_observer_ecef_m - trk[a].mean_observer_ecef_m;
      if (baseline.norm() < 1.0) continue;
      out.push_back({fmt::format("common rotation about the baseline {}\u2013{}",
                                 trk[a].spec.tracker_id, trk[b].spec.tracker_id),
                     baseline.normalized(), trk[a].mean_observer_ecef_m});
    }
  static const char* const kAxisNames[3] = {"east", "north", "vertical"};
  for (const TrackerBlock& t : trk) {
    if (t.sightings == 0) continue;
    const Eigen::Matrix3d e_R_n =
        geo::LocalEnu(geo::GeodeticFromEcef(t.mean_observer_ecef_m)).e_R_n();
    for (int axis = 2; axis >= 0; --axis)
      out.push_back({fmt::format("common rotation about the {} axis through {}", kAxisNames[axis],
                                 t.spec.tracker_id),
                     e_R_n.col(axis), t.mean_observer_ecef_m});
  }
  return out;
}

// Whitened, prior-scaled Jacobians of every sighting's residual by its tracker's parameters.
std::vector<Eigen::MatrixXd> SightingJacobians(const Layout& layout, const State& state) {
  const std::vector<TargetLocator> locators = Locators(layout, state);
  std::vector<Eigen::MatrixXd> g(layout.sightings.size());
  for (std::size_t i = 0; i < g.size(); ++i) {
    const SightingBlock& s = layout.sightings[i];
    const TrackerBlock& tracker = layout.trackers[static_cast<std::size_t>(s.tracker)];
    OffsetJacobians jac;
    SightingOffset(s, locators[static_cast<std::size_t>(s.tracker)], &jac);
    g[i].resize(3, tracker.size());
    for (Eigen::Index c = 0; c < tracker.size(); ++c)
      g[i].col(c) = jac.d_params.col(Index(tracker.spec.params[static_cast<std::size_t>(c)])) *
                    tracker.scale(c);
    g[i] = s.whiten * g[i];
  }
  return g;
}

// The parameter direction (scaled coordinates, unit norm) that imitates the candidate motion.
Eigen::VectorXd Imitate(const Layout& layout, const State& state,
                        const std::vector<Eigen::MatrixXd>& g, const Candidate& c) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(layout.parameters);
  for (std::size_t t = 0; t < layout.trackers.size(); ++t) {
    const TrackerBlock& tracker = layout.trackers[t];
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(tracker.size(), tracker.size());
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(tracker.size());
    for (std::size_t i = 0; i < g.size(); ++i) {
      const SightingBlock& s = layout.sightings[i];
      if (static_cast<std::size_t>(s.tracker) != t) continue;
      const Eigen::Vector3d moved =
          s.whiten * s.n_R_e * c.axis_ecef.cross(PositionAt(state, s) - c.point_ecef_m);
      normal.noalias() += g[i].transpose() * g[i];
      rhs.noalias() += g[i].transpose() * moved;
    }
    if (normal.isZero(0.0)) continue;
    v.segment(tracker.offset, tracker.size()) = normal.completeOrthogonalDecomposition().solve(rhs);
  }
  const double norm = v.norm();
  return norm > 0.0 ? Eigen::VectorXd(v / norm) : v;
}

NetworkGauge Describe(const Layout& layout, const Eigen::VectorXd& v,
                      const Eigen::MatrixXd& information, std::string description) {
  NetworkGauge gauge;
  gauge.singular_value = std::sqrt(std::max(0.0, v.dot(information * v)));
  Eigen::VectorXd physical(layout.parameters);
  for (const TrackerBlock& t : layout.trackers)
    physical.segment(t.offset, t.size()) = t.scale.cwiseProduct(v.segment(t.offset, t.size()));
  physical /= physical.norm();
  if (physical.cwiseAbs().maxCoeff() == -physical.minCoeff()) physical = -physical;
  for (const TrackerBlock& t : layout.trackers)
    for (Eigen::Index c = 0; c < t.size(); ++c)
      if (std::abs(physical(t.offset + c)) >= 0.01)
        gauge.terms.push_back({t.spec.tracker_id, t.spec.params[static_cast<std::size_t>(c)],
                               physical(t.offset + c)});
  std::sort(gauge.terms.begin(), gauge.terms.end(), [](const auto& a, const auto& b) {
    return std::abs(a.coefficient) > std::abs(b.coefficient);
  });
  if (description.empty()) {
    for (const NetworkTerm& term : gauge.terms)
      description += fmt::format("{}{:.3f}*{}.{}", description.empty() ? "" : " + ",
                                 term.coefficient, term.tracker_id, ParamName(term.param));
  }
  gauge.description = std::move(description);
  return gauge;
}

// Orthonormal basis of the columns of m, keeping `keep` directions.
Eigen::MatrixXd Orthonormal(const Eigen::MatrixXd& m, Eigen::Index keep) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinU);
  return svd.matrixU().leftCols(keep);
}

}  // namespace

std::vector<NetworkGauge> NameGauge(const Layout& layout, const State& state,
                                    const Eigen::MatrixXd& null_basis,
                                    const Eigen::MatrixXd& reduced_information) {
  std::vector<NetworkGauge> gauges;
  if (null_basis.cols() == 0) return gauges;
  const std::vector<Eigen::MatrixXd> g = SightingJacobians(layout, state);
  Eigen::MatrixXd remaining = null_basis;
  for (const Candidate& candidate : Candidates(layout)) {
    if (remaining.cols() == 0) break;
    const Eigen::VectorXd v = Imitate(layout, state, g, candidate);
    if (v.norm() == 0.0) continue;
    const Eigen::VectorXd inside = remaining * (remaining.transpose() * v);
    if (inside.norm() < 0.9) continue;
    const Eigen::VectorXd q = inside.normalized();
    gauges.push_back(Describe(layout, q, reduced_information, candidate.description));
    remaining = remaining.cols() == 1 ? Eigen::MatrixXd(layout.parameters, 0)
                                      : Orthonormal(remaining - q * (q.transpose() * remaining),
                                                    remaining.cols() - 1);
  }
  for (Eigen::Index c = 0; c < remaining.cols(); ++c)
    gauges.push_back(Describe(layout, remaining.col(c), reduced_information, ""));
  return gauges;
}

}  // namespace ldst::network
