#include "network_reproduce_runs.hpp"

#include <cmath>
#include <limits>

#include <Eigen/LU>
#include <fmt/format.h>

#include "estimation/batch_estimator.hpp"
#include "model/positioning.hpp"
#include "reproduce_nees.hpp"

namespace ldst::cli {

namespace {

void Plant(const PlantedFaults& plant, NetworkRun* r) {
  for (std::size_t t = 0; t < r->solution.trackers.size(); ++t) {
    EstimationSummary& s = r->solution.trackers[t].summary;
    s.covariance *= plant.covariance_factor;
    const ParamVector truth = PaperTruth(r->scenario.trackers[t]);
    for (Param p : s.estimated)
      s.estimate(Index(p)) =
          truth(Index(p)) + plant.calibration_factor * (s.estimate(Index(p)) - truth(Index(p)));
  }
  for (NetworkTargetEstimate& target : r->solution.targets) {
    target.covariance_ecef_m2 *= plant.covariance_factor;
    target.covariance_enu_m2 *= plant.covariance_factor;
  }
}

}  // namespace

Result<NetworkRun> SolveNetworkFamily(const sim::NetworkFamily& family, std::uint64_t seed,
                                      bool range_scale, const PlantedFaults& plant) {
  Result<sim::NetworkScenario> scenario = sim::NetworkFamilyScenario(family, seed);
  if (!scenario.ok()) return scenario.status();
  Result<sim::SimulatedRun> run = sim::SimulateNetwork(*scenario, seed);
  if (!run.ok()) return run.status();
  NetworkProblem problem;
  for (const sim::NetworkTrackerSim& t : scenario->trackers) {
    NetworkTrackerSpec spec;
    spec.tracker_id = t.tracker_id;
    spec.model = AttitudeModel::kPaper;
    if (!range_scale) spec.params = DefaultParams(AttitudeModel::kPaper);
    spec.lds = {std::abs(t.noise.range_linearity),  // the bound
                t.noise.linearity_threshold_m, t.noise.range_sigma_m};
    problem.trackers.push_back(std::move(spec));
  }
  problem.sightings = run->observations;
  problem.references = run->references;
  NetworkRun out{std::move(scenario).value(), std::move(run).value(), {}};
  out.solution = EstimateNetwork(problem);
  if (!out.solution.IsSolutionUsable())
    return FailedPrecondition(fmt::format("{}, seed {}: no usable network solution: {}",
                                          out.scenario.name, seed, out.solution.message));
  Plant(plant, &out);
  return out;
}

Result<std::vector<ParamVector>> ReferenceCalibration(int surveyed, int sightings_per_tracker,
                                                      std::uint64_t seed) {
  if (surveyed < 1) return InvalidArgument("reference calibration: surveyed must be >= 1");
  const sim::NetworkFamily family{3, 0, surveyed, false, sightings_per_tracker / surveyed};
  Result<sim::NetworkScenario> scenario = sim::NetworkFamilyScenario(family, seed);
  if (!scenario.ok()) return scenario.status();
  Result<sim::SimulatedRun> run = sim::SimulateNetwork(*scenario, seed);
  if (!run.ok()) return run.status();
  std::vector<ParamVector> out;
  for (const sim::NetworkTrackerSim& t : scenario->trackers) {
    std::vector<Observation> mine;
    for (const Observation& o : run->observations)
      if (o.tracker_id == t.tracker_id) mine.push_back(o);
    Result<std::vector<ReferenceSighting>> prepared =
        PrepareReferenceSightings(mine, run->references);
    if (!prepared.ok()) return prepared.status();
    BatchOptions options;
    options.model = AttitudeModel::kPaper;
    const EstimationSummary s = EstimateBatch(*prepared, options);
    if (!s.status.ok()) return s.status;
    out.push_back(s.estimate);
  }
  return out;
}

std::vector<double> AllRoundAzimuthsDeg() { return {0, 45, 90, 135, 180, 225, 270, 315}; }
std::vector<double> AlongBaselineAzimuthsDeg() { return {90, 270}; }
std::vector<double> AcrossBaselineAzimuthsDeg() { return {0, 180}; }

ProbeError ErrorsAt1KmM(const sim::NetworkTrackerSim& tracker, const ParamVector& theta,
                        const ParamVector& theta_true, const std::vector<double>& azimuths_deg,
                        std::uint64_t seed) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  sim::NoiseSource noise(seed);
  const TargetLocator locator(theta), truth_locator(theta_true);
  ProbeError sum;
  for (double azimuth_deg : azimuths_deg) {
    sim::SightingInput input;
    input.tracker_id = tracker.tracker_id;
    input.observer = tracker.observer;
    input.errors = tracker.errors;
    input.noise = tracker.noise;
    input.offset_enu_m =
        1000.0 * geo::BeamDirectionEnu({geo::DegToRad(azimuth_deg), geo::DegToRad(1.0), 0.0});
    Observation o;
    sim::TruthRow truth;
    if (!sim::SimulateSighting(input, noise, &o, &truth).ok()) return {kNan, kNan};
    Result<TargetFix> fix = LocateTarget(o, locator, {false, nullptr});
    Result<TargetFix> true_fix = LocateTarget(o, truth_locator, {false, nullptr});
    if (!fix.ok() || !true_fix.ok()) return {kNan, kNan};
    sum.total_m += (fix->ecef_m - truth.point_ecef_m).norm();
    sum.calibration_m += (fix->ecef_m - true_fix->ecef_m).norm();
  }
  const double n = static_cast<double>(azimuths_deg.size());
  return {sum.total_m / n, sum.calibration_m / n};
}

ParamVector PaperTruth(const sim::NetworkTrackerSim& tracker) {
  ParamVector truth = tracker.errors;
  truth(Index(Param::kPsiU)) -= tracker.errors(Index(Param::kGamma));
  truth(Index(Param::kGamma)) = 0.0;
  truth(Index(Param::kRangeScale)) = tracker.noise.range_linearity;
  return truth;
}

ParamVector CalibrationTruth(const sim::NetworkTrackerSim& tracker, bool estimates_range_scale) {
  ParamVector truth = PaperTruth(tracker);
  if (!estimates_range_scale) truth(Index(Param::kRangeScale)) = 0.0;
  return truth;
}

double TrackerNees(const NetworkRun& r, std::size_t t) {
  return ParameterNees(r.solution.trackers.at(t).summary, PaperTruth(r.scenario.trackers.at(t)));
}

double TargetNees(const NetworkRun& r, std::size_t j) {
  const NetworkTargetEstimate& t = r.solution.targets.at(j);
  for (const sim::NetworkPointSim& p : r.scenario.points) {
    if (p.id != t.target_id) continue;
    const Eigen::Vector3d e = t.ecef_m - geo::EcefFromGeodetic(p.position);
    return e.dot(t.covariance_ecef_m2.inverse() * e);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace ldst::cli
