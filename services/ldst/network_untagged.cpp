#include "network_untagged.hpp"

#include <filesystem>

#include <fmt/format.h>

#include "estimation/untagged_network.hpp"
#include "io/csv.hpp"
#include "sim/network_scenario.hpp"

namespace ldst::cli {
namespace {

Status WriteAssociationsCsv(const std::string& path, const NetworkProblem& problem,
                            const AssociationResult& association) {
  io::CsvWriter csv({"row", "stamp_s", "tracker_id", "target_id", "status"});
  for (std::size_t i = 0; i < problem.sightings.size(); ++i) {
    const Observation& o = problem.sightings[i];
    const std::string& target = association.target_of[i];
    const char* status = !IsUntagged(o)                ? "tagged"
                         : !target.empty()             ? "associated"
                         : ValidateObservation(o).ok() ? "clutter"
                                                       : "invalid";
    csv.Add(static_cast<double>(i + 1)).AddFixed(o.stamp_s, 6).Add(o.tracker_id);
    csv.Add(IsUntagged(o) ? target : o.target_id.value_or(o.reference_id.value_or("")));
    csv.Add(status);
    if (Status st = csv.EndRow(); !st.ok()) return st;
  }
  return csv.WriteFile(path);
}

}  // namespace

NetworkSolution SolveCalibrateNetwork(const NetworkProblem& problem, const std::string& out_dir,
                                      std::ostream& out) {
  const UntaggedNetworkSolution solved = EstimateUntaggedNetwork(problem);
  if (solved.rounds.empty()) return solved.solution;  // nothing untagged
  for (std::size_t k = 0; k < solved.rounds.size(); ++k)
    out << fmt::format("round {}: {}; {} changed\n", k + 1, solved.rounds[k].stats.ToString(),
                       solved.rounds[k].changed);
  NetworkSolution solution = solved.solution;
  if (solved.association.target_of.size() != problem.sightings.size()) return solution;
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  const std::string path = out_dir + "/associations.csv";
  if (Status st = ec ? IoError(fmt::format("{}: cannot create it: {}", out_dir, ec.message()))
                     : WriteAssociationsCsv(path, problem, solved.association);
      !st.ok()) {
    solution.status = st;
    return solution;
  }
  out << "associations written to " << path << "\n";
  return solution;
}

Result<sim::SimulatedRun> SimulateUntaggedScenario(const std::string& name, std::uint64_t seed,
                                                   std::string* description) {
  const std::string prefix = "network:untagged:";
  sim::UntaggedSession session;
  try {
    std::size_t used = 0;
    const std::string spacing = name.substr(prefix.size());
    session.spacing_m = std::stod(spacing, &used);
    if (name.rfind(prefix, 0) != 0 || used != spacing.size()) throw std::invalid_argument(name);
  } catch (...) {
    return InvalidArgument("--scenario: expected network:untagged:SPACING_M, got " + name);
  }
  std::string error;
  if (!session.IsValid(&error)) return InvalidArgument("--scenario: " + error);
  Result<sim::UntaggedRun> run = sim::SimulateUntaggedSession(session, seed);
  if (!run.ok()) return run.status();
  *description = run->scenario.name;
  return std::move(run->run);
}

}  // namespace ldst::cli
