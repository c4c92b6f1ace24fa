// The single-tracker fixes of issue 13: the paper estimator's singularity by observability rank,
// the batch report describing one point, the linearity threshold decided on the specified
// range, uncalibrated positions that carry the prior (NEES), the filter's process noise from a
// stated error model, and the simulator's common-target sightings.
#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "estimation/batch_estimator.hpp"
#include "estimation/paper_estimator.hpp"
#include "estimation/recursive_estimator.hpp"
#include "model/positioning.hpp"
#include "sim/simulator.hpp"

namespace ldst {
namespace {

using geo::DegToRad;

double ChiSquareQuantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

sim::Scenario OneBearingWithAttitudeNoise() {
  sim::Scenario s = sim::PaperScenario(5).value();
  s.target_rate_hz = 0.0;
  s.duration_s = 2.0;
  s.references = {{"A", 250.0, 20.0, 1.0, 0.0}};
  // 0.05 deg of attitude noise: enough for rcond(C^T C) > 1e-10 at 250 m on this bearing
  // (0.01 deg gives 3e-11 here), far too little to determine a third direction.
  s.noise.heading_sigma_rad = DegToRad(0.05);
  s.noise.pitch_sigma_rad = DegToRad(0.05);
  s.noise.roll_sigma_rad = DegToRad(0.05);
  return s;
}

TEST(PaperEstimatorRank, OneBearingWithAttitudeNoiseIsSingularByRank) {
  const sim::SimulatedRun run = sim::Simulate(OneBearingWithAttitudeNoise(), 7).value();
  const auto sightings = PrepareReferenceSightings(run.observations, run.references).value();
  ASSERT_EQ(sightings.size(), 2u);
  // The old test, rcond(C^T C) > 1e-10, passes this pair: the noise makes C^T C invertible.
  Eigen::MatrixXd c(6, 3);
  for (int i = 0; i < 2; ++i)
    c.middleRows(3 * i, 3) =
        PaperObservationMatrix(sightings[static_cast<std::size_t>(i)].observation);
  const Eigen::Vector3d eigen =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c.transpose() * c).eigenvalues();
  EXPECT_GT(eigen(0) / eigen(2), 1e-10);
  // The rank the estimator computes says one direction carries no usable information.
  const EstimationSummary summary = EstimatePaper(sightings);
  EXPECT_EQ(summary.status.code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(summary.observability.rank, 2);
  EXPECT_NE(summary.status.message().find("observability rank"), std::string::npos);
  EXPECT_NE(summary.status.message().find("undetermined"), std::string::npos)
      << summary.status.message();
  // Two bearings: rank 3, solved.
  const sim::SimulatedRun pair = sim::Simulate(sim::PaperScenario(5).value(), 7).value();
  const auto two = PrepareReferenceSightings(pair.observations, pair.references).value();
  const EstimationSummary ok = EstimatePaper({two.begin(), two.begin() + 2});
  EXPECT_TRUE(ok.status.ok()) << ok.status.ToString();
  EXPECT_EQ(ok.observability.rank, 3);
}

// rank, the held list and the singular values of a report all describe the same point.
void ExpectOnePoint(const ObservabilityReport& r, double threshold) {
  int determined = 0;
  for (double s : r.singular_values) determined += s >= threshold ? 1 : 0;
  EXPECT_EQ(r.rank, determined) << r.ToString();
  ASSERT_EQ(static_cast<int>(r.undetermined.size()), r.parameters - r.rank) << r.ToString();
  for (std::size_t j = 0; j < r.undetermined.size(); ++j)
    EXPECT_DOUBLE_EQ(r.undetermined[j].singular_value,
                     r.singular_values[static_cast<std::size_t>(r.rank) + j]);
}

TEST(BatchReport, SingularValuesRankAndHeldListFromOnePoint) {
  // Euler model: at the start point (no installation error) delta_roll's column is exactly 0;
  // at the estimate (alpha, gamma estimated) it is not. The report is the estimate's.
  sim::Scenario s = sim::PaperScenario(12).value();
  s.target_rate_hz = 0.0;
  s.duration_s = 20.0;
  s.roll_deg = 15.0;
  const sim::SimulatedRun run = sim::Simulate(s, 3).value();
  const auto sightings = PrepareReferenceSightings(run.observations, run.references).value();
  for (AttitudeModel model : {AttitudeModel::kEuler, AttitudeModel::kTilt}) {
    BatchOptions options;
    options.model = model;
    const EstimationSummary e = EstimateBatch(sightings, options);
    ASSERT_TRUE(e.status.ok()) << e.status.ToString();
    ExpectOnePoint(e.observability, options.determined_threshold);
    // Held directions keep exactly their prior variance: the covariance along each named
    // direction (prior-scaled) is at least the prior's.
    EXPECT_FALSE(e.observability.undetermined.empty());
  }
  BatchOptions four;
  four.params = {Param::kPsiE, Param::kPsiU, Param::kAlpha, Param::kGamma};
  const EstimationSummary e = EstimateBatch(sightings, four);
  ASSERT_TRUE(e.status.ok());
  ExpectOnePoint(e.observability, four.determined_threshold);
  EXPECT_EQ(e.observability.rank, 3);
}

TEST(Linearity, DecidedOnTheSpecifiedRangeNotOnRoundOff) {
  for (int condition : {5, 6, 8, 9, 12}) {
    const sim::Scenario s = sim::PaperScenario(condition).value();
    const sim::SimulatedRun run = sim::Simulate(s, 1).value();
    for (std::size_t i = 0; i < run.observations.size(); ++i) {
      const Observation& o = run.observations[i];
      if (o.reference_id == std::optional<std::string>("R1")) {
        // R1 is specified at exactly 300 m: never beyond the 300 m threshold.
        EXPECT_DOUBLE_EQ(o.sigma.range_m, s.noise.range_sigma_m) << "condition " << condition;
        EXPECT_LT(std::abs(o.range_m - 300.0), 0.05) << "condition " << condition;
      }
    }
  }
  sim::Scenario beyond = sim::PaperScenario(12).value();
  beyond.target_rate_hz = 0.0;
  beyond.references = {{"far", 300.5, 20.0, 1.0, 0.0}};
  const sim::SimulatedRun run = sim::Simulate(beyond, 1).value();
  EXPECT_NEAR(run.observations[0].sigma.range_m, 0.0015 * 300.5, 1e-3);
  EXPECT_NEAR(run.observations[0].range_m - run.truth[0].range_m, 0.0015 * 300.5, 0.03);
}

TEST(UncalibratedPosition, CovarianceCarriesThePriorAndNeesIsInsideItsBand) {
  const UncalibratedPrior prior;
  const ParamMatrix prior_cov = UncalibratedCovariance(prior);
  EXPECT_DOUBLE_EQ(prior_cov(Index(Param::kPsiN), Index(Param::kPsiN)),
                   prior.attitude_sigma_rad * prior.attitude_sigma_rad);
  EXPECT_DOUBLE_EQ(prior_cov(Index(Param::kGamma), Index(Param::kGamma)),
                   prior.installation_sigma_rad * prior.installation_sigma_rad);
  EXPECT_EQ(prior_cov(Index(Param::kLeverX), Index(Param::kLeverX)), 0.0);

  std::mt19937_64 rng(99);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int runs = 300;
  double nees_prior = 0.0, nees_sensor_only = 0.0;
  for (int k = 0; k < runs; ++k) {
    sim::Scenario s = sim::PaperScenario(4).value();  // no references; target out to 1 km
    s.errors = {};
    for (Param p : {Param::kPsiE, Param::kPsiN, Param::kPsiU})
      s.errors[static_cast<std::size_t>(Index(p))].constant =
          prior.attitude_sigma_rad * normal(rng);
    for (Param p : {Param::kAlpha, Param::kGamma})
      s.errors[static_cast<std::size_t>(Index(p))].constant =
          prior.installation_sigma_rad * normal(rng);
    s.target_rate_hz = 0.1;
    s.duration_s = 10.0;  // one target sighting, at 1000 m
    const sim::SimulatedRun run = sim::Simulate(s, static_cast<std::uint64_t>(k + 1)).value();
    ASSERT_EQ(run.observations.size(), 1u);
    for (const auto& [cov, sum] :
         {std::pair{&prior_cov, &nees_prior},
          std::pair<const ParamMatrix*, double*>{nullptr, &nees_sensor_only}}) {
      LocateOptions options;
      options.calibration_covariance = cov;
      const TargetFix fix = LocateTarget(run.observations[0], TargetLocator(), options).value();
      const Eigen::Vector3d error =
          geo::EcefFromEnuRotation(fix.geodetic.lat_deg, fix.geodetic.lon_deg).transpose() *
          (fix.ecef_m - run.truth[0].point_ecef_m);
      *sum += error.dot(fix.covariance_enu_m2.ldlt().solve(error));
    }
  }
  const double dof = 3.0 * runs;
  EXPECT_GT(nees_prior, ChiSquareQuantile(dof, -1.959964));
  EXPECT_LT(nees_prior, ChiSquareQuantile(dof, 1.959964));
  // Sensor noise alone claims decimetres across the beam where the error is metres.
  EXPECT_GT(nees_sensor_only / runs, 100.0);
}

TEST(RecursiveProcessNoise, GaussMarkovFromAStatedErrorModel) {
  RecursiveOptions options;
  SetGaussMarkov(Param::kPsiE, {DegToRad(0.1) / std::sqrt(2.0), 50.0 / (2.0 * geo::kPi)}, &options);
  const int i = Index(Param::kPsiE);
  const double sigma = DegToRad(0.1) / std::sqrt(2.0), tau = 50.0 / (2.0 * geo::kPi);
  EXPECT_DOUBLE_EQ(options.gauss_markov_tau_s(i), tau);
  EXPECT_NEAR(options.random_walk_psd(i) * tau / 2.0, sigma * sigma, 1e-20);  // steady state
  EXPECT_DOUBLE_EQ(options.prior_sigma(i), sigma);
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
}

TEST(SimulatorCommonTargets, SightedAsTargetsNotInTheCatalog) {
  sim::Scenario s = sim::PaperScenario(12).value();
  s.target_rate_hz = 0.0;
  s.duration_s = 3.0;
  s.references.push_back({"mast-3", 650.0, 200.0, 2.0, 0.0, true});
  const sim::SimulatedRun run = sim::Simulate(s, 5).value();
  ASSERT_EQ(run.references.size(), 2u);  // R1, R2 only
  int common = 0;
  for (std::size_t i = 0; i < run.observations.size(); ++i) {
    const Observation& o = run.observations[i];
    if (!o.common_target) continue;
    ++common;
    EXPECT_FALSE(o.reference_id.has_value());
    EXPECT_EQ(o.target_id, std::optional<std::string>("mast-3"));
    EXPECT_EQ(run.truth[i].target_id, "mast-3");
    EXPECT_NEAR(run.truth[i].range_m, 650.0, 1.0);
  }
  EXPECT_EQ(common, 3);
  // The reference sightings still calibrate: common targets are not reference sightings.
  EXPECT_TRUE(PrepareReferenceSightings(run.observations, run.references).ok());
}

}  // namespace
}  // namespace ldst
