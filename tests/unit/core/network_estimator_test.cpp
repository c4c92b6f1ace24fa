// The network estimator against simulator truth: recovery, the gauge cases, a target that
// constrains nothing, a mis-tagged sighting, moving targets per epoch, bad input.
#include "estimation/network_estimator.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "sim/network_scenario.hpp"

namespace ldst {
namespace {

struct Case {
  NetworkProblem problem;
  sim::NetworkScenario scenario;
  sim::SimulatedRun run;
};

Case MakeCase(const sim::NetworkFamily& family, AttitudeModel model, std::uint64_t seed,
              std::vector<Param> params = {}) {
  Case c;
  c.scenario = sim::NetworkFamilyScenario(family, seed).value();
  c.run = sim::SimulateNetwork(c.scenario, seed).value();
  for (const sim::NetworkTrackerSim& t : c.scenario.trackers) {
    NetworkTrackerSpec spec;
    spec.tracker_id = t.tracker_id;
    spec.model = model;
    spec.params = params;
    c.problem.trackers.push_back(spec);
  }
  c.problem.sightings = c.run.observations;
  c.problem.references = c.run.references;
  return c;
}

// The truth of the paper model's unknowns: psi_u absorbs gamma (the beam's heading error).
ParamVector PaperTruth(const ParamVector& errors) {
  ParamVector truth = errors;
  truth(Index(Param::kPsiU)) -= errors(Index(Param::kGamma));
  return truth;
}

bool HasGauge(const NetworkSolution& s, const std::string& words) {
  for (const NetworkGauge& g : s.observability.undetermined)
    if (g.description == words) return true;
  return false;
}

TEST(NetworkEstimator, ThreeTrackersRecoverTheirErrorsAndTheTargets) {
  const Case c = MakeCase({3, 20, 0, false, 5}, AttitudeModel::kPaper, 7);
  const NetworkSolution s = EstimateNetwork(c.problem);
  ASSERT_TRUE(s.status.ok()) << s.status.ToString();
  ASSERT_TRUE(s.IsSolutionUsable());
  EXPECT_EQ(s.observability.parameters, 9);
  EXPECT_EQ(s.observability.rank, 9) << s.observability.ToString();
  EXPECT_TRUE(s.observability.undetermined.empty());
  EXPECT_TRUE(s.outliers.empty());
  EXPECT_TRUE(s.unconstraining_targets.empty());
  ASSERT_EQ(s.trackers.size(), 3u);
  for (std::size_t t = 0; t < 3; ++t) {
    const EstimationSummary& summary = s.trackers[t].summary;
    EXPECT_TRUE(summary.IsSolutionUsable());
    const ParamVector truth = PaperTruth(c.scenario.trackers[t].errors);
    for (Param p : summary.estimated) {
      const double sigma = std::sqrt(summary.covariance(Index(p), Index(p)));
      EXPECT_GT(sigma, 0.0);
      EXPECT_LT(sigma, geo::DegToRad(0.02)) << ParamName(p);
      // 4.5 sigma: the range linearity error is systematic and is not in the model.
      EXPECT_NEAR(summary.estimate(Index(p)), truth(Index(p)), 4.5 * sigma)
          << s.trackers[t].tracker_id << " " << ParamName(p);
    }
  }
  ASSERT_EQ(s.targets.size(), 20u);
  for (const NetworkTargetEstimate& target : s.targets) {
    const auto& truth_point = std::find_if(c.scenario.points.begin(), c.scenario.points.end(),
                                           [&](const auto& p) { return p.id == target.target_id; });
    ASSERT_NE(truth_point, c.scenario.points.end());
    const Eigen::Vector3d error = target.ecef_m - geo::EcefFromGeodetic(truth_point->position);
    EXPECT_LT(error.norm(), 3.0) << target.target_id;
    EXPECT_EQ(target.trackers, 3);
    EXPECT_TRUE(target.constrains_trackers);
    EXPECT_GT(target.covariance_enu_m2.trace(), 0.0);
  }
  EXPECT_LT(s.final_cost, s.initial_cost);
}

TEST(NetworkEstimator, TwoStaticTrackersCannotSeeACommonRotationAboutTheirBaseline) {
  const Case c = MakeCase({2, 15, 0, false, 5}, AttitudeModel::kPaper, 11);
  const NetworkSolution s = EstimateNetwork(c.problem);
  ASSERT_TRUE(s.status.ok()) << s.status.ToString();
  EXPECT_EQ(s.observability.rank, 5) << s.observability.ToString();
  ASSERT_EQ(s.observability.undetermined.size(), 1u) << s.observability.ToString();
  EXPECT_TRUE(HasGauge(s, "common rotation about the baseline trk-a\u2013trk-b"))
      << s.observability.ToString();
  // The baseline runs east: the gauge is a common psi_e, held at its prior (0), so both
  // trackers' psi_e keep their mean (half the sum of the truths) out of the estimate.
  const NetworkGauge& gauge = s.observability.undetermined[0];
  ASSERT_GE(gauge.terms.size(), 2u);
  EXPECT_EQ(gauge.terms[0].param, Param::kPsiE);
  EXPECT_EQ(gauge.terms[1].param, Param::kPsiE);
  const double held = s.trackers[0].summary.estimate(Index(Param::kPsiE)) +
                      s.trackers[1].summary.estimate(Index(Param::kPsiE));
  EXPECT_NEAR(held, 0.0, geo::DegToRad(0.005));
  // Its sigma is the prior's.
  EXPECT_NEAR(std::sqrt(s.trackers[0].summary.covariance(0, 0)),
              geo::DegToRad(1.0) / std::sqrt(2.0), geo::DegToRad(0.02));
  EXPECT_NE(s.Report().find("common rotation about the baseline trk-a"), std::string::npos);
}

TEST(NetworkEstimator, TheTiltModelNamesTheSameGauge) {
  const Case c = MakeCase({2, 15, 0, false, 5}, AttitudeModel::kTilt, 12,
                          {Param::kPsiE, Param::kPsiN, Param::kPsiU, Param::kAlpha});
  const NetworkSolution s = EstimateNetwork(c.problem);
  ASSERT_TRUE(s.status.ok()) << s.status.ToString();
  EXPECT_TRUE(HasGauge(s, "common rotation about the baseline trk-a\u2013trk-b"))
      << s.observability.ToString();
}

TEST(NetworkEstimator, OneSurveyedPointOrAThirdTrackerOrAMovingTrackerRemovesTheGauge) {
  for (const sim::NetworkFamily& family :
       {sim::NetworkFamily{2, 15, 1, false, 5}, sim::NetworkFamily{3, 15, 0, false, 5},
        sim::NetworkFamily{2, 15, 0, true, 5}}) {
    const Case c = MakeCase(family, AttitudeModel::kPaper, 13);
    const NetworkSolution s = EstimateNetwork(c.problem);
    ASSERT_TRUE(s.status.ok()) << s.status.ToString();
    EXPECT_EQ(s.observability.rank, s.observability.parameters)
        << c.scenario.name << ": " << s.observability.ToString();
    EXPECT_TRUE(s.observability.undetermined.empty()) << c.scenario.name;
  }
}

TEST(NetworkEstimator, ATargetSeenByOneTrackerFromOnePlaceConstrainsNothing) {
  Case c = MakeCase({3, 10, 0, false, 5}, AttitudeModel::kPaper, 17);
  const NetworkSolution before = EstimateNetwork(c.problem);
  // T01 seen by trk-a only.
  std::vector<Observation> kept;
  for (const Observation& o : c.problem.sightings)
    if (!(o.target_id == std::string("T01") && o.tracker_id != "trk-a")) kept.push_back(o);
  c.problem.sightings = kept;
  const NetworkSolution s = EstimateNetwork(c.problem);
  ASSERT_TRUE(s.status.ok()) << s.status.ToString();
  ASSERT_EQ(s.unconstraining_targets.size(), 1u);
  EXPECT_EQ(s.unconstraining_targets[0], "T01");
  EXPECT_NE(s.Report().find("targets that constrain nothing"), std::string::npos);
  const auto lone = std::find_if(s.targets.begin(), s.targets.end(),
                                 [](const auto& t) { return t.target_id == "T01"; });
  ASSERT_NE(lone, s.targets.end());
  EXPECT_FALSE(lone->constrains_trackers);
  EXPECT_EQ(lone->trackers, 1);
  EXPECT_EQ(s.observability.rank, 9);
  // Its position is still estimated, and its sigma includes the calibration's uncertainty.
  EXPECT_GT(lone->covariance_enu_m2.trace(), 0.0);
  EXPECT_GT(before.observability.singular_values.back(), 0.0);
}

TEST(NetworkEstimator, AMisTaggedSightingIsAnOutlier) {
  Case c = MakeCase({3, 10, 0, false, 5}, AttitudeModel::kPaper, 19);
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < c.problem.sightings.size(); ++i)
    if (c.problem.sightings[i].target_id == std::string("T03") &&
        c.problem.sightings[i].tracker_id == "trk-b") {
      c.problem.sightings[i].target_id = "T04";
      wrong = i;
      break;
    }
  const NetworkSolution s = EstimateNetwork(c.problem);
  ASSERT_TRUE(s.status.ok()) << s.status.ToString();
  // The wrong one, and at most one false alarm (chi2 > 16.27 is 0.1 % of 150 sightings, but the
  // LDS linearity error is systematic and not modelled).
  ASSERT_GE(s.outliers.size(), 1u) << s.Report();
  EXPECT_LE(s.outliers.size(), 2u) << s.Report();
  EXPECT_NE(std::find(s.outliers.begin(), s.outliers.end(), wrong), s.outliers.end());
  const ParamVector truth = PaperTruth(c.scenario.trackers[1].errors);
  const EstimationSummary& b = s.trackers[1].summary;
  EXPECT_NEAR(b.estimate(Index(Param::kAlpha)), truth(Index(Param::kAlpha)),
              4.5 * std::sqrt(b.covariance(Index(Param::kAlpha), Index(Param::kAlpha))));
  EXPECT_GE(b.outliers, 1);
}

TEST(NetworkEstimator, AMovingTargetGetsOnePositionPerEpoch) {
  Case c = MakeCase({3, 10, 0, false, 4}, AttitudeModel::kPaper, 23);
  // T01 and T02 become one target jumping between their places: static, it cannot fit.
  for (Observation& o : c.problem.sightings)
    if (o.target_id == std::string("T01") || o.target_id == std::string("T02")) o.target_id = "MOV";
  c.problem.moving_targets_epoch_s["MOV"] = 0.5;  // sightings are 0.5 s apart per tracker
  const NetworkSolution s = EstimateNetwork(c.problem);
  ASSERT_TRUE(s.status.ok()) << s.status.ToString();
  EXPECT_TRUE(s.outliers.empty()) << s.Report();
  int epochs = 0;
  for (const NetworkTargetEstimate& t : s.targets) {
    if (t.target_id != "MOV") continue;
    ++epochs;
    EXPECT_EQ(t.trackers, 3);
    EXPECT_EQ(t.sightings, 3);
  }
  EXPECT_EQ(epochs, 8);  // 4 sightings of each place, one epoch each
  EXPECT_EQ(s.observability.rank, 9);
}

TEST(NetworkEstimator, BadInputIsAnErrorNamingIt) {
  Case c = MakeCase({2, 3, 0, false, 2}, AttitudeModel::kPaper, 29);
  NetworkProblem unknown = c.problem;
  unknown.sightings[1].tracker_id = "trk-z";
  NetworkSolution s = EstimateNetwork(unknown);
  EXPECT_EQ(s.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status.message().find("sighting 1"), std::string::npos) << s.status.message();
  EXPECT_NE(s.status.message().find("trk-z"), std::string::npos);

  NetworkProblem both = c.problem;
  both.sightings[0].reference_id = "R1";
  EXPECT_NE(EstimateNetwork(both).status.message().find("both target_id and reference_id"),
            std::string::npos);

  NetworkProblem bad_range = c.problem;
  bad_range.sightings[2].range_m = std::nan("");
  EXPECT_EQ(EstimateNetwork(bad_range).status.code(), StatusCode::kInvalidArgument);

  NetworkProblem none = c.problem;
  none.sightings.clear();
  EXPECT_EQ(EstimateNetwork(none).status.code(), StatusCode::kFailedPrecondition);

  NetworkOptions options;
  options.max_iterations = 0;
  s = EstimateNetwork(c.problem, options);
  EXPECT_EQ(s.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status.message().find("max_iterations"), std::string::npos);
  EXPECT_FALSE(s.IsSolutionUsable());
}

}  // namespace
}  // namespace ldst
