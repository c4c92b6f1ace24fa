// Estimators: recovery from noiseless data, the observability facts of docs/model.md section 3,
// the robust loss, degenerate input, the recursive filter and covariance consistency (NEES).
#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "estimation/batch_estimator.hpp"
#include "estimation/paper_estimator.hpp"
#include "estimation/recursive_estimator.hpp"
#include "sim/simulator.hpp"

namespace ldst {
namespace {

using geo::DegToRad;

sim::Scenario NoiselessScenario(std::vector<sim::ReferenceSpec> references) {
  sim::Scenario s = sim::PaperScenario(5).value();
  s.noise = {};
  s.noise.gnss_sigma_m = 0.0;
  s.noise.range_sigma_m = 0.0;
  s.noise.range_linearity = 0.0;
  s.target_rate_hz = 0.0;
  s.duration_s = 10.0;
  s.references = std::move(references);
  return s;
}

// Noiseless readings, but told the sensors' usual sigmas so the fit has weights.
std::vector<ReferenceSighting> Sightings(const sim::Scenario& s, std::uint64_t seed = 1) {
  sim::SimulatedRun run = sim::Simulate(s, seed).value();
  for (Observation& o : run.observations) {
    if (o.sigma.position_m == 0.0) o.sigma.position_m = 0.2;
    if (o.sigma.range_m == 0.0) o.sigma.range_m = 0.005;
  }
  return PrepareReferenceSightings(run.observations, run.references).value();
}

// Four references with strong elevations: pitch diversity separates psi_u from gamma.
const std::vector<sim::ReferenceSpec> kWideGeometry = {{"A", 120.0, 20.0, 35.0, 0.0},
                                                       {"B", 300.0, 110.0, -30.0, 0.0},
                                                       {"C", 200.0, 200.0, 10.0, 0.0},
                                                       {"D", 80.0, 300.0, 50.0, 0.0}};

bool NamesBoth(const ObservabilityReport& report, Param a, Param b) {
  for (const ParamCombination& c : report.undetermined) {
    bool has_a = false, has_b = false;
    for (const auto& [p, coefficient] : c.terms) {
      if (std::abs(coefficient) > 0.3) {
        has_a |= p == a;
        has_b |= p == b;
      }
    }
    if (has_a && has_b) return true;
  }
  return false;
}

TEST(BatchEstimator, RecoversObservableParametersFromNoiselessDataTo1e9) {
  sim::Scenario s = NoiselessScenario(kWideGeometry);
  s.duration_s = 60.0;
  s.errors[Index(Param::kPsiN)].constant = DegToRad(-0.07);
  s.errors[Index(Param::kRangeBias)].constant = 0.03;
  const std::vector<ReferenceSighting> sightings = Sightings(s);
  BatchOptions options;
  options.params = {Param::kPsiE,  Param::kPsiN,  Param::kPsiU,
                    Param::kAlpha, Param::kGamma, Param::kRangeBias};
  options.apply_prior = false;
  const EstimationSummary summary = EstimateBatch(sightings, options);
  ASSERT_TRUE(summary.status.ok()) << summary.status.ToString();
  EXPECT_EQ(summary.termination, Termination::kConverged);
  EXPECT_EQ(summary.observability.rank, 6) << summary.Report();
  const ParamVector truth = sim::DeterministicErrorsAt(s, 0.0);
  for (Param p : options.params) {
    EXPECT_NEAR(summary.estimate(Index(p)), truth(Index(p)), IsAngle(p) ? 1e-9 : 1e-8)
        << ParamName(p);
  }
  EXPECT_LT(summary.final_cost, 1e-12);
}

TEST(BatchEstimator, EulerModelRecoversWithRollAndPitchDiversity) {
  sim::Scenario s = NoiselessScenario(kWideGeometry);
  s.duration_s = 60.0;
  s.roll_deg = 15.0;
  s.errors[Index(Param::kPsiE)] = {};
  s.errors[Index(Param::kPsiU)] = {};
  s.errors[Index(Param::kDeltaHeading)].constant = DegToRad(0.2);
  s.errors[Index(Param::kDeltaPitch)].constant = DegToRad(0.1);
  s.errors[Index(Param::kDeltaRoll)].constant = DegToRad(-0.3);
  BatchOptions options;
  options.model = AttitudeModel::kEuler;
  options.apply_prior = false;
  const EstimationSummary summary = EstimateBatch(Sightings(s), options);
  ASSERT_TRUE(summary.status.ok());
  // Observable combinations are recovered: the beam of every sighting is fitted exactly.
  EXPECT_LT(summary.final_cost, 1e-12) << summary.Report();
}

TEST(Observability, BetaNeverShows) {
  sim::Scenario s = NoiselessScenario(kWideGeometry);
  BatchOptions options;
  options.params = {Param::kPsiE,  Param::kPsiN, Param::kPsiU,
                    Param::kAlpha, Param::kBeta, Param::kGamma};
  const EstimationSummary summary = EstimateBatch(Sightings(s), options);
  ASSERT_FALSE(summary.observability.undetermined.empty());
  bool beta_named = false;
  for (const auto& c : summary.observability.undetermined)
    for (const auto& [p, coefficient] : c.terms)
      beta_named |= p == Param::kBeta && std::abs(coefficient) > 0.99;
  EXPECT_TRUE(beta_named) << summary.Report();
  EXPECT_EQ(summary.estimate(Index(Param::kBeta)), 0.0);  // held at its prior
}

TEST(Observability, HeadingErrorAndGammaInseparableNearLevel) {
  const sim::Scenario s = sim::PaperScenario(5).value();  // references at +1 and -0.5 deg
  sim::Scenario quiet = NoiselessScenario(s.references);
  BatchOptions options;  // tilt with psi_n held (two headings cannot also give psi_n)
  options.params = {Param::kPsiE, Param::kPsiU, Param::kAlpha, Param::kGamma};
  const EstimationSummary summary = EstimateBatch(Sightings(quiet), options);
  EXPECT_TRUE(NamesBoth(summary.observability, Param::kPsiU, Param::kGamma)) << summary.Report();
  // Their difference (the beam's heading error, dH_gamma) is determined, up to the leak of the
  // held direction, which pitch tilts slightly off psi_u + gamma.
  const ParamVector truth = sim::DeterministicErrorsAt(quiet, 0.0);
  const double combined =
      summary.estimate(Index(Param::kGamma)) - summary.estimate(Index(Param::kPsiU));
  EXPECT_NEAR(combined, truth(Index(Param::kGamma)) - truth(Index(Param::kPsiU)), 1e-6);
}

TEST(Observability, EulerPitchBiasAndAlphaAreTheSameAtZeroRoll) {
  sim::Scenario s = NoiselessScenario(kWideGeometry);
  BatchOptions options;
  options.model = AttitudeModel::kEuler;
  const EstimationSummary summary = EstimateBatch(Sightings(s), options);
  EXPECT_TRUE(NamesBoth(summary.observability, Param::kDeltaPitch, Param::kAlpha))
      << summary.Report();
  EXPECT_LT(summary.observability.numerical_rank, 5);
}

TEST(Observability, HeadingsNeededToSeparateTiltFromAlpha) {
  // The scenario's gamma and psi_u are not in these sets, so every sighting misfits by metres:
  // without a robust loss none is excluded, and the report (taken at the estimate, on the
  // inliers) shows the geometry's rank.
  BatchOptions three;
  three.loss = RobustLoss::kNone;
  three.params = {Param::kPsiE, Param::kPsiN, Param::kAlpha};
  BatchOptions two = three;
  two.params = {Param::kPsiE, Param::kAlpha};
  // Two headings whose cosines differ: psi_e and alpha separate with psi_n held.
  // Level sightings: psi_e and psi_n show only in the vertical residual.
  const auto pair = Sightings(NoiselessScenario({{"A", 300, 20, 0, 0}, {"B", 280, 110, 0, 0}}));
  EXPECT_EQ(EstimateBatch(pair, two).observability.rank, 2);
  EXPECT_EQ(EstimateBatch(pair, three).observability.rank, 2);  // psi_n too: one short
  // 30 and -30 deg: same cosine, singular.
  const auto mirrored = Sightings(NoiselessScenario({{"A", 300, 30, 0, 0}, {"B", 280, -30, 0, 0}}));
  EXPECT_EQ(EstimateBatch(mirrored, two).observability.rank, 1);
  // Three distinct headings separate psi_e, psi_n and alpha.
  const auto triple = Sightings(
      NoiselessScenario({{"A", 300, 20, 0, 0}, {"B", 280, 110, 0, 0}, {"C", 250, 250, 0, 0}}));
  EXPECT_EQ(EstimateBatch(triple, three).observability.rank, 3);
}

TEST(PaperEstimator, OneSightingCannotSolveThreeUnknowns) {
  const auto sightings = Sightings(NoiselessScenario({{"A", 300, 20, 1, 0}}));
  const std::vector<ReferenceSighting> one(sightings.begin(), sightings.begin() + 1);
  const EstimationSummary summary = EstimatePaper(one);
  EXPECT_EQ(summary.status.code(), StatusCode::kFailedPrecondition);
  EXPECT_LT(summary.observability.numerical_rank, 3);
  // Two sightings on one bearing: still singular.
  const std::vector<ReferenceSighting> same(sightings.begin(), sightings.begin() + 2);
  EXPECT_EQ(EstimatePaper(same).status.code(), StatusCode::kFailedPrecondition);
}

TEST(PaperEstimator, ExactToItsSecondOrderLinearisationError) {
  const sim::Scenario s = NoiselessScenario(sim::PaperScenario(5).value().references);
  const EstimationSummary summary = EstimatePaper(Sightings(s));
  ASSERT_TRUE(summary.status.ok()) << summary.status.ToString();
  const ParamVector truth = sim::DeterministicErrorsAt(s, 0.0);
  const Eigen::Vector3d x = PaperUnknownsOf(summary.estimate);
  const double dphi = truth(Index(Param::kPsiE));
  const double dh_gamma = -truth(Index(Param::kPsiU)) + truth(Index(Param::kGamma));
  const double alpha = truth(Index(Param::kAlpha));
  const double second_order =
      std::pow(std::max({std::abs(dphi), std::abs(dh_gamma), std::abs(alpha)}), 2);
  EXPECT_NEAR(x(0), dphi, 3 * second_order);
  EXPECT_NEAR(x(1), dh_gamma, 3 * second_order);
  EXPECT_NEAR(x(2), alpha, 3 * second_order);
  EXPECT_GT(std::abs(x(0) - dphi) + std::abs(x(2) - alpha), 1e-12);  // it is linear, not exact
}

TEST(BatchEstimator, RobustLossSurvivesOneWrongSightingAmongTen) {
  sim::Scenario s = sim::PaperScenario(5).value();
  s.target_rate_hz = 0.0;
  s.duration_s = 5.0;  // 5 epochs x 2 references = 10 sightings
  sim::SimulatedRun run = sim::Simulate(s, 3).value();
  ASSERT_EQ(run.observations.size(), 10u);
  run.observations[4].reference_id = run.observations[4].reference_id == "R1" ? "R2" : "R1";
  const auto sightings = PrepareReferenceSightings(run.observations, run.references).value();
  BatchOptions options;
  options.params = {Param::kPsiE, Param::kPsiU, Param::kAlpha};
  const ParamVector truth = run.truth[0].errors;
  auto error_rad = [&](const EstimationSummary& e) {
    const Eigen::Vector3d x = PaperUnknownsOf(e.estimate);
    return (x - Eigen::Vector3d(truth(Index(Param::kPsiE)),
                                -truth(Index(Param::kPsiU)) + truth(Index(Param::kGamma)),
                                truth(Index(Param::kAlpha))))
        .norm();
  };
  const EstimationSummary robust = EstimateBatch(sightings, options);
  ASSERT_TRUE(robust.status.ok());
  EXPECT_EQ(robust.outliers, 1) << robust.Report();
  EXPECT_TRUE(robust.sightings[4].outlier);
  EXPECT_LT(error_rad(robust), 1.5e-3);
  options.loss = RobustLoss::kNone;
  EXPECT_GT(error_rad(EstimateBatch(sightings, options)), 5e-3);
}

TEST(Estimators, DegenerateInputIsAClearError) {
  EXPECT_EQ(EstimateBatch({}, BatchOptions{}).status.code(), StatusCode::kFailedPrecondition);
  BatchOptions bad;
  bad.loss_scale = -1.0;
  const auto sightings = Sightings(NoiselessScenario({{"A", 300, 20, 1, 0}}));
  EXPECT_EQ(EstimateBatch(sightings, bad).status.code(), StatusCode::kInvalidArgument);

  sim::SimulatedRun run = sim::Simulate(NoiselessScenario({{"A", 300, 20, 1, 0}}), 1).value();
  run.observations[0].range_m = std::nan("");
  auto prepared = PrepareReferenceSightings(run.observations, run.references);
  ASSERT_FALSE(prepared.ok());
  EXPECT_NE(prepared.status().message().find("range_m"), std::string::npos);
  run = sim::Simulate(NoiselessScenario({{"A", 300, 20, 1, 0}}), 1).value();
  run.references[0].position = run.observations[0].observer;
  prepared = PrepareReferenceSightings(run.observations, run.references);
  ASSERT_FALSE(prepared.ok());
  EXPECT_NE(prepared.status().message().find("at the observer"), std::string::npos);
  run = sim::Simulate(NoiselessScenario({{"A", 300, 20, 1, 0}}), 1).value();
  run.observations[0].reference_id = "nope";
  EXPECT_NE(PrepareReferenceSightings(run.observations, run.references)
                .status()
                .message()
                .find("catalog"),
            std::string::npos);
  // All sightings on one bearing: a rank-deficient report, prior held, never garbage.
  const EstimationSummary one_bearing = EstimateBatch(sightings, BatchOptions{});
  ASSERT_TRUE(one_bearing.status.ok());
  EXPECT_LT(one_bearing.observability.rank, 5);
  EXPECT_FALSE(one_bearing.observability.undetermined.empty());
  EXPECT_TRUE(one_bearing.estimate.allFinite());
  EXPECT_TRUE(one_bearing.covariance.allFinite());
}

TEST(RecursiveEstimator, TracksSinusoidalAttitudeErrorsWithConstantInstallation) {
  sim::Scenario s = sim::PaperScenario(8).value();
  s.target_rate_hz = 0.0;
  s.reference_rate_hz = 2.0;
  const sim::SimulatedRun run = sim::Simulate(s, 11).value();
  const auto sightings = PrepareReferenceSightings(run.observations, run.references).value();
  RecursiveOptions options;
  options.params = {Param::kPsiE, Param::kPsiU, Param::kAlpha};
  const double q = 1e-7;  // rad^2/s: the best of 1e-8 .. 1e-5 for this signal
  options.random_walk_psd(Index(Param::kPsiE)) = q;
  options.random_walk_psd(Index(Param::kPsiU)) = q;
  RecursiveEstimator filter = RecursiveEstimator::Create(options).value();
  double sum_sq = 0.0;
  int n = 0;
  for (const ReferenceSighting& sighting : sightings) {
    ASSERT_TRUE(filter.Update(sighting).ok());
    const ParamVector truth = run.truth[sighting.source_index].errors;
    if (sighting.observation.stamp_s > 20.0) {
      const double e = filter.estimate()(Index(Param::kPsiE)) - truth(Index(Param::kPsiE));
      sum_sq += e * e;
      ++n;
    }
  }
  // A pair of sightings alone leaves ~0.04 deg of noise on psi_e; the filter halves it.
  EXPECT_LT(std::sqrt(sum_sq / n), DegToRad(0.025));
  EXPECT_NEAR(filter.estimate()(Index(Param::kAlpha)), DegToRad(-0.2), DegToRad(0.02));
  EXPECT_EQ(filter.rejected(), 0);
}

// Wilson-Hilferty chi-square quantile; accurate to ~1e-3 relative for hundreds of dof.
double ChiSquareQuantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

TEST(BatchEstimator, CovarianceIsConsistentOver200MonteCarloRuns) {
  sim::Scenario s = sim::PaperScenario(5).value();
  s.errors[Index(Param::kGamma)] = {};  // the 3-parameter model is then exact
  s.target_rate_hz = 0.0;
  s.duration_s = 10.0;
  BatchOptions options;
  options.params = {Param::kPsiE, Param::kPsiU, Param::kAlpha};
  options.apply_prior = false;
  const int runs = 200;
  double nees_sum = 0.0;
  for (int seed = 1; seed <= runs; ++seed) {
    const sim::SimulatedRun run = sim::Simulate(s, static_cast<std::uint64_t>(seed)).value();
    const EstimationSummary e =
        EstimateBatch(PrepareReferenceSightings(run.observations, run.references).value(), options);
    Eigen::Vector3d error;
    Eigen::Matrix3d cov;
    for (int r = 0; r < 3; ++r) {
      error(r) =
          e.estimate(Index(options.params[r])) - run.truth[0].errors(Index(options.params[r]));
      for (int c = 0; c < 3; ++c)
        cov(r, c) = e.covariance(Index(options.params[r]), Index(options.params[c]));
    }
    nees_sum += error.dot(cov.ldlt().solve(error));
  }
  const double dof = 3.0 * runs;
  EXPECT_GT(nees_sum, ChiSquareQuantile(dof, -1.959964));
  EXPECT_LT(nees_sum, ChiSquareQuantile(dof, 1.959964));
}

}  // namespace
}  // namespace ldst
