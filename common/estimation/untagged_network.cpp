#include "estimation/untagged_network.hpp"

#include <algorithm>
#include <map>
#include <sstream>

#include <Eigen/QR>
#include <fmt/format.h>

namespace ldst {

ParamMatrix HeldDirectionsRemoved(const NetworkTrackerSpec& spec,
                                  const EstimationSummary& summary) {
  const ParamVector scale = spec.prior_sigma.cwiseMax(1e-12);
  const auto& held = summary.observability.undetermined;
  if (held.empty()) return ParamMatrix::Identity();
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(kParamCount, static_cast<Eigen::Index>(held.size()));
  for (std::size_t k = 0; k < held.size(); ++k)
    for (const auto& [param, coefficient] : held[k].terms)
      u(Index(param), static_cast<Eigen::Index>(k)) = coefficient / scale(Index(param));
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(u);
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(kParamCount, u.cols());
  return ParamMatrix::Identity() - q * q.transpose();
}

AssociationCalibration CalibrationForAssociation(const NetworkTrackerSpec& spec,
                                                 const EstimationSummary& summary) {
  AssociationCalibration c;
  c.values = summary.estimate;
  const ParamVector scale = spec.prior_sigma.cwiseMax(1e-12);
  const ParamMatrix p = HeldDirectionsRemoved(spec, summary);
  const ParamMatrix scaled =
      scale.cwiseInverse().asDiagonal() * summary.covariance * scale.cwiseInverse().asDiagonal();
  c.covariance = scale.asDiagonal() * (p * scaled * p.transpose()) * scale.asDiagonal();
  return c;
}

namespace {

// Sightings whose fellow sightings (those given the same target; none when not associated)
// differ between two associations: the target ids themselves may be renumbered.
int Changed(const std::vector<std::string>& before, const std::vector<std::string>& after) {
  auto groups = [](const std::vector<std::string>& target_of) {
    std::map<std::string, std::vector<std::size_t>> members;
    for (std::size_t i = 0; i < target_of.size(); ++i)
      if (!target_of[i].empty()) members[target_of[i]].push_back(i);
    return members;
  };
  const auto a = groups(before), b = groups(after);
  static const std::vector<std::size_t> kNone;
  int changed = 0;
  for (std::size_t i = 0; i < before.size() && i < after.size(); ++i) {
    const auto& fa = before[i].empty() ? kNone : a.at(before[i]);
    const auto& fb = after[i].empty() ? kNone : b.at(after[i]);
    if (fa != fb || before[i].empty() != after[i].empty()) ++changed;
  }
  return changed;
}

}  // namespace

UntaggedNetworkSolution EstimateUntaggedNetwork(const NetworkProblem& problem,
                                                const NetworkOptions& options,
                                                const AssociationOptions& association,
                                                int max_rounds) {
  UntaggedNetworkSolution out;
  std::string error;
  if (!association.IsValid(&error) || max_rounds < 1) {
    out.solution.status =
        InvalidArgument("association: " + (max_rounds < 1 ? "max_rounds must be >= 1" : error));
    out.solution.message = out.solution.status.message();
    return out;
  }
  if (std::none_of(problem.sightings.begin(), problem.sightings.end(), IsUntagged)) {
    out.solution = EstimateNetwork(problem, options);
    out.problem = problem;
    return out;
  }
  std::map<std::string, AssociationCalibration> calibrations;
  for (const NetworkTrackerSpec& t : problem.trackers) {
    AssociationCalibration c;
    c.values = t.prior_mean;
    c.covariance = UncalibratedCovariance(association.uncalibrated);
    calibrations[t.tracker_id] = c;
  }
  for (int round = 1; round <= max_rounds; ++round) {
    AssociationResult a = AssociateSightings(problem.sightings, calibrations, association);
    AssociationRound r;
    r.stats = a.stats;
    if (round > 1) {
      r.changed = Changed(out.association.target_of, a.target_of);
      if (r.changed == 0 && a.target_of == out.association.target_of) {
        r.solve = out.solution.status;
        out.rounds.push_back(std::move(r));
        break;  // the last solve already used this association
      }
    }
    NetworkProblem p = problem;
    for (std::size_t i = 0; i < p.sightings.size(); ++i) {
      if (a.target_of[i].empty()) continue;
      p.sightings[i].target_id = a.target_of[i];
      p.sightings[i].common_target = true;
    }
    p.constant_velocity_targets.insert(a.constant_velocity_targets.begin(),
                                       a.constant_velocity_targets.end());
    out.solution = EstimateNetwork(p, options);
    out.problem = std::move(p);
    out.association = std::move(a);
    r.solve = out.solution.status;
    out.rounds.push_back(std::move(r));
    if (!out.solution.status.ok()) break;
    for (std::size_t t = 0; t < problem.trackers.size() && t < out.solution.trackers.size(); ++t) {
      const EstimationSummary& s = out.solution.trackers[t].summary;
      if (s.IsSolutionUsable())
        calibrations[problem.trackers[t].tracker_id] =
            CalibrationForAssociation(problem.trackers[t], s);
    }
  }
  return out;
}

std::string UntaggedNetworkSolution::Report() const {
  std::ostringstream out;
  for (std::size_t k = 0; k < rounds.size(); ++k) {
    const AssociationRound& r = rounds[k];
    out << fmt::format("round {}: {}; {} changed; solve: {}\n", k + 1, r.stats.ToString(),
                       r.changed, r.solve.ToString());
  }
  out << solution.Report();
  return out.str();
}

}  // namespace ldst
