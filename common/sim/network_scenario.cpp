#include "sim/network_scenario.hpp"

#include <cmath>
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
  for (const NetworkPointSim& p : points)
    if (p.id.empty()) return fail("a point id is empty");
  return true;
}

geo::Geodetic TrackerPositionAt(const NetworkTrackerSim& tracker, double t_s) {
  if (tracker.velocity_enu_mps.isZero(0.0)) return tracker.observer;
  return geo::LocalEnu(tracker.observer).GeodeticFromEnu(tracker.velocity_enu_mps * t_s);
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
      SightingInput input;
      input.stamp_s = stamp_s;
      input.tracker_id = tracker.tracker_id;
      input.observer = TrackerPositionAt(tracker, stamp_s);
      input.errors = tracker.errors;
      input.noise = tracker.noise;
      input.offset_enu_m = geo::LocalEnu(input.observer).EnuFromGeodetic(point.position);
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

}  // namespace ldst::sim
