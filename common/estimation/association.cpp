#include "estimation/association.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include "estimation/assignment.hpp"
#include "geodesy/geodesy.hpp"
#include "model/positioning.hpp"

namespace ldst {
namespace {

// One located untagged sighting.
struct Point {
  std::size_t index = 0;  // in the caller's sightings
  double t_s = 0.0;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  // ECEF m
  Eigen::Matrix3d noise = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d calibration = Eigen::Matrix3d::Zero();
};

// A straight-line least-squares fit of a track's points: x(t) = mean + v (t - t_mean).
struct Fit {
  int n = 0;
  double t_mean = 0.0, t_first = 0.0, t_last = 0.0, stt = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  Eigen::Matrix3d noise = Eigen::Matrix3d::Zero();        // mean noise of one point
  Eigen::Matrix3d calibration = Eigen::Matrix3d::Zero();  // mean calibration share
  bool has_velocity = false;

  Eigen::Vector3d At(double t) const { return mean + v * (t - t_mean); }
  // Covariance of At(t) from noise and motion allowance (not the calibration share).
  Eigen::Matrix3d CovarianceAt(double t, const AssociationOptions& o) const {
    const double dt = t - t_mean;
    if (!has_velocity)
      return noise / n +
             Eigen::Matrix3d::Identity() * (o.speed_sigma_mps * o.speed_sigma_mps * dt * dt);
    return noise * (1.0 / n + dt * dt / stt) +
           Eigen::Matrix3d::Identity() * (o.manoeuvre_sigma_mps * o.manoeuvre_sigma_mps * dt * dt);
  }
  Eigen::Matrix3d VelocityCovariance() const { return noise / stt; }
};

Fit FitPoints(const std::vector<Point>& points, const std::vector<int>& members,
              double min_span_s) {
  Fit f;
  f.n = static_cast<int>(members.size());
  f.t_first = points[static_cast<std::size_t>(members.front())].t_s;
  f.t_last = f.t_first;
  for (int m : members) {
    const Point& p = points[static_cast<std::size_t>(m)];
    f.t_mean += p.t_s / f.n;
    f.mean += p.x / f.n;
    f.noise += p.noise / f.n;
    f.calibration += p.calibration / f.n;
    f.t_first = std::min(f.t_first, p.t_s);
    f.t_last = std::max(f.t_last, p.t_s);
  }
  Eigen::Vector3d sxt = Eigen::Vector3d::Zero();
  for (int m : members) {
    const Point& p = points[static_cast<std::size_t>(m)];
    const double dt = p.t_s - f.t_mean;
    f.stt += dt * dt;
    sxt += dt * (p.x - f.mean);
  }
  f.has_velocity = f.n >= 2 && f.t_last - f.t_first >= min_span_s && f.stt > 0.0;
  if (f.has_velocity) f.v = sxt / f.stt;
  return f;
}

double Chi2(const Eigen::Vector3d& d, const Eigen::Matrix3d& c) {
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(c);
  if (ldlt.info() != Eigen::Success) return assign::kForbidden;
  const double chi2 = d.dot(ldlt.solve(d));
  return std::isfinite(chi2) && chi2 >= 0.0 ? chi2 : assign::kForbidden;
}

// Within one tracker: its points (time ordered) into tracks, by epoch.
std::vector<std::vector<int>> LinkTracks(const std::vector<Point>& points,
                                         const std::vector<int>& mine, double origin_s,
                                         const AssociationOptions& o) {
  auto epoch_of = [&](int m) {
    return static_cast<long>(
        std::floor((points[static_cast<std::size_t>(m)].t_s - origin_s) / o.epoch_s));
  };
  struct Track {
    std::vector<int> members;
    long last_epoch = 0;
    Fit fit;
  };
  std::vector<Track> tracks;
  std::size_t k = 0;
  while (k < mine.size()) {
    const long epoch = epoch_of(mine[k]);
    std::vector<int> now;
    while (k < mine.size() && epoch_of(mine[k]) == epoch) now.push_back(mine[k++]);
    std::vector<int> live;
    for (std::size_t t = 0; t < tracks.size(); ++t)
      if (epoch - tracks[t].last_epoch <= o.max_gap_epochs) live.push_back(static_cast<int>(t));
    Eigen::MatrixXd cost(static_cast<Eigen::Index>(live.size()),
                         static_cast<Eigen::Index>(now.size()));
    for (std::size_t r = 0; r < live.size(); ++r) {
      const Fit& fit = tracks[static_cast<std::size_t>(live[r])].fit;
      for (std::size_t c = 0; c < now.size(); ++c) {
        const Point& p = points[static_cast<std::size_t>(now[c])];
        const double chi2 = Chi2(p.x - fit.At(p.t_s), fit.CovarianceAt(p.t_s, o) + p.noise);
        cost(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
            chi2 <= o.link_gate_chi2 ? chi2 / o.link_gate_chi2 : assign::kForbidden;
      }
    }
    const assign::Assignment a = assign::Solve(cost, std::vector<double>(live.size(), 0.5),
                                               std::vector<double>(now.size(), 0.5));
    for (std::size_t c = 0; c < now.size(); ++c) {
      const int r = a.col_to_row[c];
      if (r < 0) {
        tracks.push_back({{now[c]}, epoch, {}});
      } else {
        Track& t = tracks[static_cast<std::size_t>(live[static_cast<std::size_t>(r)])];
        t.members.push_back(now[c]);
        t.last_epoch = epoch;
      }
    }
    for (Track& t : tracks)
      if (t.last_epoch == epoch) t.fit = FitPoints(points, t.members, 0.5 * o.epoch_s);
  }
  std::vector<std::vector<int>> out;
  for (Track& t : tracks) out.push_back(std::move(t.members));
  return out;
}

struct TrackRef {
  int tracker = 0;
  std::vector<int> members;
  Fit fit;
};

// chi2 / gate of a pair of tracks of two trackers; nullopt when they are not a candidate
// (their time spans more than epoch_s apart).
std::optional<double> PairCost(const TrackRef& a, const TrackRef& b, const AssociationOptions& o) {
  const double lo = std::max(a.fit.t_first, b.fit.t_first);
  const double hi = std::min(a.fit.t_last, b.fit.t_last);
  if (lo - hi > o.epoch_s) return std::nullopt;
  const double t = 0.5 * (lo + hi);
  const Eigen::Matrix3d c =
      a.fit.CovarianceAt(t, o) + b.fit.CovarianceAt(t, o) + a.fit.calibration + b.fit.calibration;
  double chi2 = Chi2(a.fit.At(t) - b.fit.At(t), c);
  double gate = o.pair_gate_chi2_3;
  if (a.fit.has_velocity && b.fit.has_velocity) {
    const Eigen::Matrix3d cv =
        a.fit.VelocityCovariance() + b.fit.VelocityCovariance() +
        Eigen::Matrix3d::Identity() * (2.0 * o.manoeuvre_sigma_mps * o.manoeuvre_sigma_mps);
    chi2 += Chi2(a.fit.v - b.fit.v, cv);
    gate = o.pair_gate_chi2_6;
  }
  return chi2 <= gate ? chi2 / gate : assign::kForbidden;
}

}  // namespace

bool AssociationOptions::IsValid(std::string* error) const {
  auto fail = [error](std::string text) {
    if (error) *error = std::move(text);
    return false;
  };
  if (!(epoch_s > 0.0) || !std::isfinite(epoch_s)) return fail("epoch_s must be > 0");
  if (max_gap_epochs < 1) return fail("max_gap_epochs must be >= 1");
  for (double g : {link_gate_chi2, pair_gate_chi2_3, pair_gate_chi2_6, moving_chi2})
    if (!(g > 0.0) || !std::isfinite(g)) return fail("gates (chi2) must be > 0");
  if (!(speed_sigma_mps >= 0.0) || !(manoeuvre_sigma_mps >= 0.0))
    return fail("speed_sigma_mps and manoeuvre_sigma_mps must be >= 0");
  if (id_prefix.empty()) return fail("id_prefix must not be empty");
  return true;
}

std::string AssociationStats::ToString() const {
  return fmt::format(
      "association: {} untagged sightings ({} not locatable), {} tracks, {} candidate pairs, "
      "{} gated, {} targets ({} moving), {} sightings associated, {} rejected as clutter",
      untagged, invalid, tracks, candidate_pairs, pairs_gated, targets, moving_targets, associated,
      clutter);
}

bool IsUntagged(const Observation& o) {
  return !o.reference_id.has_value() && (!o.target_id.has_value() || o.target_id->empty());
}

AssociationResult AssociateSightings(
    const std::vector<Observation>& sightings,
    const std::map<std::string, AssociationCalibration>& by_tracker, const AssociationOptions& o) {
  AssociationResult result;
  result.target_of.assign(sightings.size(), "");
  AssociationStats& stats = result.stats;
  const ParamMatrix uncalibrated = UncalibratedCovariance(o.uncalibrated);

  // 1. Locate.
  std::vector<Point> points;
  std::map<std::string, std::vector<int>> of_tracker;  // tracker_id order
  for (std::size_t i = 0; i < sightings.size(); ++i) {
    const Observation& s = sightings[i];
    if (!IsUntagged(s)) continue;
    ++stats.untagged;
    const auto found = by_tracker.find(s.tracker_id);
    const ParamVector values =
        found != by_tracker.end() ? found->second.values : ParamVector::Zero();
    const ParamMatrix& covariance =
        found != by_tracker.end() ? found->second.covariance : uncalibrated;
    const TargetLocator locator(values);
    Result<TargetFix> noise = LocateTarget(s, locator);
    LocateOptions with;
    with.calibration_covariance = &covariance;
    Result<TargetFix> full = LocateTarget(s, locator, with);
    if (!noise.ok() || !full.ok() || !std::isfinite(s.stamp_s)) {
      ++stats.invalid;
      continue;
    }
    const Eigen::Matrix3d r =
        geo::EcefFromEnuRotation(noise->geodetic.lat_deg, noise->geodetic.lon_deg);
    Point p;
    p.index = i;
    p.t_s = s.stamp_s;
    p.x = noise->ecef_m;
    p.noise = r * noise->covariance_enu_m2 * r.transpose();
    p.calibration = r * (full->covariance_enu_m2 - noise->covariance_enu_m2) * r.transpose();
    of_tracker[s.tracker_id].push_back(static_cast<int>(points.size()));
    points.push_back(std::move(p));
  }

  // 2. Tracks within each tracker; epochs count from just before the first sighting.
  double origin_s = std::numeric_limits<double>::infinity();
  for (const Point& p : points) origin_s = std::min(origin_s, p.t_s);
  origin_s -= 0.01 * o.epoch_s;
  std::vector<std::vector<TrackRef>> tracks_of;  // per tracker, tracker_id order
  for (auto& [tracker, mine] : of_tracker) {
    std::stable_sort(mine.begin(), mine.end(), [&](int a, int b) {
      return points[static_cast<std::size_t>(a)].t_s < points[static_cast<std::size_t>(b)].t_s;
    });
    std::vector<TrackRef> tracks;
    for (std::vector<int>& members : LinkTracks(points, mine, origin_s, o)) {
      TrackRef t;
      t.tracker = static_cast<int>(tracks_of.size());
      t.fit = FitPoints(points, members, 0.5 * o.epoch_s);
      t.members = std::move(members);
      tracks.push_back(std::move(t));
    }
    stats.tracks += static_cast<int>(tracks.size());
    tracks_of.push_back(std::move(tracks));
  }

  // 3. Sequential 2-D assignment across trackers.
  std::vector<std::vector<const TrackRef*>> clusters;
  std::map<std::pair<const TrackRef*, const TrackRef*>, std::optional<double>> pair_cost;
  for (const std::vector<TrackRef>& tracks : tracks_of) {
    if (!clusters.empty() && !tracks.empty()) {
      Eigen::MatrixXd cost(static_cast<Eigen::Index>(clusters.size()),
                           static_cast<Eigen::Index>(tracks.size()));
      for (std::size_t r = 0; r < clusters.size(); ++r) {
        for (std::size_t c = 0; c < tracks.size(); ++c) {
          double sum = 0.0;
          bool allowed = true;
          for (const TrackRef* member : clusters[r]) {
            const std::optional<double> pc = PairCost(*member, tracks[c], o);
            pair_cost[{member, &tracks[c]}] = pc;
            if (!pc || !std::isfinite(*pc)) {
              allowed = false;
              continue;
            }
            sum += *pc;
          }
          cost(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
              allowed ? sum / static_cast<double>(clusters[r].size()) : assign::kForbidden;
        }
      }
      const assign::Assignment a = assign::Solve(cost, std::vector<double>(clusters.size(), 0.5),
                                                 std::vector<double>(tracks.size(), 0.5));
      for (std::size_t c = 0; c < tracks.size(); ++c) {
        if (a.col_to_row[c] >= 0)
          clusters[static_cast<std::size_t>(a.col_to_row[c])].push_back(&tracks[c]);
        else
          clusters.push_back({&tracks[c]});
      }
    } else {
      for (const TrackRef& t : tracks) clusters.push_back({&t});
    }
  }
  for (const auto& [pair, pc] : pair_cost) {
    if (!pc) continue;
    ++stats.candidate_pairs;
    if (std::isfinite(*pc)) ++stats.pairs_gated;
  }

  // 4. Targets and clutter; ids in the order of each target's first sighting.
  struct Target {
    std::size_t first = 0;
    const std::vector<const TrackRef*>* tracks = nullptr;
  };
  std::vector<Target> targets;
  for (const auto& cluster : clusters) {
    std::size_t first = SIZE_MAX;
    int count = 0;
    for (const TrackRef* t : cluster)
      for (int m : t->members) {
        first = std::min(first, points[static_cast<std::size_t>(m)].index);
        ++count;
      }
    if (cluster.size() < 2) {
      stats.clutter += count;
      continue;
    }
    targets.push_back({first, &cluster});
  }
  std::sort(targets.begin(), targets.end(),
            [](const Target& a, const Target& b) { return a.first < b.first; });
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const std::string id = fmt::format("{}{:03d}", o.id_prefix, k + 1);
    const TrackRef* longest = nullptr;
    for (const TrackRef* t : *targets[k].tracks) {
      if (longest == nullptr || t->fit.n > longest->fit.n) longest = t;
      for (int m : t->members) {
        result.target_of[points[static_cast<std::size_t>(m)].index] = id;
        ++stats.associated;
      }
    }
    if (longest->fit.has_velocity &&
        Chi2(longest->fit.v, longest->fit.VelocityCovariance()) > o.moving_chi2) {
      result.constant_velocity_targets.insert(id);
      ++stats.moving_targets;
    }
  }
  stats.targets = static_cast<int>(targets.size());
  return result;
}

}  // namespace ldst
