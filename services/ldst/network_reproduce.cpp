#include "network_reproduce.hpp"

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "base/exit_codes.hpp"
#include "cli/command_line.hpp"
#include "io/file_io.hpp"
#include "io/json.hpp"
#include "network_reproduce_cases.hpp"
#include "network_reproduce_figures.hpp"

namespace ldst::cli {
namespace {

using io::JsonValue;

// The network's calibration-only error at 1 km, mean over the 3 trackers, is within this factor
// of the 2-point reference calibration's (measured 3.6x, docs/model.md 11.7: the network
// without a surveyed point is that much less accurate than 2 surveyed points). A calibration
// 3x worse than the network's fails it (--plant-calibration-factor 3).
constexpr double kReferenceFactor = 6.0;
// With its range scale the network's total error at 1 km is below this fraction of the sensor
// floor (the linearity, 1.5 m at 1 km, is estimated, no longer a floor).
constexpr double kBelowFloorFactor = 0.5;

struct Cases {
  HeadlineCase headline;
  TargetSweepCase sweep;
  std::vector<GaugeCase> gauge;
  NeesCase nees;
};

double Mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

std::string PerTracker(const std::vector<double>& a, const std::vector<double>& b) {
  std::string out;
  for (std::size_t t = 0; t < a.size(); ++t)
    out += fmt::format("{}trk-{} {:.3f}", t ? ", " : "", static_cast<char>('a' + t), a[t] / b[t]);
  return out;
}

// The mean over the trackers of `a` within factor x the mean of `b`.
NetworkCheck MeanRatioCheck(const std::string& name, const std::vector<double>& a,
                            const std::vector<double>& b, double factor, const char* label) {
  const double ratio = Mean(a) / Mean(b);
  return {name, ratio <= factor,
          fmt::format("{}: {:.3f} m / {:.3f} m = {:.3f} (per tracker {})", label, Mean(a), Mean(b),
                      ratio, PerTracker(a, b))};
}

// Every tracker's `a` within factor x its `b`.
NetworkCheck RatioCheck(const std::string& name, const std::vector<double>& a,
                        const std::vector<double>& b, double factor, const char* label) {
  bool pass = true;
  for (std::size_t t = 0; t < a.size(); ++t) pass = pass && a[t] <= factor * b[t];
  return {name, pass, std::string(label) + ": " + PerTracker(a, b)};
}

std::vector<NetworkCheck> Checks(const Cases& c) {
  std::vector<NetworkCheck> checks;
  const HeadlineCase& h = c.headline;
  checks.push_back(MeanRatioCheck(
      fmt::format("3 trackers + 20 targets, no surveyed point: network (paper model) "
                  "calibration-only error at 1 km, mean of the trackers, within {}x of the "
                  "2-point reference's",
                  kReferenceFactor),
      h.network.calibration_m, h.reference.calibration_m, kReferenceFactor, "network/reference"));
  checks.push_back(MeanRatioCheck(
      fmt::format("3 trackers + 20 targets, no surveyed point: network + range scale "
                  "calibration-only error at 1 km, mean of the trackers, within {}x of the "
                  "2-point reference's",
                  kReferenceFactor),
      h.network_scale.calibration_m, h.reference.calibration_m, kReferenceFactor,
      "network+scale/reference"));
  checks.push_back(RatioCheck(
      fmt::format("3 trackers + 20 targets: network + range scale total error at 1 km below "
                  "{}x the sensor floor (the linearity estimated)",
                  kBelowFloorFactor),
      h.network_scale.total_m, h.floor.total_m, kBelowFloorFactor, "network+scale/floor"));
  bool gauge = true;
  std::string gauge_detail;
  for (const GaugeCase& g : c.gauge) {
    gauge = gauge && g.runs_as_expected == g.runs;
    gauge_detail += fmt::format("{}{}: {}/{} runs as expected", gauge_detail.empty() ? "" : "; ",
                                g.name, g.runs_as_expected, g.runs);
  }
  checks.push_back({"a gauge (held direction) only for two static trackers", gauge, gauge_detail});
  for (const auto& [label, nees] : {std::pair{"tracker parameters", c.nees.trackers},
                                    std::pair{"target positions", c.nees.targets}})
    checks.push_back({fmt::format("NEES of the {}: its run-level bootstrap 95 % interval holds {}",
                                  label, nees.dimension),
                      nees.Inside(),
                      fmt::format("{:.3f} in [{:.3f}, {:.3f}] over {} runs", nees.mean, nees.low,
                                  nees.high, nees.runs)});
  return checks;
}

std::string Markdown(const Cases& c, const std::vector<NetworkCheck>& checks,
                     const PlantedFaults& plant) {
  const HeadlineCase& h = c.headline;
  const TargetSweepCase& s = c.sweep;
  std::ostringstream md;
  md << "# Network self-calibration, " << h.runs << " Monte Carlo runs per case, " << c.nees.runs
     << " for the NEES\n\n";
  if (plant.covariance_factor != 1.0 || plant.calibration_factor != 1.0)
    md << fmt::format(
        "**Planted faults** (to show the checks fail): every network covariance x {}, every "
        "network estimate's error x {}.\n\n",
        plant.covariance_factor, plant.calibration_factor);
  md << "Error at 1 km: the mean position error of 8 fresh sightings at 1000 m (azimuths 0, 45, "
        "..., 315 deg, elevation 1 deg), median over the runs. **Total**: against the true "
        "point (GNSS noise and the LDS linearity, 1.5 m at 1 km, included). **Calibration "
        "only**: |X(theta_hat) - X(theta_true)|, the same reading positioned with the estimate "
        "and with the true values of what it estimates (the range scale's true value is the "
        "LDS linearity for a calibration that estimates it, 0 for one that does not). Reference "
        "calibration: the batch estimator per tracker (paper model) on surveyed points with the "
        "same number of sightings per tracker. Sensor floor: the true parameters.\n\n"
     << "## Error at 1 km per tracker (3 trackers, 20 common targets x 5 sightings, no surveyed "
        "point)\n\n![error per tracker](network_error_per_tracker.svg)\n\n"
     << "| tracker | before | network (paper model) | network + range scale | reference (2 "
        "points) | sensor floor |\n|---|---|---|---|---|---|\n";
  for (std::size_t t = 0; t < h.network.total_m.size(); ++t)
    md << fmt::format(
        "| trk-{} | {:.3f} m (cal. {:.3f}) | {:.3f} m (cal. {:.3f}) | {:.3f} m (cal. {:.3f}) | "
        "{:.3f} m (cal. {:.3f}) | {:.3f} m |\n",
        static_cast<char>('a' + t), h.before.total_m[t], h.before.calibration_m[t],
        h.network.total_m[t], h.network.calibration_m[t], h.network_scale.total_m[t],
        h.network_scale.calibration_m[t], h.reference.total_m[t], h.reference.calibration_m[t],
        h.floor.total_m[t]);
  md << fmt::format(
      "\nNetwork + range scale: range scale error {:.2e} (median over runs and trackers; "
      "stated sigma {:.2e}) against a true {:.2e}; median target position error {:.3f} m "
      "(paper model: {:.3f} m).\n",
      h.scale_error, h.scale_sigma, 0.0015, h.target_error_m, h.target_error_paper_m);
  md << "\n## Calibration-only error against the number of common targets\n\n"
     << "![error vs targets](network_error_vs_targets.svg)\n\n"
     << "The network with the reference calibrations' parameters (paper model); mean of the 3 "
        "trackers, median over the runs; a run without a usable network estimate counts at its "
        "error before calibration (calibration-only "
     << fmt::format("{:.3f}", s.before_m) << " m); the reference calibrations use "
     << s.reference_sightings
     << " sightings per tracker.\n\n| common targets | calibration only | total | runs without "
        "a usable estimate |\n|---|---|---|---|\n";
  for (std::size_t i = 0; i < s.targets.size(); ++i)
    md << fmt::format("| {} | {:.3f} m | {:.3f} m | {} |\n", s.targets[i], s.network_m[i],
                      s.total_m[i], s.unusable[i]);
  md << fmt::format(
      "| reference, 1 surveyed point | {:.3f} m | {:.3f} m | |\n| reference, 2 surveyed "
      "points | {:.3f} m | {:.3f} m | |\n| sensor floor | | {:.3f} m | |\n\n",
      s.one_point_m, s.one_point_total_m, s.two_points_m, s.two_points_total_m, s.floor_m);
  auto worth = [&](int n, const char* what, double level) {
    return n > 0 ? fmt::format("**from {} common targets on, the network is worth {}**", n, what)
                 : fmt::format(
                       "**no tested number of common targets (up to {}) matches {}** "
                       "({:.3f} m)",
                       s.targets.back(), what, level);
  };
  md << worth(s.worth_one_point, "one surveyed point", s.one_point_m) << "; "
     << worth(s.worth_two_points, "two surveyed points", s.two_points_m)
     << " (on the calibration-only error: the smallest tested number from which every larger "
        "one is no worse than the reference calibration on that many surveyed points). The "
        "1-point reference holds the psi_e/alpha split at its prior (rank 2 of 3).\n\n";
  md << "## Gauge cases (15 common targets, network + range scale)\n\n"
        "![gauge cases](network_gauge.svg)\n\n"
     << "| case | rank | undetermined (first run) | along the baseline | across it |\n"
     << "|---|---|---|---|---|\n";
  for (const GaugeCase& g : c.gauge)
    md << fmt::format("| {} | {} of {} | {} | {:.2f} m | {:.2f} m |\n", g.name,
                      g.rank_min == g.rank_max ? fmt::format("{}", g.rank_min)
                                               : fmt::format("{}-{}", g.rank_min, g.rank_max),
                      g.parameters, g.gauge, g.along_m, g.across_m);
  md << fmt::format(
      "\n## NEES (network + range scale, {} runs)\n\n![NEES](network_nees.svg)\n\n"
      "| NEES of | dof | mean | run-level bootstrap 95 % |\n|---|---|---|---|\n"
      "| tracker parameters | {} | {:.3f} | [{:.3f}, {:.3f}] |\n| target positions | 3 | {:.3f} | "
      "[{:.3f}, {:.3f}] |\n\nEach run gives the mean NEES over its 3 trackers (20 targets); the "
      "runs are resampled with replacement, so the correlation within a run is in the "
      "interval.\n\n## Checks\n\n",
      c.nees.runs, c.nees.trackers.dimension, c.nees.trackers.mean, c.nees.trackers.low,
      c.nees.trackers.high, c.nees.targets.mean, c.nees.targets.low, c.nees.targets.high);
  for (const NetworkCheck& check : checks)
    md << "- " << (check.pass ? "PASS" : "FAIL") << ": " << check.name << " (" << check.detail
       << ")\n";
  return md.str();
}

JsonValue Json(const Cases& c, const std::vector<NetworkCheck>& checks, bool all_pass) {
  JsonValue j;
  j.Set("format", "ldst.network_reproduce.v2");
  j.Set("monte_carlo_runs", c.headline.runs);
  j.Set("nees_runs", c.nees.runs);
  auto array = [](const std::vector<double>& v) {
    JsonValue a = JsonValue::Array{};
    for (double x : v) a.Push(x);
    return a;
  };
  JsonValue headline;
  for (const auto& [name, e] :
       {std::pair{"before", &c.headline.before}, std::pair{"network", &c.headline.network},
        std::pair{"network_scale", &c.headline.network_scale},
        std::pair{"reference", &c.headline.reference}, std::pair{"floor", &c.headline.floor}}) {
    headline.Set(std::string(name) + "_m", array(e->total_m));
    headline.Set(std::string(name) + "_calibration_m", array(e->calibration_m));
  }
  headline.Set("tracker_nees", c.nees.trackers.mean);
  headline.Set("target_nees", c.nees.targets.mean);
  j.Set("headline", std::move(headline));
  j.Set("worth_one_surveyed_point_targets", c.sweep.worth_one_point);
  j.Set("worth_two_surveyed_points_targets", c.sweep.worth_two_points);
  JsonValue list = JsonValue::Array{};
  for (const NetworkCheck& check : checks) {
    JsonValue item;
    item.Set("name", check.name);
    item.Set("pass", check.pass);
    item.Set("detail", check.detail);
    list.Push(std::move(item));
  }
  j.Set("checks", std::move(list));
  j.Set("all_checks_pass", all_pass);
  return j;
}

}  // namespace

bool NetworkReproduceReport::AllPass() const {
  return std::all_of(checks.begin(), checks.end(), [](const NetworkCheck& c) { return c.pass; });
}

Result<NetworkReproduceReport> ReproduceNetwork(const NetworkReproduceOptions& options,
                                                std::ostream& log) {
  if (options.runs < 1) return InvalidArgument("network-reproduce: runs must be >= 1");
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec)
    return IoError("network-reproduce: cannot create " + options.out_dir + ": " + ec.message());
  Cases c;
  if (options.nees_runs < 1) return InvalidArgument("network-reproduce: nees_runs must be >= 1");
  if (!(options.plant.covariance_factor > 0.0) || !(options.plant.calibration_factor >= 0.0))
    return InvalidArgument(
        "network-reproduce: plant factors must be > 0 (covariance) and >= 0 (calibration)");
  log << "network-reproduce: 3 trackers + 20 targets, " << options.runs << " runs\n";
  Result<HeadlineCase> headline = RunHeadlineCase(options.runs, options.first_seed, options.plant);
  if (!headline.ok()) return headline.status();
  c.headline = std::move(headline).value();
  log << "network-reproduce: error against the number of common targets\n";
  Result<TargetSweepCase> sweep =
      RunTargetSweepCase(options.runs, options.first_seed + 100000, options.plant);
  if (!sweep.ok()) return sweep.status();
  c.sweep = std::move(sweep).value();
  log << "network-reproduce: gauge cases\n";
  Result<std::vector<GaugeCase>> gauge = RunGaugeCases(options.runs, options.first_seed + 200000);
  if (!gauge.ok()) return gauge.status();
  c.gauge = std::move(gauge).value();
  log << "network-reproduce: NEES, " << options.nees_runs << " runs\n";
  Result<NeesCase> nees =
      RunNeesCase(options.nees_runs, options.first_seed + 300000, options.plant);
  if (!nees.ok()) return nees.status();
  c.nees = std::move(nees).value();

  NetworkReproduceReport report;
  report.checks = Checks(c);
  const std::pair<const char*, plot::Figure> figures[] = {
      {"network_error_per_tracker.svg", PerTrackerFigure(c.headline)},
      {"network_error_vs_targets.svg", TargetSweepFigure(c.sweep)},
      {"network_gauge.svg", GaugeFigure(c.gauge)},
      {"network_nees.svg", NeesFigurePlot(c.nees)}};
  for (const auto& [name, figure] : figures) {
    if (Status st = plot::WriteSvg(figure, options.out_dir + "/" + name); !st.ok()) return st;
    report.files.push_back(name);
  }
  if (Status st = io::WriteTextFileAtomic(options.out_dir + "/network_summary.md",
                                          Markdown(c, report.checks, options.plant));
      !st.ok())
    return st;
  report.files.push_back("network_summary.md");
  if (Status st = io::WriteJsonFile(options.out_dir + "/network_summary.json",
                                    Json(c, report.checks, report.AllPass()));
      !st.ok())
    return st;
  report.files.push_back("network_summary.json");
  return report;
}

int RunNetworkReproduce(const std::vector<std::string>& args, std::ostream& out,
                        std::ostream& err) {
  auto flags = std::make_unique<CLI::App>(
      "Monte Carlo runs of the network self-calibration scenarios; writes network_summary.md, "
      "network_summary.json and SVG figures. Exit code 1 when a check fails.",
      "ldst network-reproduce");
  Configure(*flags);
  NetworkReproduceOptions options;
  flags->add_option("--out", options.out_dir, "output folder");
  flags->add_option("--runs", options.runs, "Monte Carlo runs per case (>= 1)");
  flags->add_option("--nees-runs", options.nees_runs, "Monte Carlo runs of the NEES case (>= 1)");
  flags->add_option("--seed", options.first_seed, "seed of the first run");
  flags->add_option("--plant-covariance-factor", options.plant.covariance_factor,
                    "testing the checks: multiply every network covariance by this (> 0)");
  flags->add_option("--plant-calibration-factor", options.plant.calibration_factor,
                    "testing the checks: make every network estimate's error this many times "
                    "larger (>= 0)");
  if (std::optional<int> code = Parse(*flags, args, out, err)) return *code;
  if (options.runs < 1 || options.nees_runs < 1) {
    err << "ldst network-reproduce: --runs and --nees-runs must be >= 1\n";
    return kExitUsage;
  }
  Result<NetworkReproduceReport> report = ReproduceNetwork(options, err);
  if (!report.ok()) {
    err << "ldst network-reproduce: " << report.status().message() << "\n";
    return kExitFailed;
  }
  for (const NetworkCheck& check : report->checks)
    out << (check.pass ? "PASS" : "FAIL") << ": " << check.name << " (" << check.detail << ")\n";
  out << "written to " << options.out_dir << "/network_summary.md\n";
  return report->AllPass() ? kExitOk : kExitFailed;
}

}  // namespace ldst::cli
