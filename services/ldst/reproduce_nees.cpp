#include "reproduce_nees.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Cholesky>

#include "estimation/batch_estimator.hpp"
#include "model/positioning.hpp"
#include "sim/simulator.hpp"

namespace ldst::cli {
namespace {

constexpr double kZ95 = 1.959964;  // two-sided 95 %

// Condition 12's geometry and noise, with constant errors `truth` on the given parameters, one
// target sighting at t = 20 s whose true range is 1000 m, references once per second.
sim::Scenario ScenarioWith(const std::vector<std::pair<Param, double>>& truth) {
  sim::Scenario s = sim::PaperScenario(12).value();
  s.errors = {};
  for (const auto& [p, value] : truth)
    s.errors[static_cast<std::size_t>(Index(p))] = {value, 0.0, 0.0, 0.0, 0.0};
  s.duration_s = 20.0;
  s.target_rate_hz = 1.0 / s.duration_s;
  return s;
}

// The run's last target sighting and its truth.
std::size_t LastTarget(const sim::SimulatedRun& run) {
  for (std::size_t i = run.observations.size(); i-- > 0;)
    if (!run.observations[i].reference_id) return i;
  return run.observations.size();
}

// NEES of one position of the run's last target sighting, in ENU at the target.
Result<double> PositionNees(const sim::SimulatedRun& run, const TargetLocator& locator,
                            const ParamMatrix& covariance) {
  const std::size_t last = LastTarget(run);
  if (last == run.observations.size()) return FailedPrecondition("the run has no target sighting");
  LocateOptions options;
  options.calibration_covariance = &covariance;
  Result<TargetFix> fix = LocateTarget(run.observations[last], locator, options);
  if (!fix.ok()) return fix.status();
  const Eigen::Vector3d error_enu_m =
      geo::EcefFromEnuRotation(fix->geodetic.lat_deg, fix->geodetic.lon_deg).transpose() *
      (fix->ecef_m - run.truth[last].point_ecef_m);
  return error_enu_m.dot(fix->covariance_enu_m2.ldlt().solve(error_enu_m));
}

}  // namespace

double ParameterNees(const EstimationSummary& e, const ParamVector& truth) {
  const auto k = static_cast<Eigen::Index>(e.estimated.size());
  Eigen::VectorXd error(k);
  Eigen::MatrixXd cov(k, k);
  for (Eigen::Index r = 0; r < k; ++r) {
    const int i = Index(e.estimated[static_cast<std::size_t>(r)]);
    error(r) = e.estimate(i) - truth(i);
    for (Eigen::Index c = 0; c < k; ++c)
      cov(r, c) = e.covariance(i, Index(e.estimated[static_cast<std::size_t>(c)]));
  }
  return error.dot(cov.ldlt().solve(error));
}

double ChiSquareQuantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

NeesFigure NeesBand(int dimension, int runs, double nees_sum) {
  NeesFigure f;
  f.dimension = dimension;
  const double dof = static_cast<double>(dimension) * runs;
  f.mean = nees_sum / runs;
  f.band_low = ChiSquareQuantile(dof, -kZ95) / runs;
  f.band_high = ChiSquareQuantile(dof, kZ95) / runs;
  return f;
}

Result<HeadlineNees> RunHeadlineNees(int runs, std::uint64_t first_seed) {
  if (runs < 1) return InvalidArgument("headline NEES: runs must be >= 1");
  BatchOptions batch;  // the services' defaults: MAP, 1 deg priors, Cauchy loss
  batch.params = {Param::kPsiE, Param::kPsiU, Param::kAlpha, Param::kGamma};
  const UncalibratedPrior prior;
  const ParamMatrix prior_covariance = UncalibratedCovariance(prior);
  double sum_params = 0.0, sum_calibrated = 0.0, sum_uncalibrated = 0.0;
  for (int k = 0; k < runs; ++k) {
    const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(k);
    std::mt19937_64 rng(seed ^ 0x5eed0fe7707ULL);  // the truth's draws, apart from the noise's
    std::normal_distribution<double> normal(0.0, 1.0);
    // Headline: the four estimated parameters drawn from their 1 deg prior.
    std::vector<std::pair<Param, double>> four;
    for (Param p : batch.params) four.emplace_back(p, batch.prior_sigma(Index(p)) * normal(rng));
    Result<sim::SimulatedRun> run = sim::Simulate(ScenarioWith(four), seed);
    if (!run.ok()) return run.status();
    Result<std::vector<ReferenceSighting>> sightings =
        PrepareReferenceSightings(run->observations, run->references);
    if (!sightings.ok()) return sightings.status();
    const EstimationSummary e = EstimateBatch(*sightings, batch);
    if (!e.status.ok()) return e.status;
    sum_params += ParameterNees(e, run->truth.front().errors);
    Result<double> calibrated = PositionNees(*run, TargetLocator(e.estimate), e.covariance);
    if (!calibrated.ok()) return calibrated.status();
    sum_calibrated += *calibrated;

    // Uncalibrated: every parameter of the prior drawn from it (beta moves nothing).
    std::vector<std::pair<Param, double>> all;
    for (Param p : {Param::kPsiE, Param::kPsiN, Param::kPsiU})
      all.emplace_back(p, prior.attitude_sigma_rad * normal(rng));
    for (Param p : {Param::kAlpha, Param::kGamma})
      all.emplace_back(p, prior.installation_sigma_rad * normal(rng));
    Result<sim::SimulatedRun> raw = sim::Simulate(ScenarioWith(all), seed);
    if (!raw.ok()) return raw.status();
    Result<double> uncalibrated = PositionNees(*raw, TargetLocator(), prior_covariance);
    if (!uncalibrated.ok()) return uncalibrated.status();
    sum_uncalibrated += *uncalibrated;
  }
  HeadlineNees out;
  out.runs = runs;
  out.parameters = NeesBand(static_cast<int>(batch.params.size()), runs, sum_params);
  out.calibrated_position = NeesBand(3, runs, sum_calibrated);
  out.uncalibrated_position = NeesBand(3, runs, sum_uncalibrated);
  return out;
}

}  // namespace ldst::cli
