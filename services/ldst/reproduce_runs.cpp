#include "reproduce_runs.hpp"

#include <algorithm>
#include <cmath>

#include "estimation/paper_estimator.hpp"
#include "model/positioning.hpp"

namespace ldst::cli {

double Median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double Rms(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v * v;
  return values.empty() ? std::nan("") : std::sqrt(sum / static_cast<double>(values.size()));
}

Compensator ExactWith(const ParamVector& corrections) {
  return [locator = TargetLocator(corrections)](const Observation& o) {
    return geo::LocalEnu(o.observer).EcefFromEnu(locator.OffsetEnu(o.attitude, o.range_m));
  };
}

Compensator PaperLinearWith(const Eigen::Vector3d& x) {
  return [x](const Observation& o) { return PaperCompensatedEcef(o, x); };
}

RangeErrors TargetErrors(const sim::SimulatedRun& run, const Compensator& compensate) {
  RangeErrors out;
  for (std::size_t i = 0; i < run.observations.size(); ++i) {
    if (run.observations[i].reference_id) continue;
    out.range_m.push_back(run.truth[i].range_m);
    out.error_m.push_back((compensate(run.observations[i]) - run.truth[i].point_ecef_m).norm());
  }
  return out;
}

double ErrorAtLastTarget(const sim::SimulatedRun& run, const Compensator& compensate) {
  for (std::size_t i = run.observations.size(); i-- > 0;) {
    if (!run.observations[i].reference_id)
      return (compensate(run.observations[i]) - run.truth[i].point_ecef_m).norm();
  }
  return std::nan("");
}

namespace {

// Reference sightings grouped by epoch: consecutive sightings less than 0.5 s apart.
std::vector<std::vector<ReferenceSighting>> Epochs(
    const std::vector<ReferenceSighting>& sightings) {
  std::vector<std::vector<ReferenceSighting>> epochs;
  for (const ReferenceSighting& s : sightings) {
    if (epochs.empty() || s.observation.stamp_s - epochs.back().back().observation.stamp_s > 0.5)
      epochs.emplace_back();
    epochs.back().push_back(s);
  }
  return epochs;
}

// The filter's process noise comes from the scenario's stated error model, not from a sweep
// against the truth: an attitude error stated as amplitude * sin(2 pi t / T) is a zero-mean
// error of RMS amplitude / sqrt(2) whose autocorrelation cos(2 pi tau / T) has fallen to
// cos(1) = 0.54 at tau = T / (2 pi): a first-order Gauss-Markov process with that sigma and
// correlation time (docs/model.md section 4.3). Constant errors stay constant.
RecursiveOptions FilterOptions(const sim::Scenario& scenario, bool time_varying) {
  RecursiveOptions options;
  options.params = {Param::kPsiE, Param::kPsiU, Param::kAlpha};
  if (!time_varying) return options;
  for (Param p : {Param::kPsiE, Param::kPsiU}) {
    const sim::ErrorSignal& stated = scenario.errors[static_cast<std::size_t>(Index(p))];
    if (stated.period_s > 0.0 && stated.amplitude != 0.0)
      SetGaussMarkov(
          p, {std::abs(stated.amplitude) / std::sqrt(2.0), stated.period_s / (2.0 * geo::kPi)},
          &options);
  }
  return options;
}

BatchOptions BatchFor() {
  BatchOptions options;
  options.params = {Param::kPsiE, Param::kPsiU, Param::kAlpha, Param::kGamma};
  return options;
}

}  // namespace

Result<CalibratedRun> RunCalibrated(const sim::Scenario& scenario, std::uint64_t seed,
                                    bool time_varying) {
  Result<sim::SimulatedRun> run = sim::Simulate(scenario, seed);
  if (!run.ok()) return run.status();
  CalibratedRun out;
  out.run = std::move(run).value();
  Result<std::vector<ReferenceSighting>> sightings =
      PrepareReferenceSightings(out.run.observations, out.run.references);
  if (!sightings.ok()) return sightings.status();
  out.sightings = std::move(sightings).value();
  const auto epochs = Epochs(out.sightings);
  if (epochs.empty() || epochs.front().size() < 2)
    return FailedPrecondition("scenario " + scenario.name + " has no epoch with two sightings");
  out.paper_pair = EstimatePaper(epochs.front());
  out.paper_all = EstimatePaper(out.sightings);
  out.batch = EstimateBatch(out.sightings, BatchFor());
  for (const EstimationSummary* e : {&out.paper_pair, &out.paper_all, &out.batch})
    if (!e->status.ok()) return e->status;

  RecursiveEstimator filter =
      RecursiveEstimator::Create(FilterOptions(scenario, time_varying)).value();
  for (const auto& epoch : epochs) {
    for (const ReferenceSighting& s : epoch) {
      if (Status st = filter.Update(s).status(); !st.ok()) return st;
    }
    const EstimationSummary pair = EstimatePaper(epoch);
    const ParamVector truth = out.run.truth[epoch.back().source_index].errors;
    out.epoch_t.push_back(epoch.back().observation.stamp_s);
    out.epoch_truth.push_back(PaperUnknownsOf(truth));
    out.epoch_paper.push_back(pair.status.ok() ? PaperUnknownsOf(pair.estimate)
                                               : Eigen::Vector3d::Constant(std::nan("")));
    out.epoch_filter.push_back(PaperUnknownsOf(filter.estimate()));
  }
  out.filter_final = filter.estimate();
  return out;
}

}  // namespace ldst::cli
