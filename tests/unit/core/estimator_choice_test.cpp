// Choosing and running an estimator (estimation/estimator_choice.hpp), and
// EstimationSummary::IsSolutionUsable.
#include "estimation/estimator_choice.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "model/param_set.hpp"
#include "sim/simulator.hpp"

namespace ldst {
namespace {

TEST(EstimatorChoice, AutoIsThePaperEstimatorOnlyForThePapersOwnSet) {
  EXPECT_EQ(ChooseEstimator("auto", AttitudeModel::kPaper, false, "e").value(),
            EstimatorKind::kPaper);
  EXPECT_EQ(ChooseEstimator("auto", AttitudeModel::kPaper, true, "e").value(),
            EstimatorKind::kBatch);
  EXPECT_EQ(ChooseEstimator("auto", AttitudeModel::kTilt, false, "e").value(),
            EstimatorKind::kBatch);
  for (EstimatorKind kind :
       {EstimatorKind::kPaper, EstimatorKind::kBatch, EstimatorKind::kRecursive}) {
    EXPECT_EQ(ChooseEstimator(EstimatorName(kind), AttitudeModel::kTilt, true, "e").value(), kind);
  }
  const Result<EstimatorKind> bad = ChooseEstimator("magic", AttitudeModel::kTilt, false, "x.e");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "x.e: must be auto, paper, batch or recursive, not \"magic\"");
  EXPECT_EQ(RobustLossFromName("huber", "l").value(), RobustLoss::kHuber);
  EXPECT_EQ(RobustLossFromName("l2", "x.loss").status().message(),
            "x.loss: must be cauchy, huber or none, not \"l2\"");
}

TEST(EstimatorChoice, EveryEstimatorRunsAndReportsItsName) {
  const sim::SimulatedRun run = sim::Simulate(sim::PaperScenario(12).value(), 3).value();
  const std::vector<ReferenceSighting> sightings =
      PrepareReferenceSightings(run.observations, run.references).value();
  for (EstimatorKind kind :
       {EstimatorKind::kPaper, EstimatorKind::kBatch, EstimatorKind::kRecursive}) {
    EstimatorSpec spec;
    spec.kind = kind;
    spec.model = AttitudeModel::kPaper;
    spec.params = DefaultParams(AttitudeModel::kPaper);
    const Result<EstimationSummary> summary = RunEstimator(spec, sightings);
    ASSERT_TRUE(summary.ok()) << summary.status().ToString();
    EXPECT_EQ(summary->estimator, EstimatorName(kind));
    EXPECT_TRUE(summary->IsSolutionUsable()) << summary->status.ToString();
    // The installation tip alpha comes out of every estimator (truth -0.2 deg in condition 12).
    EXPECT_NEAR(summary->estimate(Index(Param::kAlpha)), run.truth[0].errors(Index(Param::kAlpha)),
                geo::DegToRad(0.05));
  }
}

TEST(EstimatorChoice, ProblemsComeBackAsStatusOrAnUnusableSummary) {
  EstimatorSpec recursive;
  recursive.kind = EstimatorKind::kRecursive;
  recursive.params = DefaultParams(AttitudeModel::kTilt);
  const Result<EstimationSummary> none = RunEstimator(recursive, {});
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->IsSolutionUsable());
  EXPECT_EQ(none->status.code(), StatusCode::kFailedPrecondition);
  recursive.random_walk_psd = -1.0;  // an invalid filter option
  EXPECT_EQ(RunEstimator(recursive, {}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(RecursiveOptionsFor(recursive).random_walk_psd(Index(Param::kPsiE)), -1.0);
  EXPECT_EQ(RecursiveOptionsFor(recursive).random_walk_psd(Index(Param::kAlpha)), 0.0);
}

TEST(EstimationSummary, UsableNeedsSuccessAndADeterminedDirection) {
  EstimationSummary s;
  s.status = Status::Ok();
  s.observability.rank = 2;
  EXPECT_TRUE(s.IsSolutionUsable());
  s.observability.rank = 0;
  EXPECT_FALSE(s.IsSolutionUsable());
  s.observability.rank = 2;
  s.status = FailedPrecondition("unobservable");
  EXPECT_FALSE(s.IsSolutionUsable());
}

}  // namespace
}  // namespace ldst
