#include "sim/network_scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <fmt/format.h>

namespace ldst::sim {
namespace {

constexpr double kDeg = geo::kPi / 180.0;
const geo::Geodetic kOrigin{45.0, 120.0, 50.0};

// Paper magnitudes (conditions 4-6), different per tracker: psi_e, psi_u, alpha, gamma (deg).
constexpr double kTrackerErrorsDeg[3][4] = {
    {0.10, -0.20, -0.20, 0.20},
    {0.05, -0.10, -0.10, 0.10},
    {-0.08, 0.15, 0.15, -0.12},
};
constexpr double kTrackerEastNorthM[3][2] = {{0.0, 0.0}, {400.0, 0.0}, {150.0, 350.0}};
// Surveyed points from the origin: range (m), azimuth (deg), elevation (deg).
constexpr double kReferences[4][3] = {
    {600.0, 20.0, 1.0}, {800.0, 110.0, -0.5}, {700.0, 250.0, 0.5}, {900.0, 320.0, 1.5}};

}  // namespace

namespace {

// What one sighting of the point at `at` by `tracker` at stamp_s is made from.
SightingInput InputOf(const NetworkTrackerSim& tracker, double stamp_s, const geo::Geodetic& at) {
  SightingInput input;
  input.stamp_s = stamp_s;
  input.tracker_id = tracker.tracker_id;
  input.observer = TrackerPositionAt(tracker, stamp_s);
  input.errors = tracker.errors;
  input.noise = tracker.noise;
  input.offset_enu_m = geo::LocalEnu(input.observer).EnuFromGeodetic(at);
  return input;
}

}  // namespace

bool NetworkScenario::IsValid(std::string* error) const {
  auto fail = [error](std::string text) {
    if (error) *error = std::move(text);
    return false;
  };
  if (trackers.empty()) return fail("no trackers");
  if (points.empty()) return fail("no points");
  if (sightings_per_point < 1) return fail("sightings_per_point must be >= 1");
  if (!(sighting_interval_s > 0.0)) return fail("sighting_interval_s must be > 0");
  for (const NetworkTrackerSim& t : trackers) {
    if (t.tracker_id.empty()) return fail("a tracker_id is empty");
    if (!t.errors.allFinite() || !t.velocity_enu_mps.allFinite())
      return fail("tracker " + t.tracker_id + ": errors and velocity must be finite");
  }
  for (const NetworkPointSim& p : points) {
    if (p.id.empty()) return fail("a point id is empty");
    if (!p.velocity_enu_mps.allFinite()) return fail("point " + p.id + ": velocity must be finite");
    if (p.surveyed && !p.velocity_enu_mps.isZero(0.0))
      return fail("point " + p.id + ": a surveyed point cannot move");
  }
  return true;
}

geo::Geodetic TrackerPositionAt(const NetworkTrackerSim& tracker, double t_s) {
  if (tracker.velocity_enu_mps.isZero(0.0)) return tracker.observer;
  return geo::LocalEnu(tracker.observer).GeodeticFromEnu(tracker.velocity_enu_mps * t_s);
}

geo::Geodetic PointPositionAt(const NetworkPointSim& point, double t_s) {
  if (point.velocity_enu_mps.isZero(0.0)) return point.position;
  return geo::LocalEnu(point.position).GeodeticFromEnu(point.velocity_enu_mps * t_s);
}

Result<SimulatedRun> SimulateNetwork(const NetworkScenario& scenario, std::uint64_t seed) {
  std::string error;
  if (!scenario.IsValid(&error)) return InvalidArgument("network scenario: " + error);
  NoiseSource noise(seed);
  SimulatedRun run;
  for (const NetworkPointSim& p : scenario.points)
    if (p.surveyed) run.references.push_back({p.id, p.position, p.survey_sigma_m});
  const std::size_t per_tracker =
      scenario.points.size() * static_cast<std::size_t>(scenario.sightings_per_point);
  // Trackers take turns within each interval, 10 ms apart.
  for (std::size_t k = 0; k < per_tracker; ++k) {
    const NetworkPointSim& point = scenario.points[k % scenario.points.size()];
    for (std::size_t t = 0; t < scenario.trackers.size(); ++t) {
      const NetworkTrackerSim& tracker = scenario.trackers[t];
      const double stamp_s =
          static_cast<double>(k + 1) * scenario.sighting_interval_s + 0.01 * static_cast<double>(t);
      const SightingInput input = InputOf(tracker, stamp_s, PointPositionAt(point, stamp_s));
      Observation o;
      TruthRow truth;
      if (Status made = SimulateSighting(input, noise, &o, &truth); !made.ok()) return made;
      (point.surveyed ? o.reference_id : o.target_id) = point.id;
      o.common_target = !point.surveyed;
      (point.surveyed ? truth.reference_id : truth.target_id) = point.id;
      run.observations.push_back(std::move(o));
      run.truth.push_back(std::move(truth));
    }
  }
  return run;
}

Result<NetworkScenario> NetworkFamilyScenario(const NetworkFamily& family, std::uint64_t seed) {
  if (family.trackers < 1 || family.trackers > 3)
    return InvalidArgument(fmt::format("trackers must be 1..3, got {}", family.trackers));
  if (family.targets < 0 || family.surveyed < 0 || family.surveyed > 4)
    return InvalidArgument("targets must be >= 0 and surveyed 0..4");
  NetworkScenario s;
  s.name =
      fmt::format("network: {} trackers{}, {} targets, {} surveyed", family.trackers,
                  family.moving_tracker ? " (one moving)" : "", family.targets, family.surveyed);
  s.sightings_per_point = family.sightings_per_point;
  const geo::LocalEnu origin(kOrigin);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int t = 0; t < family.trackers; ++t) {
    NetworkTrackerSim tracker;
    tracker.tracker_id = fmt::format("trk-{}", static_cast<char>('a' + t));
    const Eigen::Vector3d enu(kTrackerEastNorthM[t][0], kTrackerEastNorthM[t][1], 0.0);
    centroid += enu / family.trackers;
    tracker.observer = origin.GeodeticFromEnu(enu);
    const double* e = kTrackerErrorsDeg[t];
    tracker.errors(Index(Param::kPsiE)) = e[0] * kDeg;
    tracker.errors(Index(Param::kPsiU)) = e[1] * kDeg;
    tracker.errors(Index(Param::kAlpha)) = e[2] * kDeg;
    tracker.errors(Index(Param::kGamma)) = e[3] * kDeg;
    if (family.moving_tracker && t == family.trackers - 1)
      tracker.velocity_enu_mps = Eigen::Vector3d(0.0, 8.0, 0.0);
    s.trackers.push_back(std::move(tracker));
  }
  std::mt19937_64 rng(seed ^ 0x6e6574776f726bULL);
  std::uniform_real_distribution<double> azimuth(0.0, 360.0), distance(600.0, 1800.0),
      height(0.0, 40.0);
  for (int j = 0; j < family.targets; ++j) {
    const double az = azimuth(rng) * kDeg, d = distance(rng), h = height(rng);
    const Eigen::Vector3d enu = centroid + Eigen::Vector3d(d * std::sin(az), d * std::cos(az), h);
    s.points.push_back({fmt::format("T{:02d}", j + 1), origin.GeodeticFromEnu(enu), false, 0.0});
  }
  // Each tracker's LDS has its own linearity error (different units): the data sheet's
  // magnitude, its sign drawn from the seed (docs/model.md 11.6).
  std::mt19937_64 units(seed ^ 0x6c696e6561726974ULL);
  for (NetworkTrackerSim& tracker : s.trackers)
    if (units() % 2 == 1) tracker.noise.range_linearity = -tracker.noise.range_linearity;
  for (int r = 0; r < family.surveyed; ++r) {
    const double* ref = kReferences[r];
    const Eigen::Vector3d enu = ref[0] * geo::BeamDirectionEnu({ref[1] * kDeg, ref[2] * kDeg, 0.0});
    s.points.push_back({fmt::format("R{}", r + 1), origin.GeodeticFromEnu(enu), true, 0.0});
  }
  return s;
}

bool UntaggedSession::IsValid(std::string* error) const {
  auto fail = [error](std::string text) {
    if (error) *error = std::move(text);
    return false;
  };
  if (trackers < 2 || trackers > 3) return fail("trackers must be 2..3");
  if (groups < 0 || targets_per_group < 1 || moving < 0) return fail("groups, moving must be >= 0");
  if (groups * targets_per_group + moving < 1) return fail("no targets");
  if (!(spacing_m >= 1.0 && spacing_m <= 500.0)) return fail("spacing_m must be 1..500");
  if (surveyed < 0 || surveyed > 4) return fail("surveyed must be 0..4");
  if (scans < 2) return fail("scans must be >= 2");
  if (!(scan_s > 0.0)) return fail("scan_s must be > 0");
  if (!(clutter_fraction >= 0.0 && clutter_fraction < 0.5))
    return fail("clutter_fraction must be in [0, 0.5)");
  return true;
}

Result<UntaggedRun> SimulateUntaggedSession(const UntaggedSession& session, std::uint64_t seed) {
  std::string error;
  if (!session.IsValid(&error)) return InvalidArgument("untagged session: " + error);
  NetworkFamily family;
  family.trackers = session.trackers;
  family.targets = 0;
  family.surveyed = session.surveyed;
  Result<NetworkScenario> base = NetworkFamilyScenario(family, seed);
  if (!base.ok()) return base.status();
  UntaggedRun out;
  NetworkScenario& s = out.scenario;
  s = std::move(base).value();
  s.name = fmt::format("untagged: {} trackers, {}x{} targets {} m apart, {} moving, {} surveyed",
                       session.trackers, session.groups, session.targets_per_group,
                       session.spacing_m, session.moving, session.surveyed);
  s.sightings_per_point = session.scans;
  s.sighting_interval_s = session.scan_s;
  std::mt19937_64 rng(seed ^ 0x756e746167676564ULL);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  for (NetworkTrackerSim& t : s.trackers) {
    for (Param p : {Param::kPsiE, Param::kPsiU, Param::kAlpha, Param::kGamma})
      t.errors(Index(p)) = (unit(rng) < 0.5 ? -1.0 : 1.0) * uniform(0.1, 0.3) * kDeg;
  }
  const geo::LocalEnu origin(kOrigin);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const NetworkTrackerSim& t : s.trackers)
    centroid += origin.EnuFromGeodetic(t.observer) / static_cast<double>(s.trackers.size());
  // Static targets: ENU at the origin.
  std::vector<Eigen::Vector3d> statics;
  std::vector<Eigen::Vector3d> centres;
  const int side = static_cast<int>(std::ceil(std::sqrt(session.targets_per_group)));
  for (int g = 0; g < session.groups; ++g) {
    Eigen::Vector3d centre;
    for (int attempt = 0; attempt < 1000; ++attempt) {
      const double az = uniform(0.0, 360.0) * kDeg, d = uniform(600.0, 1800.0);
      centre = centroid + Eigen::Vector3d(d * std::sin(az), d * std::cos(az), uniform(0.0, 40.0));
      if (std::all_of(centres.begin(), centres.end(), [&](const Eigen::Vector3d& c) {
            return (c - centre).head<2>().norm() >= 300.0 + 2.0 * side * session.spacing_m;
          }))
        break;
    }
    centres.push_back(centre);
    for (int k = 0; k < session.targets_per_group; ++k)
      statics.push_back(centre + session.spacing_m * Eigen::Vector3d(k % side, k / side, 0.0));
  }
  for (std::size_t j = 0; j < statics.size(); ++j)
    s.points.push_back(
        {fmt::format("S{:02d}", j + 1), origin.GeodeticFromEnu(statics[j]), false, 0.0});
  // Moving targets, kept clear of every other target over the run.
  const double run_s = session.scans * session.scan_s;
  const double clear_m = std::max(session.spacing_m, 50.0);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> movers;  // start, velocity (ENU)
  auto position = [](const std::pair<Eigen::Vector3d, Eigen::Vector3d>& m, double t) {
    return Eigen::Vector3d(m.first + m.second * t);
  };
  for (int j = 0; j < session.moving; ++j) {
    std::pair<Eigen::Vector3d, Eigen::Vector3d> mover;
    for (int attempt = 0; attempt < 1000; ++attempt) {
      const double az = uniform(0.0, 360.0) * kDeg, d = uniform(600.0, 1800.0);
      const double heading = uniform(0.0, 360.0) * kDeg, speed = uniform(2.0, 8.0);
      mover = {centroid + Eigen::Vector3d(d * std::sin(az), d * std::cos(az), uniform(0.0, 40.0)),
               Eigen::Vector3d(speed * std::sin(heading), speed * std::cos(heading), 0.0)};
      bool clear = true;
      for (double t = 0.0; t <= run_s && clear; t += 0.5 * session.scan_s) {
        const Eigen::Vector3d p = position(mover, t);
        for (const Eigen::Vector3d& q : statics) clear = clear && (p - q).norm() >= clear_m;
        for (const auto& other : movers)
          clear = clear && (p - position(other, t)).norm() >= clear_m;
      }
      if (clear) break;
    }
    movers.push_back(mover);
    NetworkPointSim point{fmt::format("M{:02d}", j + 1), origin.GeodeticFromEnu(mover.first), false,
                          0.0};
    // PointPositionAt moves in the ENU frame at the point's own position: the origin's ENU
    // velocity is close to it (within 0.03 deg of rotation at 2 km).
    point.velocity_enu_mps = mover.second;
    s.points.push_back(std::move(point));
  }
  for (const NetworkPointSim& p : s.points)
    if (p.surveyed) out.run.references.push_back({p.id, p.position, p.survey_sigma_m});
  // Sightings, scan by scan.
  NoiseSource noise(seed);
  const double clutter_p = session.clutter_fraction / (1.0 - session.clutter_fraction);
  int clutter_count = 0;
  std::vector<std::size_t> order(s.points.size());
  std::vector<std::size_t> by_time;
  auto sight = [&](const NetworkTrackerSim& tracker, double stamp_s, const geo::Geodetic& at,
                   const std::string& truth_id, bool reference) -> Status {
    const SightingInput input = InputOf(tracker, stamp_s, at);
    Observation o;
    TruthRow truth;
    if (Status made = SimulateSighting(input, noise, &o, &truth); !made.ok()) return made;
    if (reference) {
      o.reference_id = truth_id;
      truth.reference_id = truth_id;
    } else {
      truth.target_id = truth_id;
    }
    out.run.observations.push_back(std::move(o));
    out.run.truth.push_back(std::move(truth));
    return Status::Ok();
  };
  const double slot_s = session.scan_s / static_cast<double>(s.points.size() + 1);
  for (int k = 0; k < session.scans; ++k) {
    for (std::size_t t = 0; t < s.trackers.size(); ++t) {
      const NetworkTrackerSim& tracker = s.trackers[t];
      std::iota(order.begin(), order.end(), std::size_t{0});
      std::shuffle(order.begin(), order.end(), rng);
      for (std::size_t slot = 0; slot < order.size(); ++slot) {
        const NetworkPointSim& point = s.points[order[slot]];
        const double stamp_s = k * session.scan_s + (static_cast<double>(slot) + 0.5) * slot_s +
                               0.003 * static_cast<double>(t);
        if (Status st =
                sight(tracker, stamp_s, PointPositionAt(point, stamp_s), point.id, point.surveyed);
            !st.ok())
          return st;
        if (point.surveyed || !(unit(rng) < clutter_p)) continue;
        // Clutter: 5-300 m from a random target, seen by this tracker once.
        const std::size_t near =
            static_cast<std::size_t>(unit(rng) * static_cast<double>(statics.size())) %
            std::max<std::size_t>(statics.size(), 1);
        const Eigen::Vector3d anchor =
            statics.empty() ? position(movers[0], stamp_s) : statics[near];
        const double az = uniform(0.0, 360.0) * kDeg, r = uniform(5.0, 300.0);
        const Eigen::Vector3d c = anchor + Eigen::Vector3d(r * std::sin(az), r * std::cos(az),
                                                           uniform(-anchor.z(), 40.0));
        const double c_stamp_s = k * session.scan_s + uniform(0.0, session.scan_s);
        if (Status st = sight(tracker, c_stamp_s, origin.GeodeticFromEnu(c),
                              fmt::format("clutter-{}", ++clutter_count), false);
            !st.ok())
          return st;
      }
    }
  }
  // Time order, truth alongside.
  by_time.resize(out.run.observations.size());
  std::iota(by_time.begin(), by_time.end(), std::size_t{0});
  std::stable_sort(by_time.begin(), by_time.end(), [&](std::size_t a, std::size_t b) {
    return out.run.observations[a].stamp_s < out.run.observations[b].stamp_s;
  });
  SimulatedRun sorted;
  sorted.references = std::move(out.run.references);
  for (std::size_t i : by_time) {
    sorted.observations.push_back(std::move(out.run.observations[i]));
    sorted.truth.push_back(std::move(out.run.truth[i]));
  }
  out.run = std::move(sorted);
  return out;
}

}  // namespace ldst::sim
