#include "untagged_case.hpp"

#include <cmath>
#include <set>

#include <Eigen/Eigenvalues>

namespace ldst::testing {
namespace {

SolveFigures Figures(const NetworkSolution& solution, const NetworkProblem& problem,
                     const sim::NetworkScenario& scenario) {
  SolveFigures f;
  f.usable = solution.status.ok() && solution.trackers.size() == scenario.trackers.size();
  for (std::size_t t = 0; t < solution.trackers.size() && f.usable; ++t) {
    const EstimationSummary& s = solution.trackers[t].summary;
    if (!s.IsSolutionUsable()) {
      f.usable = false;
      break;
    }
    const ParamVector scale = problem.trackers[t].prior_sigma;
    const ParamMatrix p = HeldDirectionsRemoved(problem.trackers[t], s);
    // The truth: the simulated errors, and the LDS's linearity as its range scale (the
    // simulator draws the reading as range + linearity x range; the network estimates it).
    ParamVector truth = scenario.trackers[t].errors;
    truth(Index(Param::kRangeScale)) = scenario.trackers[t].noise.range_linearity;
    ParamVector e_scaled = ParamVector::Zero();
    for (Param q : s.estimated)
      e_scaled(Index(q)) = (s.estimate(Index(q)) - truth(Index(q))) / scale(Index(q));
    e_scaled = p * e_scaled;
    const ParamMatrix c_scaled =
        p * (scale.cwiseInverse().asDiagonal() * s.covariance * scale.cwiseInverse().asDiagonal()) *
        p.transpose();
    for (Param q : s.estimated) f.error_rad.push_back(e_scaled(Index(q)) * scale(Index(q)));
    f.dof = static_cast<int>(s.estimated.size() - s.observability.undetermined.size());
    const Eigen::SelfAdjointEigenSolver<ParamMatrix> eig(c_scaled);
    double nees = 0.0;
    for (int k = kParamCount - f.dof; k < kParamCount; ++k) {
      const double along = eig.eigenvectors().col(k).dot(e_scaled);
      nees += along * along / eig.eigenvalues()(k);
    }
    f.nees.push_back(nees);
  }
  return f;
}

}  // namespace

Result<UntaggedCase> RunUntaggedCase(const sim::UntaggedSession& session, std::uint64_t seed,
                                     const AssociationOptions& association, int max_rounds) {
  Result<sim::UntaggedRun> made = sim::SimulateUntaggedSession(session, seed);
  if (!made.ok()) return made.status();
  const sim::UntaggedRun& run = *made;
  NetworkProblem untagged;
  for (const sim::NetworkTrackerSim& t : run.scenario.trackers) {
    NetworkTrackerSpec spec;
    spec.tracker_id = t.tracker_id;
    spec.lds = {std::abs(t.noise.range_linearity),  // the bound
                t.noise.linearity_threshold_m, t.noise.range_sigma_m};
    untagged.trackers.push_back(spec);
  }
  untagged.references = run.run.references;
  untagged.sightings = run.run.observations;
  NetworkProblem tagged = untagged;
  tagged.sightings.clear();
  std::set<std::string> movers;
  for (const sim::NetworkPointSim& p : run.scenario.points)
    if (!p.velocity_enu_mps.isZero(0.0)) movers.insert(p.id);
  for (std::size_t i = 0; i < run.run.observations.size(); ++i) {
    Observation o = run.run.observations[i];
    const std::string& truth = run.run.truth[i].target_id;
    if (!o.reference_id) {
      if (truth.rfind("clutter-", 0) == 0) continue;
      o.target_id = truth;
      o.common_target = true;
    }
    tagged.sightings.push_back(std::move(o));
  }
  tagged.constant_velocity_targets = movers;
  UntaggedCase out;
  out.tagged = Figures(EstimateNetwork(tagged), tagged, run.scenario);
  const UntaggedNetworkSolution solved =
      EstimateUntaggedNetwork(untagged, {}, association, max_rounds);
  out.untagged = Figures(solved.solution, untagged, run.scenario);
  out.rounds = solved.rounds;
  out.score = sim::ScoreAssociation(run.run, solved.association.target_of);
  return out;
}

}  // namespace ldst::testing
