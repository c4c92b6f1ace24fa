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

constexpr double kReferenceFactor = 1.2;  // network within 1.2x of the 2-point calibration
constexpr double kFloorFactor = 1.3;      // and within 1.3x of the sensor floor

struct Cases {
  HeadlineCase headline;
  TargetSweepCase sweep;
  std::vector<GaugeCase> gauge;
};

std::vector<NetworkCheck> Checks(const Cases& c) {
  std::vector<NetworkCheck> checks;
  const HeadlineCase& h = c.headline;
  bool ref = true, floor = true;
  std::string ref_detail, floor_detail;
  for (std::size_t t = 0; t < h.network_m.size(); ++t) {
    ref = ref && h.network_m[t] <= kReferenceFactor * h.reference_m[t];
    floor = floor && h.network_m[t] <= kFloorFactor * h.floor_m[t];
    const char name = static_cast<char>('a' + t);
    ref_detail +=
        fmt::format("{}trk-{} {:.3f}", t ? ", " : "", name, h.network_m[t] / h.reference_m[t]);
    floor_detail +=
        fmt::format("{}trk-{} {:.3f}", t ? ", " : "", name, h.network_m[t] / h.floor_m[t]);
  }
  checks.push_back({fmt::format("3 trackers + 20 targets, no surveyed point: network error at 1 km "
                                "within {}x of the 2-point reference calibration",
                                kReferenceFactor),
                    ref, "network/reference: " + ref_detail});
  checks.push_back({fmt::format("3 trackers + 20 targets, no surveyed point: network error at 1 km "
                                "within {}x of the sensor floor",
                                kFloorFactor),
                    floor, "network/floor: " + floor_detail});
  bool gauge = true;
  std::string gauge_detail;
  for (const GaugeCase& g : c.gauge) {
    gauge = gauge && g.runs_as_expected == g.runs;
    gauge_detail += fmt::format("{}{}: {}/{} runs as expected", gauge_detail.empty() ? "" : "; ",
                                g.name, g.runs_as_expected, g.runs);
  }
  checks.push_back({"a gauge (held direction) only for two static trackers", gauge, gauge_detail});
  for (const auto& [label, nees] : {std::pair{"tracker parameters", h.tracker_nees},
                                    std::pair{"target positions", h.target_nees}})
    checks.push_back({fmt::format("NEES of the {} inside its 95 % chi-square band", label),
                      nees.Inside(),
                      fmt::format("{:.3f} in [{:.3f}, {:.3f}] over {} runs", nees.mean,
                                  nees.band_low, nees.band_high, h.runs)});
  return checks;
}

std::string Markdown(const Cases& c, const std::vector<NetworkCheck>& checks) {
  const HeadlineCase& h = c.headline;
  const TargetSweepCase& s = c.sweep;
  std::ostringstream md;
  md << "# Network self-calibration, " << h.runs << " Monte Carlo runs per case\n\n"
     << "Error at 1 km: the mean position error of 8 fresh sightings at 1000 m (azimuths 0, 45, "
        "..., 315 deg, elevation 1 deg), median over the runs. Reference calibration: the batch "
        "estimator per tracker (paper model) on surveyed points with the same number of "
        "sightings per tracker. Sensor floor: the true parameters (what is left is the GNSS "
        "noise and the LDS linearity, docs/model.md 2.4).\n\n"
     << "## Error at 1 km per tracker (3 trackers, 20 common targets x 5 sightings, no surveyed "
        "point)\n\n![error per tracker](network_error_per_tracker.svg)\n\n"
     << "| tracker | before | network | reference (2 points) | sensor floor | network/reference "
        "| network/floor |\n|---|---|---|---|---|---|---|\n";
  for (std::size_t t = 0; t < h.network_m.size(); ++t)
    md << fmt::format("| trk-{} | {:.2f} m | {:.2f} m | {:.2f} m | {:.2f} m | {:.3f} | {:.3f} |\n",
                      static_cast<char>('a' + t), h.before_m[t], h.network_m[t], h.reference_m[t],
                      h.floor_m[t], h.network_m[t] / h.reference_m[t],
                      h.network_m[t] / h.floor_m[t]);
  md << "\n## Error after calibration against the number of common targets\n\n"
     << "![error vs targets](network_error_vs_targets.svg)\n\n"
     << "Mean of the 3 trackers' errors, median over the runs; the reference calibrations use "
     << s.reference_sightings
     << " sightings per tracker.\n\n| common targets | network |\n|---|---|\n";
  for (std::size_t i = 0; i < s.targets.size(); ++i)
    md << fmt::format("| {} | {:.2f} m |\n", s.targets[i], s.network_m[i]);
  md << fmt::format(
      "| reference, 1 surveyed point | {:.2f} m |\n| reference, 2 surveyed points | "
      "{:.2f} m |\n| sensor floor | {:.2f} m |\n\n",
      s.one_point_m, s.two_points_m, s.floor_m);
  auto worth = [](int n, const char* what) {
    return n > 0 ? fmt::format("**{} common targets are worth {}**", n, what)
                 : fmt::format("no tested number of common targets is worth {}", what);
  };
  md << worth(s.worth_one_point, "one surveyed point") << "; "
     << worth(s.worth_two_points, "two surveyed points")
     << " (the smallest tested number of common targets whose network error is no larger than "
        "the reference calibration's on that many surveyed points).\n\n";
  md << "## Gauge cases (15 common targets)\n\n![gauge cases](network_gauge.svg)\n\n"
     << "| case | rank | undetermined (first run) | along the baseline | across it |\n"
     << "|---|---|---|---|---|\n";
  for (const GaugeCase& g : c.gauge)
    md << fmt::format("| {} | {} of {} | {} | {:.2f} m | {:.2f} m |\n", g.name,
                      g.rank_min == g.rank_max ? fmt::format("{}", g.rank_min)
                                               : fmt::format("{}-{}", g.rank_min, g.rank_max),
                      g.parameters, g.gauge, g.along_m, g.across_m);
  md << fmt::format(
      "\n## NEES (3 dof, one sample per run)\n\n![NEES](network_nees.svg)\n\n"
      "| NEES of | mean | 95 % band |\n|---|---|---|\n"
      "| tracker parameters | {:.3f} | [{:.3f}, {:.3f}] |\n| target positions | {:.3f} | "
      "[{:.3f}, {:.3f}] |\n\nRun k samples tracker k mod 3 and target k mod 20, so the samples "
      "are independent; over every tracker and target of every run (correlated within a run, "
      "no band) the means are {:.3f} and {:.3f}.\n\n## Checks\n\n",
      h.tracker_nees.mean, h.tracker_nees.band_low, h.tracker_nees.band_high, h.target_nees.mean,
      h.target_nees.band_low, h.target_nees.band_high, h.tracker_nees_all, h.target_nees_all);
  for (const NetworkCheck& check : checks)
    md << "- " << (check.pass ? "PASS" : "FAIL") << ": " << check.name << " (" << check.detail
       << ")\n";
  return md.str();
}

JsonValue Json(const Cases& c, const std::vector<NetworkCheck>& checks, bool all_pass) {
  JsonValue j;
  j.Set("format", "ldst.network_reproduce.v1");
  j.Set("monte_carlo_runs", c.headline.runs);
  JsonValue headline;
  auto array = [](const std::vector<double>& v) {
    JsonValue a = JsonValue::Array{};
    for (double x : v) a.Push(x);
    return a;
  };
  headline.Set("before_m", array(c.headline.before_m));
  headline.Set("network_m", array(c.headline.network_m));
  headline.Set("reference_m", array(c.headline.reference_m));
  headline.Set("floor_m", array(c.headline.floor_m));
  headline.Set("tracker_nees", c.headline.tracker_nees.mean);
  headline.Set("target_nees", c.headline.target_nees.mean);
  j.Set("headline", std::move(headline));
  j.Set("worth_one_surveyed_point_targets", c.sweep.worth_one_point);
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
  log << "network-reproduce: 3 trackers + 20 targets, " << options.runs << " runs\n";
  Result<HeadlineCase> headline = RunHeadlineCase(options.runs, options.first_seed);
  if (!headline.ok()) return headline.status();
  c.headline = std::move(headline).value();
  log << "network-reproduce: error against the number of common targets\n";
  Result<TargetSweepCase> sweep = RunTargetSweepCase(options.runs, options.first_seed + 100000);
  if (!sweep.ok()) return sweep.status();
  c.sweep = std::move(sweep).value();
  log << "network-reproduce: gauge cases\n";
  Result<std::vector<GaugeCase>> gauge = RunGaugeCases(options.runs, options.first_seed + 200000);
  if (!gauge.ok()) return gauge.status();
  c.gauge = std::move(gauge).value();

  NetworkReproduceReport report;
  report.checks = Checks(c);
  const std::pair<const char*, plot::Figure> figures[] = {
      {"network_error_per_tracker.svg", PerTrackerFigure(c.headline)},
      {"network_error_vs_targets.svg", TargetSweepFigure(c.sweep)},
      {"network_gauge.svg", GaugeFigure(c.gauge)},
      {"network_nees.svg", NeesFigurePlot(c.headline)}};
  for (const auto& [name, figure] : figures) {
    if (Status st = plot::WriteSvg(figure, options.out_dir + "/" + name); !st.ok()) return st;
    report.files.push_back(name);
  }
  if (Status st = io::WriteTextFileAtomic(options.out_dir + "/network_summary.md",
                                          Markdown(c, report.checks));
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
  flags->add_option("--seed", options.first_seed, "seed of the first run");
  if (std::optional<int> code = Parse(*flags, args, out, err)) return *code;
  if (options.runs < 1) {
    err << "ldst network-reproduce: --runs must be >= 1\n";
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
