#include "network_command.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <vector>

#include <fmt/format.h>

#include "base/exit_codes.hpp"
#include "cli/command_line.hpp"
#include "estimation/network_estimator.hpp"
#include "io/csv.hpp"
#include "io/file_io.hpp"
#include "io/json.hpp"
#include "io/sightings_csv.hpp"
#include "network_untagged.hpp"
#include "report/calibration_json.hpp"
#include "sim/network_scenario.hpp"

namespace ldst::cli {
namespace {

struct NetworkFlags {
  bool network = false;
  std::string observations_path, references_path, model_name = "tilt", out_dir;
  std::vector<std::string> cv_targets;
  // The trackers' LDS (sensor settings): the simulator's by default (sim/scenario.hpp NoiseSpec).
  LdsLinearity lds{0.0015, 300.0, 0.005};
};

// With constant-velocity targets the file gains their reference stamp and velocity (ENU at the
// target) columns, empty for the static targets.
Status WriteTargetsCsv(const std::string& path, const NetworkSolution& solution) {
  std::vector<std::string> header = {"target_id", "lat_deg",  "lon_deg",  "height_m",
                                     "ecef_x_m",  "ecef_y_m", "ecef_z_m", "sigma_e_m",
                                     "sigma_n_m", "sigma_u_m"};
  const bool tracks = std::any_of(solution.targets.begin(), solution.targets.end(),
                                  [](const auto& t) { return t.constant_velocity; });
  if (tracks)
    header.insert(header.end(), {"stamp_s", "vel_e_mps", "vel_n_mps", "vel_u_mps",
                                 "sigma_vel_e_mps", "sigma_vel_n_mps", "sigma_vel_u_mps"});
  io::CsvWriter csv(header);
  for (const NetworkTargetEstimate& t : solution.targets) {
    if (t.is_reference) continue;
    const Eigen::Vector3d sigma = t.covariance_enu_m2.diagonal().cwiseMax(0.0).cwiseSqrt();
    csv.Add(t.epoch == 0 ? t.target_id : fmt::format("{}@{}", t.target_id, t.epoch));
    csv.AddFixed(t.geodetic.lat_deg, 9).AddFixed(t.geodetic.lon_deg, 9);
    csv.AddFixed(t.geodetic.height_m, 4);
    csv.AddFixed(t.ecef_m.x(), 4).AddFixed(t.ecef_m.y(), 4).AddFixed(t.ecef_m.z(), 4);
    csv.AddFixed(sigma(0), 4).AddFixed(sigma(1), 4).AddFixed(sigma(2), 4);
    if (tracks && t.constant_velocity) {
      const Eigen::Vector3d v = t.velocity_enu_mps;
      const Eigen::Vector3d v_sigma =
          t.velocity_covariance_enu_m2ps2.diagonal().cwiseMax(0.0).cwiseSqrt();
      csv.AddFixed(t.stamp_s, 3).AddFixed(v(0), 4).AddFixed(v(1), 4).AddFixed(v(2), 4);
      csv.AddFixed(v_sigma(0), 4).AddFixed(v_sigma(1), 4).AddFixed(v_sigma(2), 4);
    } else if (tracks) {
      for (int c = 0; c < 7; ++c) csv.Add("");
    }
    if (Status st = csv.EndRow(); !st.ok()) return st;
  }
  return csv.WriteFile(path);
}

Status WriteOutputs(const NetworkFlags& f, const NetworkSolution& solution, std::ostream& out) {
  const std::string cal_dir = f.out_dir + "/calibrations";
  std::error_code ec;
  std::filesystem::create_directories(cal_dir, ec);
  if (ec) return IoError(fmt::format("{}: cannot create it: {}", cal_dir, ec.message()));
  for (const NetworkTrackerSolution& t : solution.trackers) {
    if (!t.summary.IsSolutionUsable()) continue;
    Calibration calibration = t.summary.ToCalibration("", t.tracker_id);
    calibration.calibration_id = report::CalibrationIdFor(t.tracker_id, calibration.values);
    const std::string path = cal_dir + "/" + t.tracker_id + ".json";
    if (Status st = io::WriteJsonFile(path, report::CalibrationToJson(calibration, t.summary));
        !st.ok())
      return st;
    out << "tracker " << t.tracker_id << ": calibration " << calibration.calibration_id
        << " written to " << path << "\n";
  }
  if (Status st = WriteTargetsCsv(f.out_dir + "/targets.csv", solution); !st.ok()) return st;
  return io::WriteTextFileAtomic(f.out_dir + "/report.txt", solution.Report());
}

Result<NetworkProblem> LoadProblem(const NetworkFlags& f, std::ostream& err) {
  const std::optional<AttitudeModel> model = AttitudeModelFromName(f.model_name);
  if (!model) return InvalidArgument("--model must be paper, tilt or euler");
  if (Status s = f.lds.Check("--lds: "); !s.ok()) return s;
  NetworkProblem problem;
  io::ReadReport report;
  Result<std::vector<Observation>> observations =
      io::ReadObservationsCsv(f.observations_path, SightingSigmas{}, &report);
  if (!observations.ok()) return observations.status();
  for (const io::RowIssue& issue : report.issues)
    err << f.observations_path << ": skipped: " << issue.message << "\n";
  problem.sightings = std::move(observations).value();
  problem.constant_velocity_targets.insert(f.cv_targets.begin(), f.cv_targets.end());
  if (!f.references_path.empty()) {
    Result<std::vector<ReferencePoint>> references =
        io::ReadReferencesCsv(f.references_path, &report);
    if (!references.ok()) return references.status();
    problem.references = std::move(references).value();
  }
  for (const Observation& o : problem.sightings) {
    const bool known = std::any_of(problem.trackers.begin(), problem.trackers.end(),
                                   [&](const auto& t) { return t.tracker_id == o.tracker_id; });
    if (!known) {
      NetworkTrackerSpec spec;
      spec.tracker_id = o.tracker_id;
      spec.model = *model;
      spec.lds = f.lds;
      problem.trackers.push_back(spec);
    }
  }
  return problem;
}

}  // namespace

int RunCalibrateNetwork(const std::vector<std::string>& args, std::ostream& out,
                        std::ostream& err) {
  NetworkFlags f;
  auto flags = std::make_unique<CLI::App>(
      "Network self-calibration: estimates every tracker's errors and the common targets'\n"
      "positions from the targets the trackers sight in common (target_id), with any surveyed\n"
      "points (reference_id). A target marked with --cv-target moves at constant velocity:\n"
      "its position at the mean stamp of its sightings and its velocity are estimated, and\n"
      "targets.csv gains stamp_s, vel_e_mps, vel_n_mps, vel_u_mps (ENU at the target) and\n"
      "their sigmas (empty for the static targets). Untagged sightings (empty target_id, no\n"
      "reference_id) are associated across trackers first; DIR/associations.csv says which\n"
      "target each row became, or that it was left out as clutter.",
      "ldst calibrate --network");
  Configure(*flags);
  flags->add_flag("--network", f.network, "calibrate the network (required for this form)");
  flags->add_option("--observations", f.observations_path, "observations CSV")->required();
  flags->add_option("--references", f.references_path, "reference points CSV (optional)");
  flags->add_option("--model", f.model_name, "attitude-error model: tilt, paper or euler");
  flags->add_option("--out", f.out_dir, "output folder")->required();
  flags->add_option("--cv-target", f.cv_targets,
                    "a target_id that moves at constant velocity (repeatable)");
  flags->add_option("--lds-range-linearity", f.lds.range_linearity,
                    "every tracker's LDS linearity bound, a fraction of the range (data sheet)");
  flags->add_option("--lds-linearity-threshold-m", f.lds.linearity_threshold_m,
                    "range (m) beyond which the linearity bound applies");
  flags->add_option("--lds-range-noise-sigma-m", f.lds.range_noise_sigma_m,
                    "the LDS's white range noise (m), weighting when range_scale is estimated");
  if (std::optional<int> code = Parse(*flags, args, out, err)) return *code;

  Result<NetworkProblem> problem = LoadProblem(f, err);
  if (!problem.ok()) {
    err << "ldst calibrate --network: " << problem.status().message() << "\n";
    return problem.status().code() == StatusCode::kInvalidArgument &&
                   (problem.status().message().rfind("--model", 0) == 0 ||
                    problem.status().message().rfind("--lds", 0) == 0)
               ? kExitUsage
               : kExitFailed;
  }
  const NetworkSolution solution = SolveCalibrateNetwork(*problem, f.out_dir, out);
  out << solution.Report();
  if (!solution.status.ok()) {
    err << "ldst calibrate --network: " << solution.status.ToString() << "\n";
    return kExitFailed;
  }
  if (Status st = WriteOutputs(f, solution, out); !st.ok()) {
    err << "ldst calibrate --network: " << st.message() << "\n";
    return kExitFailed;
  }
  out << "targets written to " << f.out_dir << "/targets.csv, report to " << f.out_dir
      << "/report.txt\n";
  return kExitOk;
}

Result<sim::SimulatedRun> SimulateNetworkScenario(const std::string& name, std::uint64_t seed,
                                                  std::string* description) {
  sim::NetworkFamily family;
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t colon = name.find(':', start);
    parts.push_back(name.substr(start, colon == std::string::npos ? colon : colon - start));
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  auto number = [&](std::size_t i, int* value) {
    try {
      std::size_t used = 0;
      *value = std::stoi(parts[i], &used);
      return used == parts[i].size();
    } catch (...) {
      return false;
    }
  };
  if (name.rfind("network:untagged:", 0) == 0)
    return SimulateUntaggedScenario(name, seed, description);
  if (parts.size() < 3 || parts[0] != "network" || !number(1, &family.trackers) ||
      !number(2, &family.targets) ||
      (parts.size() > 3 && parts[3] != "moving" && !number(3, &family.surveyed)))
    return InvalidArgument(
        "--scenario: expected network:TRACKERS:TARGETS[:SURVEYED][:moving] or "
        "network:untagged:SPACING_M, got " +
        name);
  family.moving_tracker = parts.back() == "moving";
  Result<sim::NetworkScenario> scenario = sim::NetworkFamilyScenario(family, seed);
  if (!scenario.ok()) return InvalidArgument("--scenario: " + scenario.status().message());
  *description = scenario->name;
  return sim::SimulateNetwork(*scenario, seed);
}

}  // namespace ldst::cli
