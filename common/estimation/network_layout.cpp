// The network problem in blocks and its normal equations (network_problem.hpp).

#include <cmath>
#include <map>
#include <unordered_map>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <fmt/format.h>

#include "estimation/network_problem.hpp"
#include "geodesy/geodesy.hpp"

namespace ldst::network {
namespace {

constexpr double kMinReferenceSigmaM = 1e-3;

Status AddTrackers(const NetworkProblem& problem, Layout* layout) {
  std::unordered_map<std::string, int> seen;
  for (const NetworkTrackerSpec& spec : problem.trackers) {
    if (spec.tracker_id.empty()) return InvalidArgument("trackers: a tracker_id is empty");
    if (!seen.emplace(spec.tracker_id, 0).second)
      return InvalidArgument(fmt::format("trackers: {} is given twice", spec.tracker_id));
    TrackerBlock block;
    block.spec = spec;
    if (block.spec.params.empty()) block.spec.params = DefaultParams(spec.model);
    if (!spec.prior_mean.allFinite())
      return InvalidArgument(fmt::format("tracker {}: prior_mean must be finite", spec.tracker_id));
    block.offset = layout->parameters;
    block.scale.resize(static_cast<Eigen::Index>(block.spec.params.size()));
    for (std::size_t c = 0; c < block.spec.params.size(); ++c) {
      const double sigma = spec.prior_sigma(Index(block.spec.params[c]));
      if (!(sigma > 0.0) || !std::isfinite(sigma))
        return InvalidArgument(fmt::format("tracker {}: prior_sigma of {} must be finite and > 0",
                                           spec.tracker_id, ParamName(block.spec.params[c])));
      block.scale(static_cast<Eigen::Index>(c)) = sigma;
    }
    layout->parameters += block.size();
    layout->trackers.push_back(std::move(block));
  }
  if (layout->trackers.empty()) return InvalidArgument("trackers: none given");
  return Status::Ok();
}

// The target key of a sighting: (id, epoch); InvalidArgument for ambiguous or unknown tags.
struct TargetKey {
  std::string id;
  bool is_reference = false;
  int epoch = 0;
};
Result<std::optional<TargetKey>> KeyOf(const NetworkProblem& problem, const Observation& o,
                                       const std::string& where) {
  const bool has_target = o.target_id && !o.target_id->empty();
  const bool has_reference = o.reference_id && !o.reference_id->empty();
  if (has_target && has_reference)
    return InvalidArgument(where + ": both target_id and reference_id are set");
  if (!has_target && !has_reference) return std::optional<TargetKey>{};
  TargetKey key{has_target ? *o.target_id : *o.reference_id, has_reference, 0};
  if (has_target) {
    auto moving = problem.moving_targets_epoch_s.find(key.id);
    if (moving != problem.moving_targets_epoch_s.end()) {
      if (!(moving->second > 0.0))
        return InvalidArgument(fmt::format("moving target {}: epoch_s must be > 0", key.id));
      key.epoch = static_cast<int>(std::lround(o.stamp_s / moving->second));
    }
  }
  return std::optional<TargetKey>{key};
}

}  // namespace

std::string TargetBlock::Label() const {
  return epoch == 0 ? target_id : fmt::format("{}@{}", target_id, epoch);
}

ParamVector TrackerTheta(const TrackerBlock& tracker, const Eigen::VectorXd& a) {
  ParamVector theta = tracker.spec.prior_mean;
  for (Eigen::Index c = 0; c < tracker.size(); ++c)
    theta(Index(tracker.spec.params[static_cast<std::size_t>(c)])) +=
        tracker.scale(c) * a(tracker.offset + c);
  return theta;
}

Result<Layout> BuildLayout(const NetworkProblem& problem, State* start) {
  Layout layout;
  if (Status s = AddTrackers(problem, &layout); !s.ok()) return s;
  std::unordered_map<std::string, int> tracker_index;
  for (std::size_t t = 0; t < layout.trackers.size(); ++t)
    tracker_index[layout.trackers[t].spec.tracker_id] = static_cast<int>(t);
  std::unordered_map<std::string, const ReferencePoint*> references;
  for (const ReferencePoint& r : problem.references) references[r.reference_id] = &r;

  std::map<std::tuple<bool, std::string, int>, int> target_index;
  for (std::size_t i = 0; i < problem.sightings.size(); ++i) {
    const Observation& o = problem.sightings[i];
    const std::string where =
        fmt::format("sighting {} (stamp_s {}, tracker_id {})", i, o.stamp_s, o.tracker_id);
    auto key = KeyOf(problem, o, where);
    if (!key.ok()) return key.status();
    if (!key->has_value()) continue;
    const TargetKey& k = **key;
    auto tracker = tracker_index.find(o.tracker_id);
    if (tracker == tracker_index.end())
      return InvalidArgument(where + ": tracker_id is not one of the network's trackers");
    if (Status valid = ValidateObservation(o); !valid.ok())
      return InvalidArgument(where + ": " + valid.message());
    auto [it, added] = target_index.try_emplace({k.is_reference, k.id, k.epoch},
                                                static_cast<int>(layout.targets.size()));
    if (added) {
      TargetBlock target{k.id, k.is_reference, k.epoch, {}, 0.0, {}};
      if (k.is_reference) {
        auto ref = references.find(k.id);
        if (ref == references.end())
          return InvalidArgument(where + ": reference_id " + k.id +
                                 " is not in the reference catalog");
        target.prior_ecef_m = geo::EcefFromGeodetic(ref->second->position);
        target.prior_sigma_m = std::max(ref->second->sigma_m, kMinReferenceSigmaM);
      }
      layout.targets.push_back(std::move(target));
    }
    SightingBlock s;
    s.source_index = i;
    s.tracker = tracker->second;
    s.target = it->second;
    s.observation = &o;
    Eigen::Matrix3d e_R_n;
    geo::EcefAndRotation(o.observer, &s.observer_ecef_m, &e_R_n);
    s.n_R_e = e_R_n.transpose();
    layout.targets[static_cast<std::size_t>(s.target)].sightings.push_back(layout.sightings.size());
    layout.sightings.push_back(s);
  }
  if (layout.sightings.empty())
    return FailedPrecondition("no sightings of common targets or reference points");

  // Whitening and the start: each sighting located with its tracker's prior.
  start->a = Eigen::VectorXd::Zero(layout.parameters);
  start->x.assign(layout.targets.size(), Eigen::Vector3d::Zero());
  std::vector<TargetLocator> locators;
  for (const TrackerBlock& t : layout.trackers) locators.emplace_back(t.spec.prior_mean);
  for (SightingBlock& s : layout.sightings) {
    TrackerBlock& tracker = layout.trackers[static_cast<std::size_t>(s.tracker)];
    OffsetJacobians jac;
    const Eigen::Vector3d offset = locators[static_cast<std::size_t>(s.tracker)].OffsetEnu(
        s.observation->attitude, s.observation->range_m, &jac);
    Eigen::LLT<Eigen::Matrix3d> llt(SightingNoiseCovariance(s.observation->sigma, jac));
    if (llt.info() != Eigen::Success)
      return InvalidArgument(fmt::format(
          "sighting {}: its noise covariance is not positive definite (all sigmas zero?)",
          s.source_index));
    s.whiten = llt.matrixL().solve(Eigen::Matrix3d::Identity());
    start->x[static_cast<std::size_t>(s.target)] +=
        s.observer_ecef_m + s.n_R_e.transpose() * offset;
    tracker.mean_observer_ecef_m += s.observer_ecef_m;
    ++tracker.sightings;
  }
  for (TrackerBlock& t : layout.trackers)
    if (t.sightings > 0) t.mean_observer_ecef_m /= t.sightings;
  for (std::size_t j = 0; j < layout.targets.size(); ++j) {
    const TargetBlock& target = layout.targets[j];
    start->x[j] = target.is_reference
                      ? target.prior_ecef_m
                      : Eigen::Vector3d(start->x[j] / static_cast<double>(target.sightings.size()));
  }
  return layout;
}

std::vector<TargetLocator> Locators(const Layout& layout, const State& state) {
  std::vector<TargetLocator> locators;
  for (const TrackerBlock& t : layout.trackers) locators.emplace_back(TrackerTheta(t, state.a));
  return locators;
}

std::vector<Eigen::Vector3d> WhitenedResiduals(const Layout& layout, const State& state) {
  const std::vector<TargetLocator> locators = Locators(layout, state);
  std::vector<Eigen::Vector3d> e(layout.sightings.size());
  for (std::size_t i = 0; i < e.size(); ++i) {
    const SightingBlock& s = layout.sightings[i];
    const Eigen::Vector3d offset = locators[static_cast<std::size_t>(s.tracker)].OffsetEnu(
        s.observation->attitude, s.observation->range_m);
    e[i] = s.whiten *
           (offset - s.n_R_e * (state.x[static_cast<std::size_t>(s.target)] - s.observer_ecef_m));
  }
  return e;
}

Normal BuildNormal(const Layout& layout, const State& state, const std::vector<double>& weights,
                   bool per_target) {
  const Eigen::Index p = layout.parameters;
  Normal n;
  n.u = Eigen::MatrixXd::Zero(p, p);
  n.g_a = Eigen::VectorXd::Zero(p);
  n.v.assign(layout.targets.size(), Eigen::Matrix3d::Zero());
  n.w.assign(layout.targets.size(), Eigen::MatrixXd::Zero(p, 3));
  n.g_x.assign(layout.targets.size(), Eigen::Vector3d::Zero());
  n.chi2.assign(layout.sightings.size(), 0.0);
  n.residual_enu_m.assign(layout.sightings.size(), Eigen::Vector3d::Zero());
  if (per_target) n.u_by_target.assign(layout.targets.size(), Eigen::MatrixXd::Zero(p, p));
  const std::vector<TargetLocator> locators = Locators(layout, state);
  using RowBlock = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kParamCount>;
  for (std::size_t i = 0; i < layout.sightings.size(); ++i) {
    const SightingBlock& s = layout.sightings[i];
    const TrackerBlock& tracker = layout.trackers[static_cast<std::size_t>(s.tracker)];
    const std::size_t j = static_cast<std::size_t>(s.target);
    OffsetJacobians jac;
    const Eigen::Vector3d offset = locators[static_cast<std::size_t>(s.tracker)].OffsetEnu(
        s.observation->attitude, s.observation->range_m, &jac);
    n.residual_enu_m[i] = offset - s.n_R_e * (state.x[j] - s.observer_ecef_m);
    const Eigen::Vector3d e = s.whiten * n.residual_enu_m[i];
    n.chi2[i] = e.squaredNorm();
    const double weight = weights[i];
    if (weight == 0.0) continue;
    n.cost += 0.5 * weight * n.chi2[i];
    RowBlock g(3, tracker.size());
    for (Eigen::Index c = 0; c < tracker.size(); ++c)
      g.col(c) = jac.d_params.col(Index(tracker.spec.params[static_cast<std::size_t>(c)])) *
                 tracker.scale(c);
    g = s.whiten * g;
    const Eigen::Matrix3d f = -s.whiten * s.n_R_e;
    const Eigen::Index o = tracker.offset, k = tracker.size();
    n.u.block(o, o, k, k).noalias() += weight * g.transpose() * g;
    if (per_target) n.u_by_target[j].block(o, o, k, k).noalias() += weight * g.transpose() * g;
    n.g_a.segment(o, k).noalias() += weight * g.transpose() * e;
    n.w[j].middleRows(o, k).noalias() += weight * g.transpose() * f;
    n.v[j].noalias() += weight * f.transpose() * f;
    n.g_x[j].noalias() += weight * f.transpose() * e;
  }
  for (std::size_t j = 0; j < layout.targets.size(); ++j) {
    const TargetBlock& target = layout.targets[j];
    if (!target.is_reference) continue;
    const double info = 1.0 / (target.prior_sigma_m * target.prior_sigma_m);
    const Eigen::Vector3d d = state.x[j] - target.prior_ecef_m;
    n.v[j].diagonal().array() += info;
    n.g_x[j] += info * d;
    n.cost += 0.5 * info * d.squaredNorm();
  }
  return n;
}

Eigen::MatrixXd ReducedInformation(const Normal& normal) {
  Eigen::MatrixXd s = normal.u;
  for (std::size_t j = 0; j < normal.v.size(); ++j) {
    if (normal.v[j].isZero(0.0)) continue;  // no inlier sighting
    s.noalias() -= normal.w[j] * normal.v[j].inverse() * normal.w[j].transpose();
  }
  return 0.5 * (s + s.transpose());
}

}  // namespace ldst::network
