#include "commands.hpp"

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "base/exit_codes.hpp"
#include "base/status_macros.hpp"
#include "cli/command_line.hpp"
#include "estimation/estimator_choice.hpp"
#include "io/csv.hpp"
#include "io/json.hpp"
#include "io/sightings_csv.hpp"
#include "model/param_set.hpp"
#include "model/positioning.hpp"
#include "network_command.hpp"
#include "network_reproduce.hpp"
#include "observations_command.hpp"
#include "report/calibration_json.hpp"
#include "reproduce.hpp"
#include "scenario_json.hpp"
#include "sim/simulator.hpp"

namespace ldst::cli {
namespace {

// A subcommand's flags: "ldst <command>" in its usage line and its messages.
std::unique_ptr<CLI::App> NewCommand(const std::string& command, const std::string& summary) {
  auto app = std::make_unique<CLI::App>(summary, "ldst " + command);
  Configure(*app);
  return app;
}

void PrintReadReport(const std::string& path, const io::ReadReport& report, std::ostream& err) {
  if (report.rows_skipped == 0) return;
  err << path << ": skipped " << report.rows_skipped << " malformed row(s), read "
      << report.rows_read << "\n";
  std::size_t shown = 0;
  for (const io::RowIssue& issue : report.issues) {
    if (++shown > 20) {
      err << "  ... and " << report.issues.size() - 20 << " more\n";
      break;
    }
    err << "  " << issue.message << "\n";
  }
}

Status WriteTruthCsv(const std::string& path, const std::vector<sim::TruthRow>& truth) {
  std::vector<std::string> columns = {
      "stamp_s",      "tracker_id",       "target_id",      "reference_id",  "true_lat_deg",
      "true_lon_deg", "true_height_m",    "true_ecef_x_m",  "true_ecef_y_m", "true_ecef_z_m",
      "true_range_m", "true_heading_deg", "true_pitch_deg", "true_roll_deg"};
  for (Param p : AllParams()) columns.emplace_back("true_" + std::string(ParamName(p)));
  io::CsvWriter csv(columns);
  for (const sim::TruthRow& t : truth) {
    csv.AddFixed(t.stamp_s, 6).Add(t.tracker_id).Add(t.target_id).Add(t.reference_id);
    csv.AddFixed(t.point.lat_deg, 10).AddFixed(t.point.lon_deg, 10).AddFixed(t.point.height_m, 4);
    csv.AddFixed(t.point_ecef_m.x(), 4)
        .AddFixed(t.point_ecef_m.y(), 4)
        .AddFixed(t.point_ecef_m.z(), 4);
    csv.AddFixed(t.range_m, 4).AddFixed(geo::RadToDeg(t.attitude.heading_rad), 8);
    csv.AddFixed(geo::RadToDeg(t.attitude.pitch_rad), 8)
        .AddFixed(geo::RadToDeg(t.attitude.roll_rad), 8);
    for (Param p : AllParams()) csv.Add(t.errors(Index(p)));
    if (Status st = csv.EndRow(); !st.ok()) return st;
  }
  return csv.WriteFile(path);
}

struct CalibrateFlags {
  std::string observations_path, references_path, model_name = "tilt", params_text;
  std::string estimator = "auto", loss = "cauchy", tracker, out_path = "cal.json";
  double random_walk_psd = 0.0;
};

std::unique_ptr<CLI::App> CalibrateCommand(CalibrateFlags* f) {
  auto flags = NewCommand(
      "calibrate",
      "Estimates the tracker's attitude and installation errors from the sightings whose\n"
      "reference_id is set, and writes the parameters, covariance and report.");
  flags->add_option("--observations", f->observations_path, "observations CSV")->required();
  flags->add_option("--references", f->references_path, "reference points CSV")->required();
  flags->add_option(
      "--model", f->model_name,
      "attitude-error model: paper (dphi, dH_gamma, alpha), tilt "
      "(psi_e, psi_n, psi_u, alpha, gamma) or euler (delta heading/pitch/roll, alpha, gamma)");
  flags->add_option("--params", f->params_text,
                    "parameter set: a list (psi_e_rad,alpha_rad) or +/- changes to the "
                    "model's set (+range_bias_m,+range_scale,-psi_n_rad)");
  flags->add_option(
      "--estimator", f->estimator,
      "auto (paper model: the paper's estimator; else batch), paper, batch, recursive");
  flags->add_option("--loss", f->loss, "robust loss of the batch estimator: cauchy, huber, none");
  flags->add_option("--random-walk-psd", f->random_walk_psd,
                    "recursive: random-walk PSD of the attitude errors (rad^2/s)");
  flags->add_option("--tracker", f->tracker,
                    "calibrate this tracker (required when the file has several)");
  flags->add_option("--out", f->out_path, "calibration file to write");
  return flags;
}

// The estimator `ldst calibrate --model --params --estimator --loss --random-walk-psd` asks
// for. InvalidArgument naming the flag.
Result<EstimatorSpec> EstimatorFromFlags(const CalibrateFlags& f) {
  EstimatorSpec spec;
  const std::optional<AttitudeModel> model = AttitudeModelFromName(f.model_name);
  if (!model) return InvalidArgument("--model must be paper, tilt or euler");
  spec.model = *model;
  spec.params = DefaultParams(*model);
  if (!f.params_text.empty()) {
    LDST_ASSIGN_OR_RETURN(spec.params,
                          ResolveParamSet(SplitParamList(f.params_text), spec.params, "--params"));
  }
  LDST_ASSIGN_OR_RETURN(
      spec.kind, ChooseEstimator(f.estimator, *model, !f.params_text.empty(), "--estimator"));
  LDST_ASSIGN_OR_RETURN(spec.loss, RobustLossFromName(f.loss, "--loss"));
  spec.random_walk_psd = f.random_walk_psd;
  return spec;
}

}  // namespace

int RunSimulate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  auto flags = NewCommand(
      "simulate", "Simulates a tracker: writes observations.csv, references.csv and truth.csv.");
  std::string scenario_name = "paper:12", dir = "out/simulate";
  long seed = 1;
  flags->add_option("--scenario", scenario_name,
                    "paper:1 .. paper:13, network:TRACKERS:TARGETS[:SURVEYED][:moving], "
                    "network:untagged:SPACING_M (targets of opportunity), or a scenario JSON file");
  flags->add_option("--seed", seed, "random seed; the same seed gives the same files");
  flags->add_option("--out", dir, "output folder");
  if (std::optional<int> code = Parse(*flags, args, out, err)) return *code;
  std::string description;
  Result<sim::SimulatedRun> run = InvalidArgument("no scenario");
  if (scenario_name.rfind("network:", 0) == 0) {
    run = SimulateNetworkScenario(scenario_name, static_cast<std::uint64_t>(seed), &description);
    if (!run.ok() && run.status().code() == StatusCode::kInvalidArgument) {
      err << "ldst simulate: " << run.status().message() << "\n";
      return kExitUsage;
    }
  } else {
    Result<sim::Scenario> scenario = LoadScenario(scenario_name);
    if (!scenario.ok()) {
      err << "ldst simulate: " << scenario.status().message() << "\n";
      return kExitUsage;
    }
    description = scenario->description;
    run = sim::Simulate(*scenario, static_cast<std::uint64_t>(seed));
  }
  if (!run.ok()) {
    err << "ldst simulate: " << run.status().message() << "\n";
    return kExitFailed;
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  for (const Status& st : {io::WriteObservationsCsv(dir + "/observations.csv", run->observations),
                           io::WriteReferencesCsv(dir + "/references.csv", run->references),
                           WriteTruthCsv(dir + "/truth.csv", run->truth)}) {
    if (!st.ok()) {
      err << "ldst simulate: " << st.message() << "\n";
      return kExitFailed;
    }
  }
  out << description << ": " << run->observations.size() << " sightings (" << run->references.size()
      << " reference points) written to " << dir << "\n";
  return kExitOk;
}

int RunCalibrate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (std::find(args.begin(), args.end(), "--network") != args.end())
    return RunCalibrateNetwork(args, out, err);
  CalibrateFlags f;
  if (std::optional<int> code = Parse(*CalibrateCommand(&f), args, out, err)) return *code;

  Result<EstimatorSpec> estimator = EstimatorFromFlags(f);
  if (!estimator.ok()) {
    err << "ldst calibrate: " << estimator.status().message() << "\n";
    return kExitUsage;
  }

  io::ReadReport obs_report, ref_report;
  Result<std::vector<Observation>> observations =
      io::ReadObservationsCsv(f.observations_path, SightingSigmas{}, &obs_report);
  if (!observations.ok()) {
    err << "ldst calibrate: " << observations.status().message() << "\n";
    return kExitFailed;
  }
  PrintReadReport(f.observations_path, obs_report, err);
  Result<std::vector<ReferencePoint>> references =
      io::ReadReferencesCsv(f.references_path, &ref_report);
  if (!references.ok()) {
    err << "ldst calibrate: " << references.status().message() << "\n";
    return kExitFailed;
  }
  PrintReadReport(f.references_path, ref_report, err);

  std::set<std::string> trackers;
  for (const Observation& o : *observations)
    if (o.reference_id) trackers.insert(o.tracker_id);
  if (f.tracker.empty()) {
    if (trackers.size() > 1) {
      err << "ldst calibrate: the file holds reference sightings of " << trackers.size()
          << " trackers; choose one with --tracker (";
      for (const std::string& t : trackers) err << " " << t;
      err << " )\n";
      return kExitUsage;
    }
    if (!trackers.empty()) f.tracker = *trackers.begin();
  }
  std::vector<Observation> mine;
  for (const Observation& o : *observations)
    if (o.tracker_id == f.tracker) mine.push_back(o);
  Result<std::vector<ReferenceSighting>> sightings = PrepareReferenceSightings(mine, *references);
  if (!sightings.ok()) {
    err << "ldst calibrate: " << sightings.status().message() << "\n";
    return kExitFailed;
  }

  Result<EstimationSummary> ran = RunEstimator(*estimator, *sightings);
  if (!ran.ok()) {
    err << "ldst calibrate: " << ran.status().message() << "\n";
    return ran.status().code() == StatusCode::kInvalidArgument ? kExitUsage : kExitFailed;
  }
  const EstimationSummary& summary = *ran;
  out << "tracker " << (f.tracker.empty() ? "(none)" : f.tracker) << ", " << sightings->size()
      << " reference sighting(s)\n"
      << summary.Report();
  if (!summary.status.ok()) {
    err << "ldst calibrate: " << summary.status.ToString() << "\n";
    return kExitFailed;
  }
  Calibration calibration = summary.ToCalibration("", f.tracker);
  calibration.calibration_id = report::CalibrationIdFor(f.tracker, calibration.values);
  if (Status st = io::WriteJsonFile(f.out_path, report::CalibrationToJson(calibration, summary));
      !st.ok()) {
    err << "ldst calibrate: " << st.message() << "\n";
    return kExitFailed;
  }
  out << "calibration " << calibration.calibration_id << " written to " << f.out_path << "\n";
  return kExitOk;
}

int RunPosition(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  auto flags = NewCommand(
      "position",
      "Positions the target sightings (reference_id empty) of an observations file, with a\n"
      "calibration applied when given, and writes WGS-84 and ECEF positions with 1-sigma ENU.");
  std::string observations_path, calibration_path, rows = "targets", out_path = "positions.csv";
  flags->add_option("--observations", observations_path, "observations CSV")->required();
  flags->add_option("--calibration", calibration_path,
                    "cal.json from ldst calibrate (applied to its tracker's rows)");
  flags->add_option("--rows", rows, "targets (reference_id empty) or all");
  flags->add_option("--out", out_path, "positions CSV to write");
  if (std::optional<int> code = Parse(*flags, args, out, err)) return *code;
  if (rows != "targets" && rows != "all") {
    err << "ldst position: --rows must be targets or all\n";
    return kExitUsage;
  }
  Calibration calibration;
  bool calibrated = false;
  if (!calibration_path.empty()) {
    Result<io::JsonValue> json = io::ReadJsonFile(calibration_path);
    Result<Calibration> parsed =
        json.ok() ? report::CalibrationFromJson(*json) : Result<Calibration>(json.status());
    if (!parsed.ok()) {
      err << "ldst position: " << calibration_path << ": " << parsed.status().message() << "\n";
      return kExitFailed;
    }
    calibration = *parsed;
    calibrated = true;
  }
  io::ReadReport report;
  Result<std::vector<Observation>> observations =
      io::ReadObservationsCsv(observations_path, SightingSigmas{}, &report);
  if (!observations.ok()) {
    err << "ldst position: " << observations.status().message() << "\n";
    return kExitFailed;
  }
  PrintReadReport(observations_path, report, err);

  const TargetLocator corrected(calibration.values), raw;
  std::vector<io::PositionRow> positions;
  std::size_t other_tracker = 0, failed = 0;
  for (std::size_t i = 0; i < observations->size(); ++i) {
    const Observation& o = (*observations)[i];
    if (rows == "targets" && o.reference_id) continue;
    const bool apply =
        calibrated && (calibration.tracker_id.empty() || calibration.tracker_id == o.tracker_id);
    if (calibrated && !apply) ++other_tracker;
    LocateOptions options;
    options.calibration_covariance = apply ? &calibration.covariance : nullptr;
    Result<TargetFix> fix = LocateTarget(o, apply ? corrected : raw, options);
    if (!fix.ok()) {
      ++failed;
      err << fmt::format("observation {} (stamp_s {:.6f}): {}\n", i, o.stamp_s,
                         fix.status().message());
      continue;
    }
    io::PositionRow row;
    row.stamp_s = o.stamp_s;
    row.tracker_id = o.tracker_id;
    row.target_id = o.target_id.value_or(o.reference_id.value_or(""));
    row.position = fix->geodetic;
    row.ecef_m = fix->ecef_m;
    row.sigma_enu_m = fix->covariance_enu_m2.diagonal().cwiseMax(0.0).cwiseSqrt();
    row.calibration_id = apply ? calibration.calibration_id : "";
    positions.push_back(std::move(row));
  }
  if (Status st = io::WritePositionsCsv(out_path, positions); !st.ok()) {
    err << "ldst position: " << st.message() << "\n";
    return kExitFailed;
  }
  out << positions.size() << " position(s) written to " << out_path;
  if (calibrated) out << " with calibration " << calibration.calibration_id;
  out << "\n";
  if (other_tracker > 0)
    err << "ldst position: " << other_tracker
        << " row(s) of other trackers left uncalibrated (calibration is for "
        << calibration.tracker_id << ")\n";
  if (failed > 0) err << "ldst position: " << failed << " row(s) could not be positioned\n";
  return kExitOk;
}

int RunReproduce(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  auto flags = NewCommand(
      "reproduce",
      "Runs the paper's conditions 1-13 and writes CSV, SVG figures like its Figures 3-6,\n"
      "summary.md and summary.json. Exit code 1 when a check against the paper fails.");
  ReproduceOptions options;
  flags->add_option("--out", options.out_dir, "output folder");
  flags->add_option("--runs", options.monte_carlo_runs, "Monte Carlo runs per condition");
  flags->add_option("--consistency-runs", options.consistency_runs,
                    "Monte Carlo runs of the NEES consistency check");
  flags->add_option("--seed", options.seed, "first seed");
  if (std::optional<int> code = Parse(*flags, args, out, err)) return *code;
  Result<io::JsonValue> summary = RunReproduction(options, out);
  if (!summary.ok()) {
    err << "ldst reproduce: " << summary.status().ToString() << "\n";
    return kExitFailed;
  }
  out << "\nchecks:\n";
  for (const io::JsonValue& c : summary->Find("checks")->AsArray())
    out << "  [" << (c.Find("pass")->AsBool() ? "pass" : "FAIL") << "] "
        << c.Find("name")->AsString() << ": " << c.Find("detail")->AsString() << "\n";
  out << "report: " << options.out_dir << "/summary.md, " << options.out_dir << "/summary.json\n";
  return summary->Find("all_checks_pass")->AsBool() ? kExitOk : kExitFailed;
}

int RunLdst(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  const char* usage =
      "usage: ldst <command> [flags]   (ldst <command> --help for its flags)\n\n"
      "Offline INS/GPS/LDS tracker tools (core library only):\n"
      "  simulate   simulate a tracker: observations.csv, references.csv, truth.csv\n"
      "  calibrate  estimate attitude and installation errors from reference sightings -> "
      "cal.json\n"
      "  position   position target sightings, optionally calibrated -> positions.csv\n"
      "  reproduce  the paper's conditions 1-13: figures, summary.md, summary.json\n"
      "  observations  a recording of ldst-ingest --record -> observations.csv\n"
      "  network-reproduce  network self-calibration Monte Carlo -> network_summary.md\n";
  if (argv.size() < 2 || argv[1] == "--help" || argv[1] == "-h" || argv[1] == "help") {
    (argv.size() < 2 ? err : out) << usage;
    return argv.size() < 2 ? kExitUsage : kExitOk;
  }
  const std::vector<std::string> args(argv.begin() + 2, argv.end());
  const std::string& command = argv[1];
  if (command == "simulate") return RunSimulate(args, out, err);
  if (command == "calibrate") return RunCalibrate(args, out, err);
  if (command == "position") return RunPosition(args, out, err);
  if (command == "reproduce") return RunReproduce(args, out, err);
  if (command == "observations") return RunObservations(args, out, err);
  if (command == "network-reproduce") return RunNetworkReproduce(args, out, err);
  err << "ldst: unknown command '" << command << "'\n" << usage;
  return kExitUsage;
}

}  // namespace ldst::cli
