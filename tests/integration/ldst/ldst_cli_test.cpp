// Runs the real ldst binary end to end on files it writes itself.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "io/csv.hpp"
#include "io/file_io.hpp"
#include "io/json.hpp"
#include "io/sightings_csv.hpp"
#include "test_paths.hpp"

namespace {

namespace fs = std::filesystem;
namespace test_paths = ldst::test_paths;

struct Outcome {
  int exit_code = -1;
  std::string out, err;
};

class LdstCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ldst_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Outcome Ldst(const std::string& args) {
    const std::string out = (dir_ / "stdout.txt").string(), err = (dir_ / "stderr.txt").string();
    const std::string command =
        std::string(test_paths::kLdst) + " " + args + " > " + out + " 2> " + err;
    const int status = std::system(command.c_str());
    Outcome run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = ldst::io::ReadTextFile(out).value();
    run.err = ldst::io::ReadTextFile(err).value();
    return run;
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // Error (m) of the last target position against truth.csv.
  double LastTargetError(const std::string& positions_csv) {
    ldst::io::ReadReport report;
    const auto positions = ldst::io::ReadPositionsCsv(positions_csv, &report).value();
    const auto truth = ldst::io::CsvReader::ReadFile(Path("sim/truth.csv")).value();
    const ldst::io::CsvRecord* last = nullptr;
    for (const auto& row : truth.rows())
      if (row.GetString("target_id").value() == "T1") last = &row;
    const Eigen::Vector3d true_ecef(last->GetDouble("true_ecef_x_m").value(),
                                    last->GetDouble("true_ecef_y_m").value(),
                                    last->GetDouble("true_ecef_z_m").value());
    return (positions.back().ecef_m - true_ecef).norm();
  }

  fs::path dir_;
};

TEST_F(LdstCli, EverySubcommandHasHelp) {
  for (const std::string command : {"simulate", "calibrate", "position", "reproduce"}) {
    const Outcome run = Ldst(command + " --help");
    EXPECT_EQ(run.exit_code, 0) << command;
    EXPECT_NE(run.out.find("usage: ldst " + command), std::string::npos) << run.out;
    EXPECT_NE(run.out.find("--"), std::string::npos);
  }
  const Outcome top = Ldst("--help");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("reproduce"), std::string::npos);
  EXPECT_EQ(Ldst("").exit_code, 2);
  EXPECT_EQ(Ldst("frobnicate").exit_code, 2);
}

TEST_F(LdstCli, SimulateCalibratePositionEndToEnd) {
  ASSERT_EQ(Ldst("simulate --scenario paper:12 --seed 7 --out " + Path("sim")).exit_code, 0);
  for (const char* f : {"observations.csv", "references.csv", "truth.csv"})
    EXPECT_TRUE(fs::exists(Path("sim/") + f));

  const Outcome cal =
      Ldst("calibrate --observations " + Path("sim/observations.csv") + " --references " +
           Path("sim/references.csv") + " --out " + Path("cal.json"));
  ASSERT_EQ(cal.exit_code, 0) << cal.err;
  const ldst::io::JsonValue json = ldst::io::ReadJsonFile(Path("cal.json")).value();
  EXPECT_EQ(json.GetString("model").value(), "tilt");
  const ldst::io::JsonValue* params = json.Find("parameters");
  // Two reference points determine the beam's heading error (gamma - psi_u) and its elevation
  // error toward the target's bearing (30 deg); truth 0.4 deg and 0.2866 deg.
  const double p = M_PI / 180;
  auto get = [&](const char* name) { return params->GetNumber(name).value(); };
  EXPECT_NEAR(get("gamma_rad") - get("psi_u_rad"), 0.4 * p, 2e-4);
  EXPECT_NEAR(
      get("psi_e_rad") * std::cos(30 * p) - get("psi_n_rad") * std::sin(30 * p) - get("alpha_rad"),
      0.2866 * p, 3e-4);
  // The report names what two reference points cannot determine.
  const std::string report = ldst::io::WriteJson(*json.Find("report"));
  EXPECT_NE(report.find("psi_u_rad"), std::string::npos);
  EXPECT_NE(report.find("gamma_rad"), std::string::npos);
  EXPECT_EQ(json.Find("residuals")->size(), 200u);

  ASSERT_EQ(
      Ldst("position --observations " + Path("sim/observations.csv") + " --out " + Path("raw.csv"))
          .exit_code,
      0);
  const Outcome positioned =
      Ldst("position --observations " + Path("sim/observations.csv") + " --calibration " +
           Path("cal.json") + " --out " + Path("calibrated.csv"));
  ASSERT_EQ(positioned.exit_code, 0) << positioned.err;
  EXPECT_NE(positioned.out.find("1000 position(s)"), std::string::npos) << positioned.out;
  EXPECT_GT(LastTargetError(Path("raw.csv")), 7.0);
  EXPECT_LT(LastTargetError(Path("calibrated.csv")), 2.0);
  ldst::io::ReadReport r;
  const auto rows = ldst::io::ReadPositionsCsv(Path("calibrated.csv"), &r).value();
  EXPECT_EQ(rows.front().calibration_id, json.GetString("calibration_id").value());
  EXPECT_GT(rows.back().sigma_enu_m.norm(), 1.0);  // 0.15 % linearity spec at 1 km
}

TEST_F(LdstCli, ModelsAndParameterSets) {
  ASSERT_EQ(Ldst("simulate --scenario paper:5 --out " + Path("sim")).exit_code, 0);
  const std::string inputs = "--observations " + Path("sim/observations.csv") + " --references " +
                             Path("sim/references.csv");
  const Outcome paper = Ldst("calibrate " + inputs + " --model paper --out " + Path("paper.json"));
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  EXPECT_NE(paper.out.find("paper estimator"), std::string::npos);
  const Outcome euler = Ldst("calibrate " + inputs + " --model euler --out " + Path("euler.json"));
  ASSERT_EQ(euler.exit_code, 0) << euler.err;
  EXPECT_NE(euler.out.find("delta_pitch_rad"), std::string::npos);
  const Outcome widened =
      Ldst("calibrate " + inputs + " --params +range_bias_m,-psi_n_rad --out " + Path("w.json"));
  ASSERT_EQ(widened.exit_code, 0) << widened.err;
  const auto json = ldst::io::ReadJsonFile(Path("w.json")).value();
  const std::string estimated = ldst::io::WriteJson(*json.Find("estimated"), 0);
  EXPECT_NE(estimated.find("range_bias_m"), std::string::npos);
  EXPECT_EQ(estimated.find("psi_n_rad"), std::string::npos);
  const Outcome bad = Ldst("calibrate " + inputs + " --params +nonsense");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("nonsense"), std::string::npos);
}

TEST_F(LdstCli, MalformedRowsAreReportedAndSkipped) {
  ASSERT_EQ(Ldst("simulate --scenario paper:12 --out " + Path("sim")).exit_code, 0);
  std::string text = ldst::io::ReadTextFile(Path("sim/observations.csv")).value();
  // Corrupt the range of the third data row (line 4).
  std::istringstream lines(text);
  std::ostringstream corrupted;
  std::string line, header;
  int n = 0;
  while (std::getline(lines, line)) {
    ++n;
    if (n == 1) header = line;
    if (n == 4) {
      std::vector<std::string> fields;
      std::stringstream ss(line);
      std::string f;
      while (std::getline(ss, f, ',')) fields.push_back(f);
      std::stringstream hs(header);
      int column = 0;
      while (std::getline(hs, f, ',')) {
        if (f == "range_m") fields[static_cast<std::size_t>(column)] = "abc";
        ++column;
      }
      line.clear();
      for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + fields[i];
    }
    corrupted << line << "\n";
  }
  ASSERT_TRUE(ldst::io::WriteTextFileAtomic(Path("bad.csv"), corrupted.str()).ok());
  const Outcome run =
      Ldst("position --observations " + Path("bad.csv") + " --out " + Path("p.csv"));
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.err.find("skipped 1 malformed row"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("line 4"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("range_m"), std::string::npos) << run.err;
}

TEST_F(LdstCli, BadUsageAndUnobservableInputAreClearErrors) {
  const Outcome unknown = Ldst("simulate --bogus 1");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("--bogus"), std::string::npos);
  const Outcome missing = Ldst("calibrate --references x.csv");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--observations"), std::string::npos);
  EXPECT_EQ(Ldst("simulate --scenario paper:14 --out " + Path("x")).exit_code, 2);
  EXPECT_EQ(Ldst("simulate --seed abc").exit_code, 2);

  // One reference point, sighted once: the paper's three unknowns cannot be solved.
  ASSERT_TRUE(
      ldst::io::WriteTextFileAtomic(
          Path("scenario.json"),
          R"({"duration_s": 1, "target_rate_hz": 0, "references": [{"reference_id": "R1", "range_m": 250, "azimuth_deg": 40}],
          "errors": {"alpha_rad": 0.003}})")
          .ok());
  ASSERT_EQ(
      Ldst("simulate --scenario " + Path("scenario.json") + " --out " + Path("one")).exit_code, 0);
  const Outcome cal =
      Ldst("calibrate --observations " + Path("one/observations.csv") + " --references " +
           Path("one/references.csv") + " --model paper --out " + Path("c.json"));
  EXPECT_EQ(cal.exit_code, 1);
  EXPECT_NE(cal.err.find("FAILED_PRECONDITION"), std::string::npos) << cal.err;
  EXPECT_FALSE(fs::exists(Path("c.json")));
  // A scenario file with an unknown member names it.
  ASSERT_TRUE(ldst::io::WriteTextFileAtomic(Path("typo.json"), R"({"duraton_s": 1})").ok());
  const Outcome typo = Ldst("simulate --scenario " + Path("typo.json") + " --out " + Path("t"));
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("duraton_s"), std::string::npos);
}

TEST_F(LdstCli, ReproduceWritesFiguresAndPassesItsChecks) {
  const Outcome run = Ldst("reproduce --runs 5 --consistency-runs 300 --out " + Path("rep"));
  EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
  const auto summary = ldst::io::ReadJsonFile(Path("rep/summary.json")).value();
  EXPECT_TRUE(summary.GetBool("all_checks_pass").value());
  for (const char* f :
       {"figure3_error_vs_range.svg", "figure4_estimates_constant.svg",
        "figure5_estimates_varying.svg", "figure6_calibrated_error.svg", "summary.md"}) {
    EXPECT_TRUE(fs::exists(Path("rep/") + f)) << f;
  }
  const double c4 = summary.Find("conditions")
                        ->Find("4")
                        ->GetNumber("uncalibrated_error_at_1km_m_median")
                        .value();
  EXPECT_GT(c4, 8.0);
  EXPECT_LT(c4, 10.0);
}

}  // namespace

namespace network_cli {

// Mean error (m) of tracker `tracker`'s target positions against truth.csv (rows in the same
// order: the target sightings of the observations file).
double MeanError(const std::string& positions_csv, const std::string& truth_csv,
                 const std::string& tracker) {
  ldst::io::ReadReport report;
  const auto positions = ldst::io::ReadPositionsCsv(positions_csv, &report).value();
  const auto truth = ldst::io::CsvReader::ReadFile(truth_csv).value();
  std::vector<Eigen::Vector3d> true_ecef;
  std::vector<std::string> trackers;
  for (const auto& row : truth.rows()) {
    if (row.GetString("target_id").value().empty()) continue;
    true_ecef.emplace_back(row.GetDouble("true_ecef_x_m").value(),
                           row.GetDouble("true_ecef_y_m").value(),
                           row.GetDouble("true_ecef_z_m").value());
    trackers.push_back(row.GetString("tracker_id").value());
  }
  EXPECT_EQ(positions.size(), true_ecef.size());
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < positions.size() && i < true_ecef.size(); ++i) {
    if (trackers[i] != tracker) continue;
    sum += (positions[i].ecef_m - true_ecef[i]).norm();
    ++n;
  }
  return n > 0 ? sum / n : 1e9;
}

}  // namespace network_cli

TEST_F(LdstCli, NetworkCalibrationWritesEveryTrackerTheTargetsAndTheReport) {
  ASSERT_EQ(Ldst("simulate --scenario network:3:20 --seed 5 --out " + Path("net")).exit_code, 0);
  const Outcome cal = Ldst("calibrate --network --observations " + Path("net/observations.csv") +
                           " --model paper --out " + Path("netcal"));
  ASSERT_EQ(cal.exit_code, 0) << cal.out << cal.err;
  for (const char* tracker : {"trk-a", "trk-b", "trk-c"})
    EXPECT_TRUE(fs::exists(Path(std::string("netcal/calibrations/") + tracker + ".json")));
  const std::string targets = ldst::io::ReadTextFile(Path("netcal/targets.csv")).value();
  EXPECT_EQ(targets.substr(0, targets.find('\n')),
            "target_id,lat_deg,lon_deg,height_m,ecef_x_m,ecef_y_m,ecef_z_m,sigma_e_m,sigma_n_m,"
            "sigma_u_m");
  const auto table = ldst::io::CsvReader::ReadFile(Path("netcal/targets.csv")).value();
  EXPECT_EQ(table.rows().size(), 20u);
  const std::string report = ldst::io::ReadTextFile(Path("netcal/report.txt")).value();
  // psi_e, psi_u, alpha and the range scale (which carries the LDS linearity) per tracker.
  EXPECT_NE(report.find("observability: rank 12 of 12"), std::string::npos) << report;
  EXPECT_EQ(report.find("warning:"), std::string::npos) << report;
  EXPECT_NE(report.find("targets that constrain nothing"), std::string::npos);

  // Each calibration is read by `ldst position` and shrinks its tracker's error.
  ASSERT_EQ(
      Ldst("position --observations " + Path("net/observations.csv") + " --out " + Path("raw.csv"))
          .exit_code,
      0);
  ASSERT_EQ(Ldst("position --observations " + Path("net/observations.csv") + " --calibration " +
                 Path("netcal/calibrations/trk-a.json") + " --out " + Path("cal.csv"))
                .exit_code,
            0);
  const double before = network_cli::MeanError(Path("raw.csv"), Path("net/truth.csv"), "trk-a");
  const double after = network_cli::MeanError(Path("cal.csv"), Path("net/truth.csv"), "trk-a");
  EXPECT_GT(before, 3.0);
  EXPECT_LT(after, 0.5 * before) << before << " -> " << after;

  // Two static trackers: the report names the gauge; a bad model is a usage error.
  ASSERT_EQ(Ldst("simulate --scenario network:2:10 --seed 6 --out " + Path("net2")).exit_code, 0);
  const Outcome two = Ldst("calibrate --network --observations " + Path("net2/observations.csv") +
                           " --model paper --out " + Path("netcal2"));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_NE(ldst::io::ReadTextFile(Path("netcal2/report.txt"))
                .value()
                .find("common rotation about the baseline trk-a\u2013trk-b"),
            std::string::npos);
  EXPECT_EQ(Ldst("calibrate --network --observations " + Path("net2/observations.csv") +
                 " --model nope --out " + Path("x"))
                .exit_code,
            2);
  EXPECT_EQ(Ldst("simulate --scenario network:x:10 --out " + Path("y")).exit_code, 2);
  // One common target for two trackers cannot determine their range scales: the report says so
  // (a held direction with range_scale terms), and the scales stay at their prior.
  ASSERT_EQ(Ldst("simulate --scenario network:2:1 --seed 3 --out " + Path("net1")).exit_code, 0);
  ASSERT_EQ(Ldst("calibrate --network --observations " + Path("net1/observations.csv") +
                 " --model paper --out " + Path("netcal1"))
                .exit_code,
            0);
  const std::string one = ldst::io::ReadTextFile(Path("netcal1/report.txt")).value();
  bool scale_held = false;
  for (std::size_t at = one.find("undetermined, held at prior:"); at != std::string::npos;
       at = one.find("undetermined, held at prior:", at + 1))
    scale_held |= one.substr(at, one.find('\n', at) - at).find("range_scale") != std::string::npos;
  EXPECT_TRUE(scale_held) << one;
  // The LDS setting is checked: a linearity bound of 200 % is a usage error naming it.
  const Outcome bad_lds =
      Ldst("calibrate --network --observations " + Path("net2/observations.csv") +
           " --lds-range-linearity 2 --out " + Path("x"));
  EXPECT_EQ(bad_lds.exit_code, 2);
  EXPECT_NE(bad_lds.err.find("range_linearity"), std::string::npos) << bad_lds.err;
}

TEST_F(LdstCli, NetworkCalibrationEstimatesAConstantVelocityTarget) {
  ASSERT_EQ(Ldst("simulate --scenario network:3:10 --seed 8 --out " + Path("cv")).exit_code, 0);
  // T01 does not move in this scenario: marked, its velocity comes out zero within 4 sigma.
  const Outcome cal = Ldst("calibrate --network --observations " + Path("cv/observations.csv") +
                           " --model paper --cv-target T01 --out " + Path("cvcal"));
  ASSERT_EQ(cal.exit_code, 0) << cal.out << cal.err;
  const auto table = ldst::io::CsvReader::ReadFile(Path("cvcal/targets.csv")).value();
  ASSERT_EQ(table.rows().size(), 10u);
  int tracks = 0;
  for (const ldst::io::CsvRecord& row : table.rows()) {
    const auto speed = row.GetOptionalDouble("vel_e_mps");
    ASSERT_TRUE(speed.ok()) << speed.status().ToString();
    if (row.GetString("target_id").value() != "T01") {
      EXPECT_FALSE(speed->has_value());
      continue;
    }
    ++tracks;
    ASSERT_TRUE(speed->has_value());
    const double sigma = row.GetDouble("sigma_vel_e_mps").value();
    EXPECT_GT(sigma, 0.0);
    EXPECT_LT(std::abs(**speed), 4.0 * sigma);
    EXPECT_LT(sigma, 0.5);
    EXPECT_GT(row.GetDouble("stamp_s").value(), 0.0);
  }
  EXPECT_EQ(tracks, 1);
  EXPECT_NE(ldst::io::ReadTextFile(Path("cvcal/report.txt")).value().find("constant velocity"),
            std::string::npos);
  // An id no sighting has is named.
  const Outcome typo = Ldst("calibrate --network --observations " + Path("cv/observations.csv") +
                            " --cv-target T99 --out " + Path("cvbad"));
  EXPECT_NE(typo.exit_code, 0);
  EXPECT_NE(typo.err.find("T99"), std::string::npos) << typo.err;
}

// Targets of opportunity (issue 24): an untagged session calibrates through `ldst calibrate
// --network`; associations.csv, checked row by row against truth.csv, is right.
TEST_F(LdstCli, NetworkCalibrationAssociatesUntaggedSightings) {
  const Outcome sim = Ldst("simulate --scenario network:untagged:20 --seed 3 --out " + Path("u"));
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const auto observations = ldst::io::CsvReader::ReadFile(Path("u/observations.csv")).value();
  for (const auto& row : observations.rows())
    ASSERT_TRUE(row.GetString("target_id").value().empty());  // nothing tagged
  const Outcome cal = Ldst("calibrate --network --observations " + Path("u/observations.csv") +
                           " --references " + Path("u/references.csv") + " --out " + Path("ucal"));
  ASSERT_EQ(cal.exit_code, 0) << cal.out << cal.err;
  EXPECT_NE(cal.out.find("round 1: association: "), std::string::npos) << cal.out;
  EXPECT_NE(cal.out.find("rejected as clutter"), std::string::npos);
  for (const char* tracker : {"trk-a", "trk-b", "trk-c"})
    EXPECT_TRUE(fs::exists(Path(std::string("ucal/calibrations/") + tracker + ".json")));
  const auto associations = ldst::io::CsvReader::ReadFile(Path("ucal/associations.csv")).value();
  const auto truth = ldst::io::CsvReader::ReadFile(Path("u/truth.csv")).value();
  ASSERT_EQ(associations.rows().size(), truth.rows().size());
  std::map<std::string, std::map<std::string, int>> truths_of;
  int clutter = 0, clutter_left_out = 0, associated = 0;
  for (std::size_t i = 0; i < truth.rows().size(); ++i) {
    const std::string true_id = truth.rows()[i].GetString("target_id").value();
    const std::string status = associations.rows()[i].GetString("status").value();
    if (true_id.empty()) {
      EXPECT_EQ(status, "tagged");  // a reference sighting
      continue;
    }
    const bool is_clutter = true_id.rfind("clutter-", 0) == 0;
    clutter += is_clutter ? 1 : 0;
    if (status == "clutter") clutter_left_out += is_clutter ? 1 : 0;
    if (status != "associated") continue;
    ++associated;
    ++truths_of[associations.rows()[i].GetString("target_id").value()][true_id];
  }
  int correct = 0;
  for (const auto& [target, truths] : truths_of) {
    int most = 0;
    for (const auto& [true_id, count] : truths) most = std::max(most, count);
    correct += most;
  }
  EXPECT_EQ(truths_of.size(), 18u);  // 16 static targets and 2 moving ones
  EXPECT_GE(correct, 0.99 * associated) << correct << " of " << associated;
  EXPECT_GT(clutter, 0);
  EXPECT_GE(clutter_left_out, 0.9 * clutter) << clutter_left_out << " of " << clutter;
  const std::string targets = ldst::io::ReadTextFile(Path("ucal/targets.csv")).value();
  EXPECT_NE(targets.find("vel_e_mps"), std::string::npos);  // the movers as tracks

  EXPECT_EQ(Ldst("simulate --scenario network:untagged:x --out " + Path("v")).exit_code, 2);
}
