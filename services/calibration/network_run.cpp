#include "network_run.hpp"

#include <map>

#include <fmt/format.h>

#include "report/calibration_json.hpp"

namespace ldst::calibration {
namespace {

// Every listed tracker needs a sighting: one without would get no calibration (all or none).
Status CheckEveryTrackerSighted(const RunSpec& spec, const std::vector<Observation>& sightings) {
  std::map<std::string, int> count;
  for (const Observation& o : sightings) ++count[o.tracker_id];
  for (const std::string& tracker : spec.network_trackers) {
    if (count[tracker] == 0)
      return FailedPrecondition(fmt::format(
          "tracker \"{}\" has no common-target or reference sighting {}; no tracker was "
          "calibrated",
          tracker, spec.window ? "in the window" : "collected"));
  }
  return Status::Ok();
}

io::JsonValue AssociationJson(const std::vector<AssociationRound>& rounds) {
  io::JsonValue all = io::JsonValue::Array{};
  for (const AssociationRound& r : rounds) {
    const AssociationStats& s = r.stats;
    io::JsonValue one = io::JsonValue::Object{};
    for (const auto& [name, value] : {std::pair<const char*, int>{"untagged", s.untagged},
                                      {"invalid", s.invalid},
                                      {"tracks", s.tracks},
                                      {"candidate_pairs", s.candidate_pairs},
                                      {"pairs_gated", s.pairs_gated},
                                      {"targets", s.targets},
                                      {"moving_targets", s.moving_targets},
                                      {"associated", s.associated},
                                      {"clutter", s.clutter},
                                      {"changed", r.changed}})
      one.Set(name, static_cast<std::int64_t>(value));
    all.Push(std::move(one));
  }
  return all;
}

Status Unusable(const std::string& what, const NetworkSolution& solution) {
  return FailedPrecondition(
      fmt::format("{}; no tracker was calibrated; network report:\n{}", what, solution.Report()));
}

}  // namespace

Result<NetworkOutcome> EstimateNetworkRun(const RunSpec& spec,
                                          const std::vector<Observation>& sightings,
                                          const std::vector<ReferencePoint>& references,
                                          const LdsLinearity& lds) {
  if (Status s = CheckEveryTrackerSighted(spec, sightings); !s.ok()) return s;
  NetworkProblem problem;
  for (const std::string& tracker : spec.network_trackers) {
    NetworkTrackerSpec t;
    t.tracker_id = tracker;
    t.model = spec.model;
    if (spec.params_given) t.params = spec.params;  // else the network default
    t.lds = lds;
    problem.trackers.push_back(std::move(t));
  }
  problem.sightings = sightings;
  problem.references = references;
  NetworkOptions options;
  options.loss = spec.loss;
  const UntaggedNetworkSolution solved = EstimateUntaggedNetwork(problem, options);
  const NetworkSolution& solution = solved.solution;
  if (!solution.status.ok()) {
    if (solution.status.code() == StatusCode::kInvalidArgument)
      return InvalidArgument("params: " + solution.status.message());
    return Unusable(solution.status.message(), solution);
  }
  if (!solution.IsSolutionUsable())
    return Unusable("unobservable: the sightings determine no parameter direction", solution);
  NetworkOutcome outcome;
  outcome.sightings_used = sightings.size();
  outcome.association = solved.rounds;
  for (const NetworkTrackerSolution& t : solution.trackers) {
    if (!t.summary.IsSolutionUsable())
      return Unusable(fmt::format("tracker \"{}\": no usable estimate ({})", t.tracker_id,
                                  t.summary.status.ToString()),
                      solution);
    NetworkTrackerOutcome one;
    one.summary = t.summary;
    one.calibration = t.summary.ToCalibration("", t.tracker_id);
    one.calibration.calibration_id = report::CalibrationIdFor(t.tracker_id, one.calibration.values);
    one.report = report::CalibrationToJson(one.calibration, t.summary);
    outcome.trackers.push_back(std::move(one));
  }
  for (const NetworkTargetEstimate& target : solution.targets)
    if (!target.is_reference) outcome.targets.push_back(target);
  outcome.report = solution.Report();
  for (const NetworkGauge& g : solution.observability.undetermined)
    outcome.undetermined.push_back(g.description);
  outcome.warnings = solution.warnings;
  return outcome;
}

io::JsonValue NetworkResultJson(const NetworkOutcome& outcome,
                                const std::vector<std::int64_t>& versions) {
  io::JsonValue json = io::JsonValue::Object{};
  json.Set("report", outcome.report);
  io::JsonValue undetermined = io::JsonValue::Array{};
  for (const std::string& u : outcome.undetermined) undetermined.Push(u);
  json.Set("undetermined", std::move(undetermined));
  io::JsonValue warnings = io::JsonValue::Array{};
  for (const std::string& w : outcome.warnings) warnings.Push(w);
  json.Set("warnings", std::move(warnings));
  io::JsonValue trackers = io::JsonValue::Object{};
  for (std::size_t i = 0; i < outcome.trackers.size(); ++i) {
    const NetworkTrackerOutcome& t = outcome.trackers[i];
    const io::JsonValue* found = t.report.Find("report");
    io::JsonValue report = found != nullptr ? *found : io::JsonValue(io::JsonValue::Object{});
    if (i < versions.size()) report.Set("version", versions[i]);
    trackers.Set(t.calibration.tracker_id, std::move(report));
  }
  json.Set("trackers", std::move(trackers));
  if (!outcome.association.empty()) json.Set("association", AssociationJson(outcome.association));
  return json;
}

}  // namespace ldst::calibration
