// Targets of opportunity (issue 24): seeded untagged sessions against the association goals,
// and the same check failing for an associator with a wrong gate.
#include "estimation/association.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "estimation/untagged_network.hpp"
#include "untagged_case.hpp"

namespace ldst {
namespace {

struct Aggregate {
  sim::AssociationScore score;
  double tagged_sq = 0.0, untagged_sq = 0.0;
  int unusable = 0;
};

Aggregate RunSeeds(double spacing_m, int seeds, const AssociationOptions& options = {},
                   int max_rounds = 4) {
  sim::UntaggedSession session;
  session.spacing_m = spacing_m;
  Aggregate a;
  for (int seed = 1; seed <= seeds; ++seed) {
    Result<testing::UntaggedCase> c =
        testing::RunUntaggedCase(session, static_cast<std::uint64_t>(seed), options, max_rounds);
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    if (!c.ok()) continue;
    a.score += c->score;
    if (!c->tagged.usable || !c->untagged.usable) {
      ++a.unusable;
      continue;
    }
    for (double e : c->tagged.error_rad) a.tagged_sq += e * e;
    for (double e : c->untagged.error_rad) a.untagged_sq += e * e;
  }
  return a;
}

// The goals of issue 24 on a few seeds: precision (right associations among those made),
// recall (real targets' sightings associated), clutter left out, and the tracker parameter RMS
// within 1.1x of the tagged solve on the same sightings.
::testing::AssertionResult MeetsGoals(const Aggregate& a, double spacing_m) {
  const double precision_goal = spacing_m >= 20.0 ? 0.99 : 0.95;
  const double ratio = std::sqrt(a.untagged_sq / a.tagged_sq);
  if (a.unusable > 0) return ::testing::AssertionFailure() << a.unusable << " unusable solves";
  if (a.score.Precision() < precision_goal)
    return ::testing::AssertionFailure()
           << "precision " << a.score.Precision() << " < " << precision_goal;
  if (a.score.Recall() < 0.9)
    return ::testing::AssertionFailure() << "recall " << a.score.Recall() << " < 0.9";
  if (a.score.ClutterRejection() < 0.9)
    return ::testing::AssertionFailure()
           << "clutter rejected " << a.score.ClutterRejection() << " < 0.9";
  if (!(ratio <= 1.1))
    return ::testing::AssertionFailure() << "RMS untagged / tagged " << ratio << " > 1.1";
  return ::testing::AssertionSuccess() << "precision " << a.score.Precision() << ", recall "
                                       << a.score.Recall() << ", ratio " << ratio;
}

TEST(Association, UntaggedSessionsMeetTheGoalsAt20m) {
  const Aggregate a = RunSeeds(20.0, 20);
  EXPECT_TRUE(MeetsGoals(a, 20.0));
  EXPECT_GT(a.score.clutter_sightings, 0);  // the sessions do have clutter
}

TEST(Association, UntaggedSessionsMeetTheGoalsAt10m) {
  EXPECT_TRUE(MeetsGoals(RunSeeds(10.0, 20), 10.0));
}

// The first round alone, with the uncalibrated gates (5-7 m per axis against targets 20 m
// apart), is already nearly right: the assignment, not the gate, picks the pairs (a greedy
// first-gated match in its place gives 0.90 here; the later rounds would hide that).
TEST(Association, TheUncalibratedRoundIsNearlyRightAt20m) {
  const Aggregate a = RunSeeds(20.0, 20, {}, 1);
  EXPECT_GE(a.score.Precision(), 0.98);
  EXPECT_GE(a.score.Recall(), 0.97);
}

// A broken associator fails the same check: gates a hundred times too narrow (the calibration
// share left out of the cross-tracker gate has the same effect) associate almost nothing.
TEST(Association, AWrongGateFailsTheCheck) {
  AssociationOptions wrong;
  wrong.pair_gate_chi2_3 = 0.2;
  wrong.pair_gate_chi2_6 = 0.3;
  EXPECT_FALSE(MeetsGoals(RunSeeds(20.0, 2, wrong), 20.0));
}

TEST(Association, TaggedSightingsAndBadOptionsAreLeftAlone) {
  Result<sim::UntaggedRun> run = sim::SimulateUntaggedSession({}, 3);
  ASSERT_TRUE(run.ok());
  std::vector<Observation> sightings = run->run.observations;
  sightings[0].target_id = "tagged";  // a tagged sighting is passed over
  const AssociationResult a = AssociateSightings(sightings, {}, {});
  EXPECT_EQ(a.target_of[0], "");
  int references = 0;
  for (const Observation& o : sightings) references += o.reference_id ? 1 : 0;
  EXPECT_EQ(a.stats.untagged, static_cast<int>(sightings.size()) - references - 1);
  EXPECT_EQ(a.stats.associated + a.stats.clutter + a.stats.invalid, a.stats.untagged);
  EXPECT_GT(a.stats.pairs_gated, 0);
  EXPECT_LE(a.stats.pairs_gated, a.stats.candidate_pairs);

  AssociationOptions bad;
  bad.epoch_s = 0.0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("epoch_s"), std::string::npos);
  NetworkProblem problem;
  const UntaggedNetworkSolution s = EstimateUntaggedNetwork(problem, {}, bad);
  EXPECT_EQ(s.solution.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.solution.status.message().find("epoch_s"), std::string::npos);
}

}  // namespace
}  // namespace ldst
