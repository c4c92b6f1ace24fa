// `ldst network-reproduce` reduced (the library call the command makes): every check passes,
// the figures are written and well-formed SVG, the summary references them; the checks fail
// when they should: a planted 2x and 10 % covariance error each fail the NEES checks (1000
// runs: a consistency check), a planted 3x worse calibration fails the calibration-only ones;
// and the LDS linearity bound is what makes the paper-model covariances consistent (without it
// the target NEES is far outside its band).
#include "network_reproduce.hpp"

#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "io/file_io.hpp"
#include "io/json.hpp"
#include "network_reproduce_runs.hpp"
#include "reproduce_nees.hpp"
#include "xml_check.hpp"

namespace {

namespace fs = std::filesystem;

class NetworkReproduce : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ldst_network_reproduce_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(NetworkReproduce, ReducedRunPassesItsChecksAndWritesWellFormedFigures) {
  std::ostringstream log;
  const auto report = ldst::cli::ReproduceNetwork({dir_.string(), 30, 1000, 1000, {}}, log);
  ASSERT_TRUE(report.ok()) << report.status().message();
  ASSERT_EQ(report->checks.size(), 6u);
  for (const ldst::cli::NetworkCheck& c : report->checks)
    EXPECT_TRUE(c.pass) << c.name << ": " << c.detail;
  EXPECT_TRUE(report->AllPass());

  const std::string md = ldst::io::ReadTextFile((dir_ / "network_summary.md").string()).value();
  EXPECT_EQ(md.find("FAIL"), std::string::npos) << md;
  EXPECT_NE(md.find("the network is worth one surveyed point"), std::string::npos) << md;
  EXPECT_NE(md.find("(cal. "), std::string::npos) << md;  // calibration-only beside the total
  for (const char* svg : {"network_error_per_tracker.svg", "network_error_vs_targets.svg",
                          "network_gauge.svg", "network_nees.svg"}) {
    EXPECT_NE(md.find(std::string("](") + svg + ")"), std::string::npos) << svg;
    const auto text = ldst::io::ReadTextFile((dir_ / svg).string());
    ASSERT_TRUE(text.ok()) << svg;
    const auto doc = ldst::plot::testing::ParseXml(*text);
    ASSERT_TRUE(doc.ok()) << svg << ": " << doc.error;
    EXPECT_EQ(doc.elements.front().name, "svg") << svg;
    // Every figure draws its network (or running-mean) line in #1f77b4.
    int lines = 0;
    for (const auto& e : doc.elements) {
      const auto stroke = e.attributes.find("stroke");
      lines += e.name == "path" && stroke != e.attributes.end() && stroke->second == "#1f77b4";
    }
    EXPECT_GE(lines, 1) << svg << " draws no network line";
  }
  const auto json = ldst::io::ReadJsonFile((dir_ / "network_summary.json").string()).value();
  EXPECT_TRUE(json.GetBool("all_checks_pass").value());
}

// The checks by name prefix: "calibration" (the two calibration-only ones), "nees" (the two
// NEES ones); returns how many of them failed.
int Failed(const ldst::cli::NetworkReproduceReport& report, const std::string& kind) {
  int failed = 0;
  for (const ldst::cli::NetworkCheck& c : report.checks) {
    const bool is_kind = kind == "nees" ? c.name.rfind("NEES", 0) == 0
                                        : c.name.find("calibration-only") != std::string::npos;
    failed += is_kind && !c.pass;
  }
  return failed;
}

ldst::cli::NetworkReproduceReport Planted(const std::string& dir, int runs, int nees_runs,
                                          double covariance_factor, double calibration_factor) {
  ldst::cli::NetworkReproduceOptions options{dir, runs, 1000, nees_runs, {}};
  options.plant.covariance_factor = covariance_factor;
  options.plant.calibration_factor = calibration_factor;
  std::ostringstream log;
  auto report = ldst::cli::ReproduceNetwork(options, log);
  EXPECT_TRUE(report.ok()) << report.status().message();
  return report.ok() ? *report : ldst::cli::NetworkReproduceReport{};
}

TEST_F(NetworkReproduce, APlantedCovarianceErrorFailsTheNeesChecks) {
  // 2x, +10 % and -10 %: 1000 runs of the NEES resolve a 10 % covariance error.
  for (double factor : {2.0, 1.1, 0.9}) {
    const auto report = Planted(dir_.string(), 1, 1000, factor, 1.0);
    EXPECT_FALSE(report.AllPass()) << factor;
    EXPECT_EQ(Failed(report, "nees"), 2) << "covariance x " << factor;
  }
}

TEST_F(NetworkReproduce, APlantedThreeTimesWorseCalibrationFailsTheCalibrationChecks) {
  const auto report = Planted(dir_.string(), 30, 1, 1.0, 3.0);
  EXPECT_FALSE(report.AllPass());
  EXPECT_EQ(Failed(report, "calibration"), 2);
  const std::string md = ldst::io::ReadTextFile((dir_ / "network_summary.md").string()).value();
  EXPECT_NE(md.find("Planted faults"), std::string::npos);
}

TEST_F(NetworkReproduce, RejectsZeroRuns) {
  std::ostringstream log;
  const auto report = ldst::cli::ReproduceNetwork({dir_.string(), 0, 1000, 1000, {}}, log);
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.status().message().find("runs"), std::string::npos);
}

// The same runs (paper model: no range scale to carry the linearity) with and without the
// linearity bound in the tracker specs: without it the shared range bias is whitened as white
// noise and the target NEES is far too large.
TEST_F(NetworkReproduce, LinearityBoundMakesTargetNeesConsistent) {
  double with_bound = 0.0, without_bound = 0.0;
  const int runs = 20;
  for (int k = 0; k < runs; ++k) {
    auto r = ldst::cli::SolveNetworkFamily({3, 20, 0, false, 5}, 3000 + k, false);
    ASSERT_TRUE(r.ok()) << r.status().message();
    ldst::NetworkProblem problem;
    for (const auto& t : r->scenario.trackers)
      problem.trackers.push_back({t.tracker_id,
                                  ldst::AttitudeModel::kPaper,
                                  ldst::DefaultParams(ldst::AttitudeModel::kPaper),
                                  ldst::ParamVector::Zero(),
                                  ldst::DefaultPriorSigma(),
                                  {}});
    problem.sightings = r->run.observations;
    ldst::cli::NetworkRun plain = *r;
    plain.solution = ldst::EstimateNetwork(problem);
    ASSERT_TRUE(plain.solution.IsSolutionUsable());
    for (std::size_t j = 0; j < r->solution.targets.size(); ++j) {
      with_bound += ldst::cli::TargetNees(*r, j);
      without_bound += ldst::cli::TargetNees(plain, j);
    }
  }
  const double n = runs * 20.0;
  EXPECT_GT(without_bound / n, 4.5);  // 5.2 at these seeds
  EXPECT_GT(with_bound / n, 2.4);
  EXPECT_LT(with_bound / n, 3.6);
}

}  // namespace
