#include "network_reproduce.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include <Eigen/LU>
#include <fmt/format.h>

#include "base/exit_codes.hpp"
#include "cli/command_line.hpp"
#include "estimation/batch_estimator.hpp"
#include "estimation/network_estimator.hpp"
#include "io/file_io.hpp"
#include "sim/network_scenario.hpp"

namespace ldst::cli {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The paper model's unknowns in truth: psi_u absorbs gamma (docs/model.md 11.6).
ParamVector PaperTruth(const ParamVector& errors) {
  ParamVector truth = errors;
  truth(Index(Param::kPsiU)) -= errors(Index(Param::kGamma));
  truth(Index(Param::kGamma)) = 0.0;
  return truth;
}

// Mean position error (m) of 8 fresh sightings at 1000 m (azimuths 0, 45, ..., elevation 1 deg)
// by the tracker, positioned with corrections theta.
double ErrorAt1Km(const sim::NetworkTrackerSim& tracker, const ParamVector& theta,
                  std::uint64_t seed) {
  sim::NoiseSource noise(seed);
  const TargetLocator locator(theta);
  double sum = 0.0;
  for (int k = 0; k < 8; ++k) {
    sim::SightingInput input;
    input.tracker_id = tracker.tracker_id;
    input.observer = tracker.observer;
    input.errors = tracker.errors;
    input.noise = tracker.noise;
    input.offset_enu_m =
        1000.0 * geo::BeamDirectionEnu({geo::DegToRad(45.0 * k), geo::DegToRad(1.0), 0.0});
    Observation o;
    sim::TruthRow truth;
    if (!sim::SimulateSighting(input, noise, &o, &truth).ok()) return NAN;
    Result<TargetFix> fix = LocateTarget(o, locator, {false, nullptr});
    if (!fix.ok()) return NAN;
    sum += (fix->ecef_m - truth.point_ecef_m).norm();
  }
  return sum / 8.0;
}

struct NetworkRun {
  sim::NetworkScenario scenario;
  NetworkSolution solution;
  sim::SimulatedRun run;
};
std::optional<NetworkRun> SolveFamily(const sim::NetworkFamily& family, std::uint64_t seed) {
  Result<sim::NetworkScenario> scenario = sim::NetworkFamilyScenario(family, seed);
  if (!scenario.ok()) return std::nullopt;
  Result<sim::SimulatedRun> run = sim::SimulateNetwork(*scenario, seed);
  if (!run.ok()) return std::nullopt;
  NetworkProblem problem;
  for (const sim::NetworkTrackerSim& t : scenario->trackers)
    problem.trackers.push_back(
        {t.tracker_id, AttitudeModel::kPaper, {}, ParamVector::Zero(), DefaultPriorSigma()});
  problem.sightings = run->observations;
  problem.references = run->references;
  NetworkRun out{*scenario, EstimateNetwork(problem), std::move(run).value()};
  return out;
}

// Reference-point calibration of each tracker from 2 surveyed points, `sightings` sightings.
std::vector<ParamVector> ReferenceCalibration(int sightings, std::uint64_t seed,
                                              sim::NetworkScenario* scenario_out) {
  sim::NetworkFamily family{3, 0, 2, false, sightings / 2};
  sim::NetworkScenario scenario = sim::NetworkFamilyScenario(family, seed).value();
  const sim::SimulatedRun run = sim::SimulateNetwork(scenario, seed).value();
  std::vector<ParamVector> out;
  for (const sim::NetworkTrackerSim& t : scenario.trackers) {
    std::vector<Observation> mine;
    for (const Observation& o : run.observations)
      if (o.tracker_id == t.tracker_id) mine.push_back(o);
    BatchOptions options;
    options.model = AttitudeModel::kPaper;
    const EstimationSummary s =
        EstimateBatch(PrepareReferenceSightings(mine, run.references).value(), options);
    out.push_back(s.estimate);
  }
  *scenario_out = scenario;
  return out;
}

struct Headline {
  std::vector<std::vector<double>> before, network, reference, floor;  // [tracker][run]
  double nees_params = 0.0, nees_targets = 0.0;
  int nees_param_samples = 0, nees_target_samples = 0;
};

void AddNees(const NetworkRun& r, Headline* h) {
  for (std::size_t t = 0; t < r.solution.trackers.size(); ++t) {
    const EstimationSummary& s = r.solution.trackers[t].summary;
    const ParamVector truth = PaperTruth(r.scenario.trackers[t].errors);
    Eigen::Vector3d e;
    Eigen::Matrix3d c;
    for (int a = 0; a < 3; ++a) {
      const int i = Index(s.estimated[static_cast<std::size_t>(a)]);
      e(a) = s.estimate(i) - truth(i);
      for (int b = 0; b < 3; ++b)
        c(a, b) = s.covariance(i, Index(s.estimated[static_cast<std::size_t>(b)]));
    }
    h->nees_params += e.dot(c.inverse() * e);
    ++h->nees_param_samples;
  }
  for (const NetworkTargetEstimate& t : r.solution.targets) {
    for (const sim::NetworkPointSim& p : r.scenario.points) {
      if (p.id != t.target_id) continue;
      const Eigen::Vector3d e = t.ecef_m - geo::EcefFromGeodetic(p.position);
      h->nees_targets += e.dot(t.covariance_ecef_m2.inverse() * e);
      ++h->nees_target_samples;
    }
  }
}

std::string Check(bool pass) { return pass ? "PASS" : "FAIL"; }

}  // namespace

int RunNetworkReproduce(const std::vector<std::string>& args, std::ostream& out,
                        std::ostream& err) {
  auto flags = std::make_unique<CLI::App>(
      "Monte Carlo runs of the network self-calibration scenarios; writes network_summary.md "
      "with pass/fail checks.",
      "ldst network-reproduce");
  Configure(*flags);
  std::string dir = "out/network-reproduce";
  int runs = 100;
  flags->add_option("--out", dir, "output folder");
  flags->add_option("--runs", runs, "Monte Carlo runs per case (>= 1)");
  if (std::optional<int> code = Parse(*flags, args, out, err)) return *code;
  if (runs < 1) {
    err << "ldst network-reproduce: --runs must be >= 1\n";
    return kExitUsage;
  }
  Headline h;
  h.before.resize(3), h.network.resize(3), h.reference.resize(3), h.floor.resize(3);
  for (int k = 0; k < runs; ++k) {
    const std::uint64_t seed = 1000 + static_cast<std::uint64_t>(k);
    const std::optional<NetworkRun> r = SolveFamily({3, 20, 0, false, 5}, seed);
    if (!r || !r->solution.IsSolutionUsable()) {
      err << "ldst network-reproduce: run " << k << " failed\n";
      return kExitFailed;
    }
    AddNees(*r, &h);
    sim::NetworkScenario ref_scenario;
    const std::vector<ParamVector> reference = ReferenceCalibration(100, seed, &ref_scenario);
    for (std::size_t t = 0; t < 3; ++t) {
      const sim::NetworkTrackerSim& tracker = r->scenario.trackers[t];
      const std::uint64_t probe = seed * 7 + t;
      h.before[t].push_back(ErrorAt1Km(tracker, ParamVector::Zero(), probe));
      h.network[t].push_back(ErrorAt1Km(tracker, r->solution.trackers[t].summary.estimate, probe));
      h.reference[t].push_back(ErrorAt1Km(tracker, reference[t], probe));
      h.floor[t].push_back(ErrorAt1Km(tracker, tracker.errors, probe));
    }
  }
  std::ostringstream md;
  md << "# Network self-calibration, " << runs << " Monte Carlo runs per case\n\n"
     << "Error at 1 km (median over runs of the mean error of 8 fresh sightings at 1000 m), "
        "3 trackers, 20 common targets x 5 sightings per tracker, no surveyed point; reference: "
        "batch estimator per tracker on 2 surveyed points, 100 sightings per tracker.\n\n"
     << "| tracker | before | network | reference (2 points) | sensor floor | network/reference | "
        "network/floor |\n|---|---|---|---|---|---|---|\n";
  bool pass_ref = true, pass_floor = true;
  for (std::size_t t = 0; t < 3; ++t) {
    const double b = Median(h.before[t]), n = Median(h.network[t]), r = Median(h.reference[t]),
                 f = Median(h.floor[t]);
    pass_ref = pass_ref && n <= 1.2 * r;
    pass_floor = pass_floor && n <= 1.3 * f;
    md << fmt::format("| trk-{} | {:.2f} m | {:.2f} m | {:.2f} m | {:.2f} m | {:.3f} | {:.3f} |\n",
                      static_cast<char>('a' + t), b, n, r, f, n / r, n / f);
  }
  md << "\n- network within 1.2x of the reference-point calibration: " << Check(pass_ref)
     << "\n- network within 1.3x of the sensor floor: " << Check(pass_floor) << "\n";

  md << "\n## Error after calibration against the number of common targets (trk-a, median)\n\n"
     << "| targets | network | \n|---|---|\n";
  for (int targets : {5, 10, 20, 40}) {
    std::vector<double> errors;
    for (int k = 0; k < std::min(runs, 30); ++k) {
      const std::uint64_t seed = 5000 + static_cast<std::uint64_t>(k);
      const std::optional<NetworkRun> r = SolveFamily({3, targets, 0, false, 5}, seed);
      if (!r || !r->solution.IsSolutionUsable()) continue;
      errors.push_back(
          ErrorAt1Km(r->scenario.trackers[0], r->solution.trackers[0].summary.estimate, seed));
    }
    md << fmt::format("| {} | {:.2f} m |\n", targets, Median(errors));
  }

  md << "\n## Gauge cases (one run each, 15 targets)\n\n| case | rank | undetermined "
        "|\n|---|---|---|\n";
  bool pass_gauge = true;
  for (const auto& [name, family, expect_gauge] :
       {std::tuple{"2 trackers", sim::NetworkFamily{2, 15, 0, false, 5}, true},
        std::tuple{"2 trackers + 1 surveyed point", sim::NetworkFamily{2, 15, 1, false, 5}, false},
        std::tuple{"2 trackers, one moving", sim::NetworkFamily{2, 15, 0, true, 5}, false},
        std::tuple{"3 trackers", sim::NetworkFamily{3, 15, 0, false, 5}, false}}) {
    const std::optional<NetworkRun> r = SolveFamily(family, 77);
    if (!r) continue;
    const NetworkObservability& o = r->solution.observability;
    std::string held;
    for (const NetworkGauge& g : o.undetermined) held += (held.empty() ? "" : "; ") + g.description;
    pass_gauge = pass_gauge && (o.undetermined.empty() != expect_gauge);
    md << fmt::format("| {} | {} of {} | {} |\n", name, o.rank, o.parameters,
                      held.empty() ? "none" : held);
  }
  md << "\n- gauge only for two static trackers: " << Check(pass_gauge) << "\n";

  const double np = h.nees_params / h.nees_param_samples,
               nt = h.nees_targets / h.nees_target_samples;
  const double bp = 1.96 * std::sqrt(6.0 / h.nees_param_samples),
               bt = 1.96 * std::sqrt(6.0 / h.nees_target_samples);
  const bool pass_np = std::abs(np - 3.0) <= bp, pass_nt = std::abs(nt - 3.0) <= bt;
  md << fmt::format(
      "\n## NEES (3 dof)\n\n- tracker parameters: {:.2f} over {} samples, 95 % band [{:.2f}, "
      "{:.2f}]: {}\n- target positions: {:.2f} over {} samples, 95 % band [{:.2f}, {:.2f}]: {}\n",
      np, h.nees_param_samples, 3.0 - bp, 3.0 + bp, Check(pass_np), nt, h.nees_target_samples,
      3.0 - bt, 3.0 + bt, Check(pass_nt));
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (Status st = io::WriteTextFileAtomic(dir + "/network_summary.md", md.str()); !st.ok()) {
    err << "ldst network-reproduce: " << st.message() << "\n";
    return kExitFailed;
  }
  out << md.str() << "\nwritten to " << dir << "/network_summary.md\n";
  return kExitOk;
}

}  // namespace ldst::cli
