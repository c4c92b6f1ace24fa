#pragma once
// Calibration health over simulated knock runs (sim/knock_scenario.hpp): calibrate on the
// session, then test every live sighting against that calibration. Shared by the detector's unit
// test (tests/unit/core/calibration_health_test.cpp) and its benchmark
// (tests/bench/health_bench.cpp).

#include <cstddef>
#include <vector>

#include "base/result.hpp"
#include "estimation/calibration_health.hpp"
#include "estimation/estimator_choice.hpp"
#include "estimation/sighting.hpp"
#include "model/positioning.hpp"
#include "sim/knock_scenario.hpp"

namespace ldst::testing {

/// The calibration the service would make from the session: the batch estimator, tilt model
/// and its default parameters (psi_e, psi_n, psi_u, alpha, gamma).
inline Result<Calibration> CalibrateSession(const sim::KnockRun& run) {
  Result<std::vector<ReferenceSighting>> sightings =
      PrepareReferenceSightings(run.calibration, run.references);
  if (!sightings.ok()) return sightings.status();
  EstimatorSpec spec;
  spec.model = AttitudeModel::kTilt;
  spec.params = DefaultParams(spec.model);
  Result<EstimationSummary> summary = RunEstimator(spec, *sightings);
  if (!summary.ok()) return summary.status();
  if (!summary->IsSolutionUsable()) return FailedPrecondition("no usable calibration");
  return summary->ToCalibration("session", run.calibration.front().tracker_id);
}

struct KnockOutcome {
  std::size_t tested = 0;        ///< live sightings tested
  std::size_t false_alarms = 0;  ///< alarms raised by sightings before the knock
  /// Sightings after the knock up to the alarm: 1 = the first knocked sighting raised it;
  /// 0 = no alarm after the knock (or no knocked sightings).
  std::size_t delay = 0;
  /// Sum over the tests of statistic / dof (its mean is 1 when the covariance is right).
  double statistic_per_dof_sum = 0.0;
};

/// Feeds run.live to one CalibrationHealthTest reset to `calibration`; after a false alarm the
/// test is reset again (as a new calibration would), so every false alarm is counted.
inline Result<KnockOutcome> RunKnock(const sim::KnockRun& run, const Calibration& calibration,
                                     const HealthOptions& options) {
  Result<CalibrationHealthTest> test = CalibrationHealthTest::Create(options);
  if (!test.ok()) return test.status();
  Result<std::vector<ReferenceSighting>> sightings =
      PrepareReferenceSightings(run.live, run.references);
  if (!sightings.ok()) return sightings.status();
  const TargetLocator locator(calibration.values);
  test->Reset(calibration.covariance);
  KnockOutcome out;
  for (std::size_t i = 0; i < sightings->size(); ++i) {
    Result<HealthVerdict> verdict = test->Add(ReferenceHealthSighting((*sightings)[i], locator));
    if (!verdict.ok()) return verdict.status();
    if (!verdict->tested)
      return FailedPrecondition("a window's covariance is not positive definite");
    ++out.tested;
    out.statistic_per_dof_sum += verdict->statistic / verdict->dof;
    if (!verdict->alarm) continue;
    if (i < run.knock_index) {
      ++out.false_alarms;
      test->Reset(calibration.covariance);
    } else {
      out.delay = i - run.knock_index + 1;
      break;
    }
  }
  return out;
}

}  // namespace ldst::testing
