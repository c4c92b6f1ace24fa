// The network problem in blocks and its normal equations (network_problem.hpp).

#include <algorithm>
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
    if (block.spec.params.empty()) {
      block.spec.params = DefaultParams(spec.model);
      block.spec.params.push_back(Param::kRangeScale);
    }
    if (!spec.prior_mean.allFinite())
      return InvalidArgument(fmt::format("tracker {}: prior_mean must be finite", spec.tracker_id));
    if (Status s = spec.lds.Check(fmt::format("tracker {}: ", spec.tracker_id)); !s.ok()) return s;
    block.offset = layout->parameters;
    block.scale.resize(static_cast<Eigen::Index>(block.spec.params.size()));
    for (std::size_t c = 0; c < block.spec.params.size(); ++c) {
      const double sigma = spec.prior_sigma(Index(block.spec.params[c]));
      if (!(sigma > 0.0) || !std::isfinite(sigma))
        return InvalidArgument(fmt::format("tracker {}: prior_sigma of {} must be finite and > 0",
                                           spec.tracker_id, ParamName(block.spec.params[c])));
      block.scale(static_cast<Eigen::Index>(c)) = sigma;
      const Param param = block.spec.params[c];
      block.estimates_attitude_bias |= param == Param::kDeltaHeading ||
                                       param == Param::kDeltaPitch || param == Param::kDeltaRoll;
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
template <typename Where>
Result<std::optional<TargetKey>> KeyOf(const NetworkProblem& problem, const Observation& o,
                                       const Where& where) {
  const bool has_target = o.target_id && !o.target_id->empty();
  const bool has_reference = o.reference_id && !o.reference_id->empty();
  if (has_target && has_reference)
    return InvalidArgument(where() + ": both target_id and reference_id are set");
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

Status AddSightings(const NetworkProblem& problem, Layout* layout) {
  std::unordered_map<std::string, int> tracker_index;
  for (std::size_t t = 0; t < layout->trackers.size(); ++t)
    tracker_index[layout->trackers[t].spec.tracker_id] = static_cast<int>(t);
  std::unordered_map<std::string, const ReferencePoint*> references;
  for (const ReferencePoint& r : problem.references) references[r.reference_id] = &r;

  std::map<std::tuple<bool, std::string, int>, int> target_index;
  for (std::size_t i = 0; i < problem.sightings.size(); ++i) {
    const Observation& o = problem.sightings[i];
    auto where = [&] {
      return fmt::format("sighting {} (stamp_s {}, tracker_id {})", i, o.stamp_s, o.tracker_id);
    };
    auto key = KeyOf(problem, o, where);
    if (!key.ok()) return key.status();
    if (!key->has_value()) continue;
    const TargetKey& k = **key;
    auto tracker = tracker_index.find(o.tracker_id);
    if (tracker == tracker_index.end())
      return InvalidArgument(where() + ": tracker_id is not one of the network's trackers");
    if (Status valid = ValidateObservation(o); !valid.ok())
      return InvalidArgument(where() + ": " + valid.message());
    auto [it, added] = target_index.try_emplace({k.is_reference, k.id, k.epoch},
                                                static_cast<int>(layout->targets.size()));
    if (added) {
      TargetBlock target;
      target.target_id = k.id;
      target.is_reference = k.is_reference;
      target.epoch = k.epoch;
      target.constant_velocity =
          !k.is_reference && problem.constant_velocity_targets.count(k.id) > 0;
      if (k.is_reference) {
        auto ref = references.find(k.id);
        if (ref == references.end())
          return InvalidArgument(where() + ": reference_id " + k.id +
                                 " is not in the reference catalog");
        target.prior_ecef_m = geo::EcefFromGeodetic(ref->second->position);
        target.prior_sigma_m = std::max(ref->second->sigma_m, kMinReferenceSigmaM);
      }
      layout->targets.push_back(std::move(target));
    }
    SightingBlock s;
    s.source_index = i;
    s.tracker = tracker->second;
    s.target = it->second;
    s.observation = &o;
    Eigen::Matrix3d e_R_n;
    geo::EcefAndRotation(o.observer, &s.observer_ecef_m, &e_R_n);
    s.n_R_e = e_R_n.transpose();
    layout->targets[static_cast<std::size_t>(s.target)].sightings.push_back(
        layout->sightings.size());
    layout->sightings.push_back(s);
  }
  return Status::Ok();
}

// Every constant-velocity target is sighted, is not also moving per epoch, and its sightings
// span time; its reference stamp is their mean stamp and each sighting's dt_s is taken from it.
Status CheckConstantVelocityTargets(const NetworkProblem& problem, Layout* layout) {
  for (const std::string& id : problem.constant_velocity_targets) {
    if (problem.moving_targets_epoch_s.count(id) > 0)
      return InvalidArgument(fmt::format(
          "constant_velocity_targets: {} is also a moving target (one position per epoch)", id));
    const bool sighted =
        std::any_of(layout->targets.begin(), layout->targets.end(),
                    [&](const TargetBlock& t) { return t.constant_velocity && t.target_id == id; });
    if (!sighted)
      return InvalidArgument(
          fmt::format("constant_velocity_targets: no sighting has target_id {}", id));
  }
  for (TargetBlock& target : layout->targets) {
    if (!target.constant_velocity) continue;
    double sum_s = 0.0;
    for (std::size_t i : target.sightings) sum_s += layout->sightings[i].observation->stamp_s;
    target.reference_stamp_s = sum_s / static_cast<double>(target.sightings.size());
    double spread_s2 = 0.0;
    for (std::size_t i : target.sightings) {
      SightingBlock& s = layout->sightings[i];
      s.dt_s = s.observation->stamp_s - target.reference_stamp_s;
      spread_s2 += s.dt_s * s.dt_s;
    }
    if (!(spread_s2 > 0.0))
      return InvalidArgument(fmt::format(
          "constant-velocity target {}: its sightings share one stamp_s, so its velocity is "
          "undetermined",
          target.target_id));
  }
  return Status::Ok();
}

// Whitening and the start: each sighting located with its tracker's prior; a target starts at
// the mean of its located sightings, a constant-velocity one at the least-squares line through
// them (the mean at its reference stamp, the slope over dt_s).
Status WhitenAndStart(Layout* layout, State* start) {
  start->a = Eigen::VectorXd::Zero(layout->parameters);
  start->x.assign(layout->targets.size(), Eigen::Vector3d::Zero());
  start->v.assign(layout->targets.size(), Eigen::Vector3d::Zero());
  std::vector<TargetLocator> locators;
  for (const TrackerBlock& t : layout->trackers) locators.emplace_back(t.spec.prior_mean);
  std::vector<Eigen::Vector3d> located(layout->sightings.size());
  for (std::size_t i = 0; i < layout->sightings.size(); ++i) {
    SightingBlock& s = layout->sightings[i];
    TrackerBlock& tracker = layout->trackers[static_cast<std::size_t>(s.tracker)];
    const TargetLocator& locator = locators[static_cast<std::size_t>(s.tracker)];
    s.has_frame = !tracker.estimates_attitude_bias;
    if (s.has_frame) s.frame = locator.FrameOf(s.observation->attitude);
    OffsetJacobians jac;
    const Eigen::Vector3d offset = SightingOffset(s, locator, &jac);
    SightingSigmas sigma = s.observation->sigma;
    sigma.range_m = WeightingRangeSigmaM(tracker, *s.observation);
    Eigen::LLT<Eigen::Matrix3d> llt(SightingNoiseCovariance(sigma, jac));
    if (llt.info() != Eigen::Success)
      return InvalidArgument(fmt::format(
          "sighting {}: its noise covariance is not positive definite (all sigmas zero?)",
          s.source_index));
    s.whiten = llt.matrixL().solve(Eigen::Matrix3d::Identity());
    located[i] = s.observer_ecef_m + s.n_R_e.transpose() * offset;
    start->x[static_cast<std::size_t>(s.target)] += located[i];
    tracker.mean_observer_ecef_m += s.observer_ecef_m;
    ++tracker.sightings;
  }
  for (TrackerBlock& t : layout->trackers)
    if (t.sightings > 0) t.mean_observer_ecef_m /= t.sightings;
  for (std::size_t j = 0; j < layout->targets.size(); ++j) {
    const TargetBlock& target = layout->targets[j];
    start->x[j] = target.is_reference
                      ? target.prior_ecef_m
                      : Eigen::Vector3d(start->x[j] / static_cast<double>(target.sightings.size()));
    if (!target.constant_velocity) continue;
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    double spread_s2 = 0.0;
    for (std::size_t i : target.sightings) {
      const double dt_s = layout->sightings[i].dt_s;
      moment += dt_s * (located[i] - start->x[j]);
      spread_s2 += dt_s * dt_s;
    }
    start->v[j] = moment / spread_s2;
  }
  return Status::Ok();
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
  if (Status s = AddSightings(problem, &layout); !s.ok()) return s;
  if (layout.sightings.empty())
    return FailedPrecondition("no sightings of common targets or reference points");
  if (Status s = CheckConstantVelocityTargets(problem, &layout); !s.ok()) return s;
  if (Status s = WhitenAndStart(&layout, start); !s.ok()) return s;
  layout.warnings = LinearityWarnings(layout);
  return layout;
}

std::vector<TargetLocator> Locators(const Layout& layout, const State& state) {
  std::vector<TargetLocator> locators;
  for (const TrackerBlock& t : layout.trackers) locators.emplace_back(TrackerTheta(t, state.a));
  return locators;
}

Eigen::Vector3d SightingOffset(const SightingBlock& s, const TargetLocator& locator,
                               OffsetJacobians* jacobians) {
  return s.has_frame
             ? locator.OffsetEnu(s.frame, s.observation->range_m, jacobians)
             : locator.OffsetEnu(s.observation->attitude, s.observation->range_m, jacobians);
}

std::vector<Eigen::Vector3d> WhitenedResiduals(const Layout& layout, const State& state) {
  const std::vector<TargetLocator> locators = Locators(layout, state);
  std::vector<Eigen::Vector3d> e(layout.sightings.size());
  for (std::size_t i = 0; i < e.size(); ++i) {
    const SightingBlock& s = layout.sightings[i];
    const Eigen::Vector3d offset = SightingOffset(s, locators[static_cast<std::size_t>(s.tracker)]);
    e[i] = s.whiten * (offset - s.n_R_e * (PositionAt(state, s) - s.observer_ecef_m));
  }
  return e;
}

namespace {

// One sighting's share of its target's blocks: with F the whitened d residual / d X and
// dt = dt_s, d residual / d V = F dt, so V_j gets [1 dt; dt dt^2] (x) F^T F and W_j [1 dt] (x)
// G^T F (weight included in the products given).
void AddToTarget(const SightingBlock& s, Eigen::Index o,
                 const Eigen::Ref<const Eigen::MatrixXd>& gtf, const Eigen::Matrix3d& ftf,
                 const Eigen::Vector3d& fte, bool constant_velocity, Normal* n) {
  const std::size_t j = static_cast<std::size_t>(s.target);
  const Eigen::Index k = gtf.rows();
  n->w[j].block(o, 0, k, 3) += gtf;
  n->v[j].topLeftCorner<3, 3>() += ftf;
  n->g_x[j].head<3>() += fte;
  if (!constant_velocity) return;
  const double dt = s.dt_s;
  n->w[j].block(o, 3, k, 3) += dt * gtf;
  n->v[j].block<3, 3>(0, 3) += dt * ftf;
  n->v[j].block<3, 3>(3, 0) += dt * ftf;
  n->v[j].block<3, 3>(3, 3) += (dt * dt) * ftf;
  n->g_x[j].tail<3>() += dt * fte;
}

}  // namespace

Normal BuildNormal(const Layout& layout, const State& state, const std::vector<double>& weights,
                   bool per_target) {
  const Eigen::Index p = layout.parameters;
  Normal n;
  n.u = Eigen::MatrixXd::Zero(p, p);
  n.g_a = Eigen::VectorXd::Zero(p);
  for (const TargetBlock& target : layout.targets) {
    const Eigen::Index d = target.Dim();
    n.v.push_back(TargetMatrix::Zero(d, d));
    n.w.push_back(Eigen::MatrixXd::Zero(p, d));
    n.g_x.push_back(TargetVector::Zero(d));
  }
  n.chi2.assign(layout.sightings.size(), 0.0);
  n.residual_enu_m.assign(layout.sightings.size(), Eigen::Vector3d::Zero());
  if (per_target) n.u_by_target.assign(layout.targets.size(), Eigen::MatrixXd::Zero(p, p));
  const std::vector<TargetLocator> locators = Locators(layout, state);
  using RowBlock = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kParamCount>;
  using ColBlock = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kParamCount, 3>;
  for (std::size_t i = 0; i < layout.sightings.size(); ++i) {
    const SightingBlock& s = layout.sightings[i];
    const TrackerBlock& tracker = layout.trackers[static_cast<std::size_t>(s.tracker)];
    const std::size_t j = static_cast<std::size_t>(s.target);
    OffsetJacobians jac;
    const Eigen::Vector3d offset =
        SightingOffset(s, locators[static_cast<std::size_t>(s.tracker)], &jac);
    n.residual_enu_m[i] = offset - s.n_R_e * (PositionAt(state, s) - s.observer_ecef_m);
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
    const ColBlock gtf = weight * g.transpose() * f;
    const Eigen::Matrix3d ftf = weight * f.transpose() * f;
    const Eigen::Vector3d fte = weight * f.transpose() * e;
    AddToTarget(s, o, gtf, ftf, fte, layout.targets[j].constant_velocity, &n);
  }
  for (std::size_t j = 0; j < layout.targets.size(); ++j) {
    const TargetBlock& target = layout.targets[j];
    if (!target.is_reference) continue;
    const double info = 1.0 / (target.prior_sigma_m * target.prior_sigma_m);
    const Eigen::Vector3d d = state.x[j] - target.prior_ecef_m;
    n.v[j].diagonal().head<3>().array() += info;
    n.g_x[j].head<3>() += info * d;
    n.cost += 0.5 * info * d.squaredNorm();
  }
  return n;
}

TargetMatrix InverseOfTarget(const TargetMatrix& v) {
  if (v.rows() == 3) return Eigen::Matrix3d(v).inverse();
  return Eigen::Matrix<double, 6, 6>(v).llt().solve(Eigen::Matrix<double, 6, 6>::Identity());
}

Eigen::MatrixXd ReducedInformation(const Normal& normal) {
  Eigen::MatrixXd s = normal.u;
  for (std::size_t j = 0; j < normal.v.size(); ++j) {
    if (normal.v[j].isZero(0.0)) continue;  // no inlier sighting
    s.noalias() -= normal.w[j] * InverseOfTarget(normal.v[j]) * normal.w[j].transpose();
  }
  return 0.5 * (s + s.transpose());
}

}  // namespace ldst::network
