// Calibration health (estimation/calibration_health.hpp): the chi-square tail it thresholds with,
// the window statistic's distribution when the calibration is right (synthetic residuals drawn
// from the covariance the test assumes), and the simulated knocked mount (sim/knock_scenario.hpp)
// flagged within five sightings with no alarm before the knock.
#include "estimation/calibration_health.hpp"

#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "estimation/chi_square.hpp"
#include "knock_runs.hpp"
#include "sim/knock_scenario.hpp"

namespace ldst {
namespace {

TEST(ChiSquare, MatchesTabulatedQuantiles) {
  // Abramowitz & Stegun table 26.8 / NIST: upper quantiles chi2_p(dof).
  EXPECT_NEAR(ChiSquareUpperQuantile(0.05, 1), 3.841459, 1e-5);
  EXPECT_NEAR(ChiSquareUpperQuantile(0.001, 3), 16.26624, 1e-4);
  EXPECT_NEAR(ChiSquareUpperQuantile(0.001, 10), 29.58830, 1e-4);
  EXPECT_NEAR(ChiSquareUpperQuantile(0.01, 30), 50.89218, 1e-4);
  EXPECT_NEAR(ChiSquareUpperQuantile(0.5, 2), 2.0 * std::log(2.0), 1e-9);
  // dof 2: Q = exp(-x / 2) exactly, far into the tail.
  EXPECT_NEAR(ChiSquareSurvival(40.0, 2) / std::exp(-20.0), 1.0, 1e-10);
  EXPECT_NEAR(ChiSquareUpperQuantile(1e-7, 2), -2.0 * std::log(1e-7), 1e-6);
  EXPECT_EQ(ChiSquareSurvival(0.0, 5), 1.0);
}

TEST(CalibrationHealth, OptionsOutOfRangeAreRefusedNamingTheMember) {
  HealthOptions bad;
  bad.window = 0;
  EXPECT_NE(CalibrationHealthTest::Create(bad).status().message().find("window"),
            std::string::npos);
  bad = HealthOptions{};
  bad.false_alarm_probability = 0.5;
  EXPECT_NE(CalibrationHealthTest::Create(bad).status().message().find("false_alarm_probability"),
            std::string::npos);
  CalibrationHealthTest test = CalibrationHealthTest::Create(HealthOptions{}).value();
  HealthSighting nan;
  nan.residual_enu_m.x() = std::nan("");
  EXPECT_EQ(test.Add(nan).status().code(), StatusCode::kInvalidArgument);
}

// Residuals drawn from exactly the model the test assumes: a shared calibration error (large
// against the sensor noise, so ignoring the cross terms would be visible), a shared survey error
// per point, and independent sensor noise. The statistic of a full window must average its dof
// and exceed the 1 % threshold about 1 % of the time.
TEST(CalibrationHealth, StatisticIsChiSquareWhenTheCalibrationIsRight) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  auto draw = [&](const auto& covariance) {
    using M = std::decay_t<decltype(covariance)>;
    Eigen::Matrix<double, M::RowsAtCompileTime, 1> z;
    for (int i = 0; i < z.size(); ++i) z(i) = normal(rng);
    return Eigen::Matrix<double, M::RowsAtCompileTime, 1>(covariance.llt().matrixL() * z);
  };
  ParamMatrix p = ParamMatrix::Zero();
  p(Index(Param::kPsiU), Index(Param::kPsiU)) = 1e-6;  // 1 mrad: 0.3 m at 300 m
  p(Index(Param::kAlpha), Index(Param::kAlpha)) = 1e-6;
  p(Index(Param::kPsiU), Index(Param::kAlpha)) = p(Index(Param::kAlpha), Index(Param::kPsiU)) =
      0.5e-6;
  Eigen::Matrix<double, 2, 2> p2;
  p2 << 1e-6, 0.5e-6, 0.5e-6, 1e-6;
  const Eigen::Matrix3d noise = Eigen::Vector3d(0.04, 0.05, 0.02).asDiagonal();
  const Eigen::Matrix3d survey = Eigen::Matrix3d::Identity() * 0.01;

  HealthOptions options;
  options.false_alarm_probability = 0.01;
  CalibrationHealthTest test = CalibrationHealthTest::Create(options).value();
  constexpr int kRuns = 4000;
  double sum = 0.0;
  int over = 0, full = 0;
  for (int run = 0; run < kRuns; ++run) {
    test.Reset(p);
    const Eigen::Vector2d calibration_error = draw(p2);
    const Eigen::Vector3d survey_error[2] = {draw(survey), draw(survey)};
    for (int k = 0; k < options.window; ++k) {
      HealthSighting s;
      s.point_id = k % 2 == 0 ? "reference:R1" : "reference:R2";
      const double range_m = k % 2 == 0 ? 300.0 : 280.0;
      s.d_params.col(Index(Param::kPsiU)) = Eigen::Vector3d(range_m, 0.0, 0.0);
      s.d_params.col(Index(Param::kAlpha)) = Eigen::Vector3d(0.0, 0.2 * range_m, range_m);
      s.noise_covariance_m2 = noise;
      s.point_covariance_m2 = survey;
      s.residual_enu_m = s.d_params.col(Index(Param::kPsiU)) * calibration_error(0) +
                         s.d_params.col(Index(Param::kAlpha)) * calibration_error(1) +
                         survey_error[k % 2] + draw(noise);
      const HealthVerdict v = test.Add(s).value();
      ASSERT_TRUE(v.tested);
      if (v.sightings == options.window) {
        ++full;
        sum += v.statistic;
        over += v.statistic > v.threshold;
      }
    }
  }
  ASSERT_EQ(full, kRuns);
  // Mean of chi2(15) over 4000 draws: sd of the mean sqrt(30 / 4000) = 0.087.
  EXPECT_NEAR(sum / full, 15.0, 0.35);
  // 1 % of 4000 = 40 (sd 6.3); the flag latches but each run resets it.
  EXPECT_GE(over, 20);
  EXPECT_LE(over, 62);
}

TEST(CalibrationHealth, FlagLatchesUntilANewCalibration) {
  CalibrationHealthTest test = CalibrationHealthTest::Create(HealthOptions{}).value();
  test.Reset(ParamMatrix::Zero());
  HealthSighting s;
  s.point_id = "reference:R1";
  s.noise_covariance_m2 = Eigen::Matrix3d::Identity() * 0.01;
  s.residual_enu_m = Eigen::Vector3d(5.0, 0.0, 0.0);  // 50 sigma
  HealthVerdict v = test.Add(s).value();
  EXPECT_TRUE(v.alarm);
  EXPECT_TRUE(test.flagged());
  s.residual_enu_m.setZero();
  for (int i = 0; i < 10; ++i) v = test.Add(s).value();
  EXPECT_FALSE(v.alarm);  // raised once
  EXPECT_TRUE(v.flagged);
  EXPECT_LT(v.statistic, v.threshold);
  test.Reset(ParamMatrix::Zero());
  EXPECT_FALSE(test.flagged());
  EXPECT_FALSE(test.Add(s).value().flagged);
}

// The settings of the issue: a 0.25 deg knock of the LDS beam, up (alpha) or sideways (gamma),
// flagged within 5 sightings; no alarm in the 10 minutes before it. Seeds chosen once, not
// searched: tests/bench/health_bench.cpp measures the rates over many.
TEST(CalibrationHealth, KnockedMountIsFlaggedWithinFiveSightings) {
  for (const Param angle : {Param::kAlpha, Param::kGamma}) {
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
      sim::KnockSettings settings = sim::DefaultKnockSettings(angle, 0.25);
      settings.before_s = 600.0;
      const sim::KnockRun run = sim::SimulateKnock(settings, seed).value();
      const Calibration calibration = testing::CalibrateSession(run).value();
      const testing::KnockOutcome out =
          testing::RunKnock(run, calibration, HealthOptions{}).value();
      SCOPED_TRACE(std::string(ParamName(angle)) + " seed " + std::to_string(seed));
      EXPECT_EQ(out.false_alarms, 0u);
      EXPECT_GE(out.delay, 1u);
      EXPECT_LE(out.delay, 5u);
    }
  }
}

// The other side: the same run without a knock raises nothing (20 minutes at 1 sighting/s).
TEST(CalibrationHealth, UndisturbedRunRaisesNothing) {
  sim::KnockSettings settings = sim::DefaultKnockSettings(Param::kAlpha, 0.0);
  settings.before_s = 1200.0;
  settings.after_s = 0.0;
  const sim::KnockRun run = sim::SimulateKnock(settings, 11).value();
  const Calibration calibration = testing::CalibrateSession(run).value();
  const testing::KnockOutcome out = testing::RunKnock(run, calibration, HealthOptions{}).value();
  EXPECT_EQ(out.tested, run.live.size());
  EXPECT_EQ(out.false_alarms, 0u);
}

}  // namespace
}  // namespace ldst
