// The network estimator against simulator truth: recovery, the gauge cases, a target that
// constrains nothing, a mis-tagged sighting, moving targets per epoch, constant-velocity
// targets, bad input.
#include "estimation/network_estimator.hpp"

#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "sim/network_scenario.hpp"

namespace ldst {
namespace {

struct Case {
  NetworkProblem problem;
  sim::NetworkScenario scenario;
  sim::SimulatedRun run;
};

// `moving`: points given a constant velocity (ENU at the point, m/s) before the simulation;
// `linear_lds`: no LDS linearity error. Each tracker states its LDS's linearity bound, and with
// the default parameter set estimates its range scale, which carries that linearity.
Case MakeCase(const sim::NetworkFamily& family, AttitudeModel model, std::uint64_t seed,
              std::vector<Param> params = {},
              const std::map<std::string, Eigen::Vector3d>& moving = {}, bool linear_lds = false) {
  Case c;
  c.scenario = sim::NetworkFamilyScenario(family, seed).value();
  for (sim::NetworkPointSim& point : c.scenario.points)
    if (auto v = moving.find(point.id); v != moving.end()) point.velocity_enu_mps = v->second;
  if (linear_lds)
    for (sim::NetworkTrackerSim& tracker : c.scenario.trackers) tracker.noise.range_linearity = 0.0;
  c.run = sim::SimulateNetwork(c.scenario, seed).value();
  for (const sim::NetworkTrackerSim& t : c.scenario.trackers) {
    NetworkTrackerSpec spec;
    spec.tracker_id = t.tracker_id;
    spec.model = model;
    spec.params = params;
    spec.lds.range_linearity = std::abs(t.noise.range_linearity);
    spec.lds.linearity_threshold_m = t.noise.linearity_threshold_m;
    c.problem.trackers.push_back(spec);
  }
  c.problem.sightings = c.run.observations;
  c.problem.references = c.run.references;
  return c;
}

// The truth of the paper model's unknowns: psi_u absorbs gamma (the beam's heading error); the
// range scale is the LDS's linearity (all the sightings are beyond its threshold).
ParamVector PaperTruth(const sim::NetworkTrackerSim& tracker) {
  ParamVector truth = tracker.errors;
  truth(Index(Param::kPsiU)) -= tracker.errors(Index(Param::kGamma));
  truth(Index(Param::kRangeScale)) = tracker.noise.range_linearity;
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
  EXPECT_EQ(s.observability.parameters, 12);  // 3 x (psi_e, psi_u, alpha, range_scale)
  EXPECT_EQ(s.observability.rank, 12) << s.observability.ToString();
  EXPECT_TRUE(s.observability.undetermined.empty());
  EXPECT_TRUE(s.outliers.empty());
  EXPECT_TRUE(s.unconstraining_targets.empty());
  ASSERT_EQ(s.trackers.size(), 3u);
  for (std::size_t t = 0; t < 3; ++t) {
    const EstimationSummary& summary = s.trackers[t].summary;
    EXPECT_TRUE(summary.IsSolutionUsable());
    const ParamVector truth = PaperTruth(c.scenario.trackers[t]);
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
  EXPECT_EQ(s.observability.rank, 7) << s.observability.ToString();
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
  EXPECT_EQ(s.observability.rank, 12);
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
  const ParamVector truth = PaperTruth(c.scenario.trackers[1]);
  const EstimationSummary& b = s.trackers[1].summary;
  EXPECT_NEAR(b.estimate(Index(Param::kAlpha)), truth(Index(Param::kAlpha)),
              4.5 * std::sqrt(b.covariance(Index(Param::kAlpha), Index(Param::kAlpha))));
  EXPECT_GE(b.outliers, 1);
}

// Under heavy damping every step is short: the solver goes on until the damping is low, and
// reaches the same estimate as from the default damping (before issue 24 a rejected short step
// at any damping ended the stage "converged").
TEST(NetworkEstimator, AHeavilyDampedShortStepIsNotConvergence) {
  const Case c = MakeCase({3, 20, 0, false, 5}, AttitudeModel::kPaper, 7);
  const NetworkSolution plain = EstimateNetwork(c.problem);
  ASSERT_TRUE(plain.IsSolutionUsable());
  NetworkOptions damped;
  damped.initial_lambda = 1e8;
  const NetworkSolution s = EstimateNetwork(c.problem, damped);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.Report();
  EXPECT_EQ(s.termination, Termination::kConverged) << s.message;
  EXPECT_GT(s.iterations, plain.iterations);
  for (std::size_t t = 0; t < 3; ++t)
    for (Param p : s.trackers[t].summary.estimated) {
      const EstimationSummary& a = plain.trackers[t].summary;
      EXPECT_NEAR(s.trackers[t].summary.estimate(Index(p)), a.estimate(Index(p)),
                  1e-3 * std::sqrt(a.covariance(Index(p), Index(p))))
          << ParamName(p);
    }
}

// The held directions are those of the inliers: two static trackers and one surveyed point have
// no gauge, but when every sighting of the point is an outlier (its catalog position is 300 m
// off) the refit has two trackers alone, and the common rotation about their baseline is held
// and named again (before issue 24 the basis came from the start, with the point, and the
// rotation was "determined" by the prior alone).
TEST(NetworkEstimator, TheGaugeIsRecomputedOnTheInliersAfterOutliers) {
  Case c = MakeCase({2, 15, 1, false, 5}, AttitudeModel::kPaper, 23);
  const NetworkSolution with_point = EstimateNetwork(c.problem);
  ASSERT_TRUE(with_point.IsSolutionUsable());
  EXPECT_TRUE(with_point.observability.undetermined.empty()) << with_point.Report();
  ASSERT_EQ(c.problem.references.size(), 1u);
  c.problem.references[0].position.height_m += 300.0;
  const NetworkSolution s = EstimateNetwork(c.problem);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.Report();
  EXPECT_EQ(s.outliers.size(), 10u) << s.Report();  // 5 sightings of R1 by each tracker
  EXPECT_TRUE(HasGauge(s, "common rotation about the baseline trk-a\u2013trk-b")) << s.Report();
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
  EXPECT_EQ(s.observability.rank, 12);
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

  NetworkProblem bad_linearity = c.problem;
  bad_linearity.trackers[1].lds.range_linearity = -0.001;
  s = EstimateNetwork(bad_linearity);
  EXPECT_EQ(s.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status.message().find("trk-b: range_linearity"), std::string::npos)
      << s.status.message();

  NetworkOptions options;
  options.max_iterations = 0;
  s = EstimateNetwork(c.problem, options);
  EXPECT_EQ(s.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status.message().find("max_iterations"), std::string::npos);
  EXPECT_FALSE(s.IsSolutionUsable());
}

// A stated range sigma that leaves the linearity bound out (5 mm where 0.15 % of 1 km is
// 1.5 m) is a warning naming the tracker, and the bound is added to it in full, not capped at
// the stated sigma: the target covariances grow to carry the shared bias.
TEST(NetworkEstimator, AStatedSigmaLeavingTheLinearityOutIsAWarningNotACap) {
  Case c = MakeCase({3, 20, 0, false, 5}, AttitudeModel::kPaper, 7,
                    DefaultParams(AttitudeModel::kPaper));
  const NetworkSolution stated = EstimateNetwork(c.problem);
  ASSERT_TRUE(stated.IsSolutionUsable());
  EXPECT_TRUE(stated.warnings.empty()) << stated.warnings.front();
  for (Observation& o : c.problem.sightings) o.sigma.range_m = 0.005;  // noise only
  const NetworkSolution left_out = EstimateNetwork(c.problem);
  ASSERT_TRUE(left_out.IsSolutionUsable());
  ASSERT_EQ(left_out.warnings.size(), 3u);
  EXPECT_NE(left_out.warnings[0].find("tracker trk-a"), std::string::npos) << left_out.warnings[0];
  EXPECT_NE(left_out.warnings[0].find("linearity bound"), std::string::npos);
  EXPECT_NE(left_out.Report().find("warning: tracker trk-b"), std::string::npos);
  // With the bias added in full (1.5 m at 1 km) the target sigmas are metres, not the
  // centimetres a cap at the stated 5 mm would give.
  double trace = 0.0;
  for (const NetworkTargetEstimate& t : left_out.targets) trace += t.covariance_enu_m2.trace();
  EXPECT_GT(std::sqrt(trace / 20.0), 0.3);
}

const NetworkTargetEstimate* FindTarget(const NetworkSolution& s, const std::string& id) {
  for (const NetworkTargetEstimate& t : s.targets)
    if (t.target_id == id) return &t;
  return nullptr;
}

// T01 drives at 4 m/s east, 3 m/s north, 0.2 m/s up (its ENU) over the 100 s run.
const Eigen::Vector3d kTrackVelocityEnuMps(4.0, 3.0, 0.2);

TEST(NetworkEstimator, AConstantVelocityTargetIsRecoveredWithinThreeSigma) {
  // Without the LDS linearity error, which biases every target by up to 2.7 m at 1.8 km.
  Case c = MakeCase({3, 10, 0, false, 20}, AttitudeModel::kPaper, 31, {},
                    {{"T01", kTrackVelocityEnuMps}}, /*linear_lds=*/true);
  c.problem.constant_velocity_targets = {"T01"};
  const NetworkSolution s = EstimateNetwork(c.problem);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.Report();
  EXPECT_EQ(s.observability.rank, 12) << s.observability.ToString();
  EXPECT_LE(s.outliers.size(), 2u) << s.Report();
  const NetworkTargetEstimate* track = FindTarget(s, "T01");
  ASSERT_NE(track, nullptr);
  ASSERT_TRUE(track->constant_velocity);
  EXPECT_EQ(track->trackers, 3);
  const sim::NetworkPointSim& truth = c.scenario.points[0];
  ASSERT_EQ(truth.id, "T01");
  // Position at its reference stamp (the mean stamp), velocity: each ENU axis within 3 sigma.
  const Eigen::Vector3d true_ecef_m =
      geo::EcefFromGeodetic(sim::PointPositionAt(truth, track->stamp_s));
  const Eigen::Matrix3d e_R_t =
      geo::EcefFromEnuRotation(track->geodetic.lat_deg, track->geodetic.lon_deg);
  const Eigen::Matrix3d e_R_p =
      geo::EcefFromEnuRotation(truth.position.lat_deg, truth.position.lon_deg);
  const Eigen::Vector3d position_error_enu_m = e_R_t.transpose() * (track->ecef_m - true_ecef_m);
  const Eigen::Vector3d velocity_error_enu_mps =
      e_R_t.transpose() * (track->velocity_ecef_mps - e_R_p * kTrackVelocityEnuMps);
  for (int axis = 0; axis < 3; ++axis) {
    const double sigma_m = std::sqrt(track->covariance_enu_m2(axis, axis));
    const double sigma_mps = std::sqrt(track->velocity_covariance_enu_m2ps2(axis, axis));
    EXPECT_GT(sigma_m, 0.0);
    EXPECT_GT(sigma_mps, 0.0);
    EXPECT_LT(sigma_mps, 0.1) << axis;
    EXPECT_LT(std::abs(position_error_enu_m(axis)), 3.0 * sigma_m) << axis;
    EXPECT_LT(std::abs(velocity_error_enu_mps(axis)), 3.0 * sigma_mps) << axis;
  }
  EXPECT_NEAR(track->velocity_enu_mps.norm(), kTrackVelocityEnuMps.norm(), 0.1);
  // The static targets and the trackers are as good as without the track.
  for (std::size_t t = 0; t < 3; ++t) {
    const EstimationSummary& summary = s.trackers[t].summary;
    const ParamVector truth_t = PaperTruth(c.scenario.trackers[t]);
    for (Param p : summary.estimated)
      EXPECT_NEAR(summary.estimate(Index(p)), truth_t(Index(p)),
                  4.5 * std::sqrt(summary.covariance(Index(p), Index(p))))
          << s.trackers[t].tracker_id << " " << ParamName(p);
  }
  const NetworkTargetEstimate* fixed = FindTarget(s, "T02");
  ASSERT_NE(fixed, nullptr);
  EXPECT_FALSE(fixed->constant_velocity);
  EXPECT_EQ(fixed->velocity_ecef_mps, Eigen::Vector3d::Zero());
  EXPECT_NE(s.Report().find("velocity ENU"), std::string::npos);
}

TEST(NetworkEstimator, AConstantVelocityTargetLeavesTheGaugeAsItIs) {
  const NetworkSolution plain =
      EstimateNetwork(MakeCase({2, 10, 0, false, 8}, AttitudeModel::kPaper, 37).problem);
  Case c = MakeCase({2, 10, 0, false, 8}, AttitudeModel::kPaper, 37, {},
                    {{"T02", kTrackVelocityEnuMps}});
  c.problem.constant_velocity_targets = {"T02"};
  const NetworkSolution s = EstimateNetwork(c.problem);
  ASSERT_TRUE(s.status.ok()) << s.status.ToString();
  EXPECT_EQ(s.observability.rank, plain.observability.rank) << s.observability.ToString();
  ASSERT_EQ(s.observability.undetermined.size(), 1u) << s.observability.ToString();
  EXPECT_TRUE(HasGauge(s, "common rotation about the baseline trk-a\u2013trk-b"))
      << s.observability.ToString();
  EXPECT_TRUE(HasGauge(plain, "common rotation about the baseline trk-a\u2013trk-b"));
}

TEST(NetworkEstimator, AConstantVelocityTargetFittedAsStaticIsFlagged) {
  // 1 m/s: about 50 m either side of its mean place over the run.
  const Case c = MakeCase({3, 10, 0, false, 20}, AttitudeModel::kPaper, 31, {},
                          {{"T01", Eigen::Vector3d(0.8, -0.6, 0.0)}});
  const NetworkSolution s = EstimateNetwork(c.problem);
  ASSERT_TRUE(s.status.ok()) << s.status.ToString();
  int of_track = 0, others = 0;
  for (std::size_t i : s.outliers)
    (c.problem.sightings[i].target_id == std::string("T01") ? of_track : others) += 1;
  EXPECT_GE(of_track, 30) << s.Report();  // of its 60 sightings
  EXPECT_LE(others, 2) << s.Report();
  // Marked, it fits.
  NetworkProblem marked = c.problem;
  marked.constant_velocity_targets = {"T01"};
  const NetworkSolution fit = EstimateNetwork(marked);
  ASSERT_TRUE(fit.status.ok()) << fit.status.ToString();
  EXPECT_LE(fit.outliers.size(), 2u) << fit.Report();
}

TEST(NetworkEstimator, ABadConstantVelocityTargetIsAnErrorNamingIt) {
  Case c = MakeCase({2, 3, 0, false, 2}, AttitudeModel::kPaper, 41);
  NetworkProblem unknown = c.problem;
  unknown.constant_velocity_targets = {"T99"};
  NetworkSolution s = EstimateNetwork(unknown);
  EXPECT_EQ(s.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status.message().find("T99"), std::string::npos) << s.status.message();

  NetworkProblem twice = c.problem;
  twice.constant_velocity_targets = {"T01"};
  twice.moving_targets_epoch_s["T01"] = 1.0;
  s = EstimateNetwork(twice);
  EXPECT_EQ(s.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status.message().find("also a moving target"), std::string::npos)
      << s.status.message();

  NetworkProblem instant = c.problem;
  instant.constant_velocity_targets = {"T01"};
  for (Observation& o : instant.sightings)
    if (o.target_id == std::string("T01")) o.stamp_s = 7.0;
  s = EstimateNetwork(instant);
  EXPECT_EQ(s.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status.message().find("share one stamp_s"), std::string::npos) << s.status.message();
}

}  // namespace
}  // namespace ldst
