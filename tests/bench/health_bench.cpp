// health_bench (issue 24): calibration health over seeded simulated runs (sim/knock_scenario.hpp,
// the detector of estimation/calibration_health.hpp with the service's defaults unless told).
// Each run calibrates on a 2-minute session (batch estimator, tilt model) and then:
//   knock runs:      --before-s of live sightings, then the LDS knocked by --knock-deg in alpha
//                    (beam tipped up) or gamma (swung sideways); the detection delay is the
//                    number of knocked sightings up to the alarm (1 = the first one);
//   undisturbed runs: --minutes of live sightings without a knock; every alarm is a false alarm
//                    (the test is reset after one and goes on).
// Prints the delay's distribution per knock direction, the share flagged within 5 sightings and
// the false-alarm rate per hour of sightings (with its 95 % upper bound when none is seen).
// Run by hand: ./health_bench [--runs 200] [--minutes 30] [--knock-deg 0.25]. Exit 0 when it ran,
// 1 when a run could not be simulated or calibrated; the figures are not judged here (the unit
// test calibration_health_test holds the thresholds).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <fmt/format.h>

#include "base/exit_codes.hpp"
#include "cli/command_line.hpp"
#include "knock_runs.hpp"
#include "sim/knock_scenario.hpp"

namespace {

using namespace ldst;

struct Flags {
  int runs = 200;
  double minutes = 30.0;
  double before_s = 60.0;
  double knock_deg = 0.25;
  int window = HealthOptions{}.window;
  double false_alarm_probability = HealthOptions{}.false_alarm_probability;
  std::uint64_t first_seed = 1;
};

int Run(const Flags& f) {
  HealthOptions options;
  options.window = f.window;
  options.false_alarm_probability = f.false_alarm_probability;
  fmt::print(
      "calibration health: window {} sightings, false-alarm probability {:g} per test, "
      "{} seeded runs from seed {}\n",
      options.window, options.false_alarm_probability, f.runs, f.first_seed);
  fmt::print(
      "settings: sim::DefaultKnockSettings (R1 300 m, R2 280 m, 1 sighting/s, GNSS 0.2 m, "
      "INS heading 0.03 deg, pitch/roll 0.01 deg)\n\n");
  for (const Param angle : {Param::kAlpha, Param::kGamma}) {
    std::vector<std::size_t> delays;
    std::size_t missed = 0, early_alarms = 0;
    for (int r = 0; r < f.runs; ++r) {
      sim::KnockSettings settings = sim::DefaultKnockSettings(angle, f.knock_deg);
      settings.before_s = f.before_s;
      Result<sim::KnockRun> run = sim::SimulateKnock(settings, f.first_seed + r);
      if (!run.ok()) return fmt::print(stderr, "{}\n", run.status().ToString()), 1;
      Result<Calibration> calibration = testing::CalibrateSession(*run);
      if (!calibration.ok()) return fmt::print(stderr, "{}\n", calibration.status().ToString()), 1;
      Result<testing::KnockOutcome> out = testing::RunKnock(*run, *calibration, options);
      if (!out.ok()) return fmt::print(stderr, "{}\n", out.status().ToString()), 1;
      early_alarms += out->false_alarms;
      if (out->delay == 0)
        ++missed;
      else
        delays.push_back(out->delay);
    }
    std::sort(delays.begin(), delays.end());
    const auto within5 = static_cast<std::size_t>(
        std::count_if(delays.begin(), delays.end(), [](std::size_t d) { return d <= 5; }));
    double mean = 0.0;
    for (std::size_t d : delays) mean += static_cast<double>(d);
    if (!delays.empty()) mean /= static_cast<double>(delays.size());
    fmt::print(
        "knock {:.2f} deg in {}: detection delay in sightings: mean {:.2f}, median {}, "
        "max {}; within 5: {}/{} ({:.2f} %); not flagged in {:.0f} s: {}; alarms in the "
        "{:.0f} s before the knock: {}\n",
        f.knock_deg, ParamName(angle), mean, delays.empty() ? 0 : delays[delays.size() / 2],
        delays.empty() ? 0 : delays.back(), within5, f.runs,
        100.0 * static_cast<double>(within5) / f.runs, sim::KnockSettings{}.after_s, missed,
        f.before_s, early_alarms);
  }

  std::size_t false_alarms = 0, tested = 0;
  double statistic_per_dof_sum = 0.0;
  for (int r = 0; r < f.runs; ++r) {
    sim::KnockSettings settings = sim::DefaultKnockSettings(Param::kAlpha, 0.0);
    settings.before_s = f.minutes * 60.0;
    settings.after_s = 0.0;
    Result<sim::KnockRun> run = sim::SimulateKnock(settings, 1'000'000 + f.first_seed + r);
    if (!run.ok()) return fmt::print(stderr, "{}\n", run.status().ToString()), 1;
    Result<Calibration> calibration = testing::CalibrateSession(*run);
    if (!calibration.ok()) return fmt::print(stderr, "{}\n", calibration.status().ToString()), 1;
    Result<testing::KnockOutcome> out = testing::RunKnock(*run, *calibration, options);
    if (!out.ok()) return fmt::print(stderr, "{}\n", out.status().ToString()), 1;
    false_alarms += out->false_alarms;
    tested += out->tested;
    statistic_per_dof_sum += out->statistic_per_dof_sum;
  }
  const double hours = f.runs * f.minutes / 60.0;
  fmt::print(
      "undisturbed: {} runs of {:.0f} min ({:.1f} h, {} tests): {} false alarms, {:.4f} per "
      "hour",
      f.runs, f.minutes, hours, tested, false_alarms, static_cast<double>(false_alarms) / hours);
  if (false_alarms == 0) fmt::print(" (95 % upper bound {:.4f} per hour)", 3.0 / hours);
  fmt::print("; mean statistic / dof {:.3f} (1 when the covariance fits the noise)\n",
             statistic_per_dof_sum / static_cast<double>(std::max<std::size_t>(tested, 1)));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Flags f;
  CLI::App app("health_bench: calibration health detection delay and false-alarm rate");
  ldst::cli::Configure(app);
  app.add_option("--runs", f.runs, "seeded runs per case")->check(CLI::Range(1, 100000));
  app.add_option("--minutes", f.minutes, "undisturbed run length, minutes")
      ->check(CLI::Range(1.0, 1440.0));
  app.add_option("--before-s", f.before_s, "knock runs: live sightings before the knock, s")
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--knock-deg", f.knock_deg, "knock of the LDS beam, degrees")
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--window", f.window, "sliding window, sightings")->check(CLI::Range(1, 64));
  app.add_option("--false-alarm-probability", f.false_alarm_probability, "per test")
      ->check(CLI::Range(1e-15, 0.01));
  app.add_option("--first-seed", f.first_seed, "seed of the first run");
  if (std::optional<int> exit = ldst::cli::ParseMain(app, argc, argv)) return *exit;
  return Run(f);
}
