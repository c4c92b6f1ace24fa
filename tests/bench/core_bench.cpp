// Benchmarks of the core libraries: target positioning throughput and calibration cost.
//
// Targets (the performance issue): LocateTarget >= 2 million positions/s on one core (no
// covariance), EstimateBatch <= 2 ms at 1000 reference sightings, EstimateNetwork <= 20 ms for
// 3 trackers x 40 targets x 20 sightings each (issue 13; BM_NetworkCalibration/40; with 10
// constant-velocity targets BM_NetworkCalibrationConstantVelocity/40).
//
// All inputs come from the simulator (the paper's condition 12: constant attitude and
// installation errors, GNSS and LDS noise) and are prepared once, outside the timed loops.
// Breakdown benchmarks (BM_ValidateObservation, BM_OffsetEnu*, BM_EcefAndRotation,
// BM_GeodeticFromEcef) time the stages LocateTarget is made of, to show where its time goes.
//
//   core_bench                                   everything (Release build, idle machine)
//   core_bench --benchmark_filter=LocateTarget   one family

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "estimation/batch_estimator.hpp"
#include "estimation/network_estimator.hpp"
#include "estimation/paper_estimator.hpp"
#include "estimation/recursive_estimator.hpp"
#include "estimation/sighting.hpp"
#include "geodesy/geodesy.hpp"
#include "model/positioning.hpp"
#include "sim/network_scenario.hpp"
#include "sim/scenario.hpp"
#include "sim/simulator.hpp"

namespace ldst {
namespace {

constexpr std::uint64_t kSeed = 20150101;
constexpr int kCondition = 12;

// Setup failures end the run: timing a pipeline that does not work would report nonsense.
[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "core_bench setup failed: %s\n", what.c_str());
  std::abort();
}

template <typename T>
T Take(Result<T> result, const char* what) {
  if (!result.ok()) Fail(std::string(what) + ": " + result.status().ToString());
  return std::move(result).value();
}

sim::Scenario PaperCondition() { return Take(sim::PaperScenario(kCondition), "PaperScenario"); }

// ---------------------------------------------------------------------------------------------
// Positioning inputs: the target sightings of one paper run, and a calibration of that run.

struct PositioningData {
  std::vector<Observation> targets;       ///< target sightings, 1 m .. 1 km
  std::vector<Eigen::Vector3d> fix_ecef;  ///< LocateTarget's ECEF of each, for the breakdown
  ParamVector corrections = ParamVector::Zero();
  ParamMatrix covariance = ParamMatrix::Zero();
};

const PositioningData& Positioning() {
  static const PositioningData data = [] {
    PositioningData d;
    const sim::SimulatedRun run = Take(sim::Simulate(PaperCondition(), kSeed), "Simulate");
    for (const Observation& o : run.observations)
      if (o.target_id) d.targets.push_back(o);
    if (d.targets.empty()) Fail("the scenario has no target sightings");
    const std::vector<ReferenceSighting> references = Take(
        PrepareReferenceSightings(run.observations, run.references), "PrepareReferenceSightings");
    const EstimationSummary summary = EstimateBatch(references, BatchOptions{});
    if (!summary.status.ok()) Fail("EstimateBatch: " + summary.status.ToString());
    d.corrections = summary.estimate;
    d.covariance = summary.covariance;
    const TargetLocator locator(d.corrections);
    LocateOptions options;
    options.with_covariance = false;
    for (const Observation& o : d.targets)
      d.fix_ecef.push_back(Take(LocateTarget(o, locator, options), "LocateTarget").ecef_m);
    return d;
  }();
  return data;
}

// Cycles through n inputs without a division per step.
struct Cycle {
  std::size_t n = 0;
  std::size_t i = 0;
  std::size_t Next() {
    const std::size_t current = i;
    if (++i == n) i = 0;
    return current;
  }
};

void LocateBenchmark(benchmark::State& state, const LocateOptions& options) {
  const PositioningData& data = Positioning();
  const TargetLocator locator(data.corrections);
  Cycle cycle{data.targets.size()};
  std::size_t failures = 0;
  for (auto _ : state) {
    Result<TargetFix> fix = LocateTarget(data.targets[cycle.Next()], locator, options);
    failures += fix.ok() ? 0 : 1;
    benchmark::DoNotOptimize(fix);
  }
  if (failures > 0) state.SkipWithError("LocateTarget failed on a valid sighting");
  state.SetItemsProcessed(state.iterations());
}

/// Positions per second: validation, geodesy, the corrected offset, the target's geodetic.
void BM_LocateTarget(benchmark::State& state) {
  LocateOptions options;
  options.with_covariance = false;
  LocateBenchmark(state, options);
}
BENCHMARK(BM_LocateTarget);

/// With the sensor-noise covariance only (LocateOptions defaults).
void BM_LocateTargetNoiseCovariance(benchmark::State& state) {
  LocateBenchmark(state, LocateOptions{});
}
BENCHMARK(BM_LocateTargetNoiseCovariance);

/// With the sensor-noise and the calibration covariance (what the tracker service reports).
void BM_LocateTargetWithCovariance(benchmark::State& state) {
  LocateOptions options;
  options.with_covariance = true;
  options.calibration_covariance = &Positioning().covariance;
  LocateBenchmark(state, options);
}
BENCHMARK(BM_LocateTargetWithCovariance);

// --- Breakdown of LocateTarget ---------------------------------------------------------------

void BM_ValidateObservation(benchmark::State& state) {
  const PositioningData& data = Positioning();
  Cycle cycle{data.targets.size()};
  for (auto _ : state) {
    Status status = ValidateObservation(data.targets[cycle.Next()]);
    benchmark::DoNotOptimize(status);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ValidateObservation);

/// The rotation-only part: corrected attitude and range, body -> ENU offset.
void BM_OffsetEnu(benchmark::State& state) {
  const PositioningData& data = Positioning();
  const TargetLocator locator(data.corrections);
  Cycle cycle{data.targets.size()};
  for (auto _ : state) {
    const Observation& o = data.targets[cycle.Next()];
    Eigen::Vector3d offset = locator.OffsetEnu(o.attitude, o.range_m);
    benchmark::DoNotOptimize(offset);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OffsetEnu);

/// The offset with all its Jacobians (what covariance and every estimator pay per sighting).
void BM_OffsetEnuWithJacobians(benchmark::State& state) {
  const PositioningData& data = Positioning();
  const TargetLocator locator(data.corrections);
  Cycle cycle{data.targets.size()};
  OffsetJacobians jac;
  for (auto _ : state) {
    const Observation& o = data.targets[cycle.Next()];
    Eigen::Vector3d offset = locator.OffsetEnu(o.attitude, o.range_m, &jac);
    benchmark::DoNotOptimize(offset);
    benchmark::DoNotOptimize(jac);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OffsetEnuWithJacobians);

/// Observer geodetic -> ECEF and e_R_n (GeographicLib forward plus four sin/cos).
void BM_EcefAndRotation(benchmark::State& state) {
  const PositioningData& data = Positioning();
  Cycle cycle{data.targets.size()};
  Eigen::Vector3d ecef;
  Eigen::Matrix3d e_R_n;
  for (auto _ : state) {
    geo::EcefAndRotation(data.targets[cycle.Next()].observer, &ecef, &e_R_n);
    benchmark::DoNotOptimize(ecef);
    benchmark::DoNotOptimize(e_R_n);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EcefAndRotation);

/// Target ECEF -> geodetic (GeographicLib reverse).
void BM_GeodeticFromEcef(benchmark::State& state) {
  const PositioningData& data = Positioning();
  Cycle cycle{data.fix_ecef.size()};
  for (auto _ : state) {
    geo::Geodetic point = geo::GeodeticFromEcef(data.fix_ecef[cycle.Next()]);
    benchmark::DoNotOptimize(point);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GeodeticFromEcef);

// ---------------------------------------------------------------------------------------------
// Calibration inputs: n reference sightings (two references, one sighting of each per second).

const std::vector<ReferenceSighting>& References(std::size_t n) {
  static std::map<std::size_t, std::vector<ReferenceSighting>> cache;
  if (auto found = cache.find(n); found != cache.end()) return found->second;
  sim::Scenario scenario = PaperCondition();
  if (scenario.references.empty()) Fail("the scenario has no reference points");
  scenario.target_rate_hz = 0.0;
  scenario.reference_rate_hz = 1.0;
  const double per_second =
      static_cast<double>(scenario.references.size()) * scenario.reference_rate_hz;
  scenario.duration_s = std::ceil(static_cast<double>(n) / per_second);
  const sim::SimulatedRun run = Take(sim::Simulate(scenario, kSeed), "Simulate");
  std::vector<ReferenceSighting> sightings = Take(
      PrepareReferenceSightings(run.observations, run.references), "PrepareReferenceSightings");
  if (sightings.size() < n)
    Fail("wanted " + std::to_string(n) + " reference sightings, got " +
         std::to_string(sightings.size()));
  sightings.resize(n);
  return cache.emplace(n, std::move(sightings)).first->second;
}

void BatchBenchmark(benchmark::State& state, const BatchOptions& options) {
  const std::vector<ReferenceSighting>& sightings =
      References(static_cast<std::size_t>(state.range(0)));
  // One untimed run: checks the fit works and gives the counters.
  const EstimationSummary check = EstimateBatch(sightings, options);
  if (!check.status.ok()) {
    state.SkipWithError(("EstimateBatch: " + check.status.ToString()).c_str());
    return;
  }
  for (auto _ : state) {
    EstimationSummary summary = EstimateBatch(sightings, options);
    benchmark::DoNotOptimize(summary);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));  // sightings per second
  state.counters["params"] = static_cast<double>(check.estimated.size());
  state.counters["gn_iters"] = check.iterations;
  state.counters["outliers"] = check.outliers;
}

/// psi_e, psi_u, alpha, gamma: the tilt model without the (weakly observable) psi_n.
void BM_BatchCalibration(benchmark::State& state) {
  BatchOptions options;
  options.model = AttitudeModel::kTilt;
  options.params = {Param::kPsiE, Param::kPsiU, Param::kAlpha, Param::kGamma};
  BatchBenchmark(state, options);
}
BENCHMARK(BM_BatchCalibration)->Arg(10)->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond);

/// DefaultParams(kTilt): psi_e, psi_n, psi_u, alpha, gamma.
void BM_BatchCalibrationTilt5(benchmark::State& state) {
  BatchOptions options;
  options.model = AttitudeModel::kTilt;
  BatchBenchmark(state, options);
}
BENCHMARK(BM_BatchCalibrationTilt5)->Arg(10)->Arg(1000)->Arg(100000)->Unit(benchmark::kMillisecond);

void BM_PaperEstimator(benchmark::State& state) {
  const std::vector<ReferenceSighting>& sightings =
      References(static_cast<std::size_t>(state.range(0)));
  const EstimationSummary check = EstimatePaper(sightings);
  if (!check.status.ok()) {
    state.SkipWithError(("EstimatePaper: " + check.status.ToString()).c_str());
    return;
  }
  for (auto _ : state) {
    EstimationSummary summary = EstimatePaper(sightings);
    benchmark::DoNotOptimize(summary);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_PaperEstimator)->Arg(10)->Arg(1000)->Unit(benchmark::kMillisecond);

/// One iterated-EKF update per reference sighting; the stream is replayed with advancing stamps
/// so every update predicts over a real interval.
void BM_KalmanUpdate(benchmark::State& state) {
  std::vector<ReferenceSighting> sightings = References(1000);
  const double span_s = sightings.back().observation.stamp_s + 1.0;
  RecursiveOptions options;
  options.model = AttitudeModel::kTilt;  // DefaultParams: psi_e, psi_n, psi_u, alpha, gamma
  const double psd = 1e-8;               // rad^2/s: ~0.006 deg drift per 100 s
  for (Param p : {Param::kPsiE, Param::kPsiN, Param::kPsiU})
    options.random_walk_psd(Index(p)) = psd;
  RecursiveEstimator filter =
      Take(RecursiveEstimator::Create(options), "RecursiveEstimator::Create");
  Cycle cycle{sightings.size()};
  std::size_t failures = 0;
  for (auto _ : state) {
    ReferenceSighting& s = sightings[cycle.Next()];
    Result<RecursiveEstimator::UpdateOutcome> outcome = filter.Update(s);
    failures += outcome.ok() ? 0 : 1;
    benchmark::DoNotOptimize(outcome);
    s.observation.stamp_s += span_s;
  }
  if (failures > 0) state.SkipWithError("RecursiveEstimator::Update failed on a valid sighting");
  state.SetItemsProcessed(state.iterations());
  state.counters["params"] = static_cast<double>(DefaultParams(options.model).size());
  state.counters["rejected"] = filter.rejected();
}
BENCHMARK(BM_KalmanUpdate);

// The network solver: 3 trackers (paper model), `targets` unsurveyed common targets, every
// tracker sighting every target 20 times (2400 sightings at 40 targets); every `cv_every`-th
// target (0: none) drives at 5 m/s (a different heading each) and is marked constant-velocity.
void TimeNetwork(benchmark::State& state, std::size_t cv_every) {
  sim::NetworkScenario scenario =
      Take(sim::NetworkFamilyScenario({3, static_cast<int>(state.range(0)), 0, false, 20}, kSeed),
           "scenario");
  NetworkProblem problem;
  for (std::size_t j = 0; cv_every > 0 && j < scenario.points.size(); j += cv_every) {
    const double heading_rad = 0.7 * static_cast<double>(j);
    scenario.points[j].velocity_enu_mps =
        5.0 * Eigen::Vector3d(std::sin(heading_rad), std::cos(heading_rad), 0.0);
    problem.constant_velocity_targets.insert(scenario.points[j].id);
  }
  const sim::SimulatedRun run = Take(sim::SimulateNetwork(scenario, kSeed), "network run");
  for (const sim::NetworkTrackerSim& t : scenario.trackers)
    problem.trackers.push_back(
        {t.tracker_id, AttitudeModel::kPaper, {}, ParamVector::Zero(), DefaultPriorSigma(), {}});
  problem.sightings = run.observations;
  for (auto _ : state) {
    NetworkSolution solution = EstimateNetwork(problem);
    if (!solution.IsSolutionUsable()) Fail("network calibration: " + solution.status.ToString());
    benchmark::DoNotOptimize(solution);
  }
  state.counters["sightings"] = static_cast<double>(problem.sightings.size());
  state.counters["cv_targets"] = static_cast<double>(problem.constant_velocity_targets.size());
}

void BM_NetworkCalibration(benchmark::State& state) { TimeNetwork(state, 0); }
BENCHMARK(BM_NetworkCalibration)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond);

// Every fourth target constant-velocity: 6 unknowns each (10 of 40; /10 runs in
// core_bench_smoke).
void BM_NetworkCalibrationConstantVelocity(benchmark::State& state) { TimeNetwork(state, 4); }
BENCHMARK(BM_NetworkCalibrationConstantVelocity)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ldst

BENCHMARK_MAIN();
