#include "network_reproduce_cases.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace ldst::cli {
namespace {

double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

bool EstimatesRangeScale(const EstimationSummary& s) {
  return std::find(s.estimated.begin(), s.estimated.end(), Param::kRangeScale) != s.estimated.end();
}

// Per-tracker samples of both errors, reduced to medians.
struct Samples {
  std::vector<std::vector<double>> total, calibration;
  explicit Samples(std::size_t trackers) : total(trackers), calibration(trackers) {}
  void Add(std::size_t t, const ProbeError& e) {
    total[t].push_back(e.total_m);
    calibration[t].push_back(e.calibration_m);
  }
  PerTrackerErrors Medians() const {
    PerTrackerErrors out;
    for (std::size_t t = 0; t < total.size(); ++t) {
      out.total_m.push_back(Median(total[t]));
      out.calibration_m.push_back(Median(calibration[t]));
    }
    return out;
  }
};

// The mean over the scenario's trackers of the errors at 1 km with corrections[t], measured
// against the truth of what they estimate.
ProbeError MeanOverTrackers(const sim::NetworkScenario& scenario,
                            const std::vector<ParamVector>& corrections, bool estimates_scale,
                            const std::vector<double>& azimuths_deg, std::uint64_t seed) {
  ProbeError sum;
  for (std::size_t t = 0; t < scenario.trackers.size(); ++t) {
    const sim::NetworkTrackerSim& tracker = scenario.trackers[t];
    const ProbeError e =
        ErrorsAt1KmM(tracker, corrections[t], CalibrationTruth(tracker, estimates_scale),
                     azimuths_deg, seed * 7 + t);
    sum.total_m += e.total_m;
    sum.calibration_m += e.calibration_m;
  }
  const double n = static_cast<double>(scenario.trackers.size());
  return {sum.total_m / n, sum.calibration_m / n};
}

std::vector<ParamVector> NetworkCorrections(const NetworkRun& r) {
  std::vector<ParamVector> out;
  for (const NetworkTrackerSolution& t : r.solution.trackers) out.push_back(t.summary.estimate);
  return out;
}

double MedianTargetErrorM(const NetworkRun& r) {
  std::vector<double> errors;
  for (const NetworkTargetEstimate& t : r.solution.targets)
    for (const sim::NetworkPointSim& p : r.scenario.points)
      if (p.id == t.target_id)
        errors.push_back((t.ecef_m - geo::EcefFromGeodetic(p.position)).norm());
  return Median(errors);
}

}  // namespace

Result<HeadlineCase> RunHeadlineCase(int runs, std::uint64_t first_seed,
                                     const PlantedFaults& plant) {
  HeadlineCase h;
  h.runs = runs;
  Samples before(3), network(3), scale(3), reference(3), floor(3);
  std::vector<double> scale_error, scale_sigma, target_error, target_error_paper;
  const std::vector<double> all = AllRoundAzimuthsDeg();
  for (int k = 0; k < runs; ++k) {
    const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(k);
    Result<NetworkRun> paper = SolveNetworkFamily({3, 20, 0, false, 5}, seed, false, plant);
    if (!paper.ok()) return paper.status();
    Result<NetworkRun> r = SolveNetworkFamily({3, 20, 0, false, 5}, seed, true, plant);
    if (!r.ok()) return r.status();
    Result<std::vector<ParamVector>> ref = ReferenceCalibration(2, h.sightings_per_tracker, seed);
    if (!ref.ok()) return ref.status();
    for (std::size_t t = 0; t < 3; ++t) {
      const sim::NetworkTrackerSim& tracker = r->scenario.trackers[t];
      const std::uint64_t probe = seed * 7 + t;
      const ParamVector truth = CalibrationTruth(tracker, false);
      before.Add(t, ErrorsAt1KmM(tracker, ParamVector::Zero(), truth, all, probe));
      network.Add(t, ErrorsAt1KmM(tracker, paper->solution.trackers[t].summary.estimate, truth, all,
                                  probe));
      const EstimationSummary& s = r->solution.trackers[t].summary;
      scale.Add(t, ErrorsAt1KmM(tracker, s.estimate,
                                CalibrationTruth(tracker, EstimatesRangeScale(s)), all, probe));
      reference.Add(t, ErrorsAt1KmM(tracker, (*ref)[t], truth, all, probe));
      floor.Add(t, ErrorsAt1KmM(tracker, tracker.errors, truth, all, probe));
      const int i = Index(Param::kRangeScale);
      scale_error.push_back(std::abs(s.estimate(i) - PaperTruth(tracker)(i)));
      scale_sigma.push_back(std::sqrt(s.covariance(i, i)));
    }
    target_error.push_back(MedianTargetErrorM(*r));
    target_error_paper.push_back(MedianTargetErrorM(*paper));
  }
  h.before = before.Medians();
  h.network = network.Medians();
  h.network_scale = scale.Medians();
  h.reference = reference.Medians();
  h.floor = floor.Medians();
  h.scale_error = Median(scale_error);
  h.scale_sigma = Median(scale_sigma);
  h.target_error_m = Median(target_error);
  h.target_error_paper_m = Median(target_error_paper);
  return h;
}

Result<TargetSweepCase> RunTargetSweepCase(int runs, std::uint64_t first_seed,
                                           const PlantedFaults& plant) {
  TargetSweepCase c;
  c.runs = runs;
  c.targets = {2, 3, 4, 5, 6, 8, 10, 15, 20, 30, 40};
  const std::vector<double> all = AllRoundAzimuthsDeg();
  std::vector<double> one, two, one_total, two_total, floor, before;
  std::vector<ProbeError> before_per_run;
  for (int k = 0; k < runs; ++k) {
    const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(k);
    Result<std::vector<ParamVector>> r1 = ReferenceCalibration(1, c.reference_sightings, seed);
    if (!r1.ok()) return r1.status();
    Result<std::vector<ParamVector>> r2 = ReferenceCalibration(2, c.reference_sightings, seed);
    if (!r2.ok()) return r2.status();
    const sim::NetworkScenario scenario =
        sim::NetworkFamilyScenario({3, 1, 0, false, 5}, seed).value();
    const ProbeError e1 = MeanOverTrackers(scenario, *r1, false, all, seed);
    const ProbeError e2 = MeanOverTrackers(scenario, *r2, false, all, seed);
    std::vector<ParamVector> truth, none(3, ParamVector::Zero());
    for (const sim::NetworkTrackerSim& t : scenario.trackers) truth.push_back(t.errors);
    before_per_run.push_back(MeanOverTrackers(scenario, none, false, all, seed));
    one.push_back(e1.calibration_m);
    two.push_back(e2.calibration_m);
    one_total.push_back(e1.total_m);
    two_total.push_back(e2.total_m);
    floor.push_back(MeanOverTrackers(scenario, truth, false, all, seed).total_m);
    before.push_back(before_per_run.back().calibration_m);
  }
  c.one_point_m = Median(one);
  c.two_points_m = Median(two);
  c.one_point_total_m = Median(one_total);
  c.two_points_total_m = Median(two_total);
  c.floor_m = Median(floor);
  c.before_m = Median(before);
  for (int targets : c.targets) {
    std::vector<double> errors, totals;
    int unusable = 0;
    for (int k = 0; k < runs; ++k) {
      const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(k);
      Result<NetworkRun> r = SolveNetworkFamily({3, targets, 0, false, 5}, seed, false, plant);
      // Too few targets can leave no determined direction: the run counts as uncalibrated.
      const ProbeError e =
          r.ok() ? MeanOverTrackers(r->scenario, NetworkCorrections(*r), false, all, seed)
                 : before_per_run[static_cast<std::size_t>(k)];
      unusable += r.ok() ? 0 : 1;
      errors.push_back(e.calibration_m);
      totals.push_back(e.total_m);
    }
    c.network_m.push_back(Median(errors));
    c.total_m.push_back(Median(totals));
    c.unusable.push_back(unusable);
  }
  bool one_ok = true, two_ok = true;
  for (std::size_t i = c.targets.size(); i-- > 0;) {
    one_ok = one_ok && c.network_m[i] <= c.one_point_m;
    two_ok = two_ok && c.network_m[i] <= c.two_points_m;
    if (one_ok) c.worth_one_point = c.targets[i];
    if (two_ok) c.worth_two_points = c.targets[i];
  }
  return c;
}

Result<std::vector<GaugeCase>> RunGaugeCases(int runs, std::uint64_t first_seed) {
  struct Spec {
    const char* name;
    sim::NetworkFamily family;
    bool expect_gauge;
  };
  const Spec specs[] = {{"2 trackers", {2, 15, 0, false, 5}, true},
                        {"2 trackers + 1 surveyed point", {2, 15, 1, false, 5}, false},
                        {"3 trackers", {3, 15, 0, false, 5}, false},
                        {"2 trackers, one moving", {2, 15, 0, true, 5}, false}};
  std::vector<GaugeCase> out;
  for (const Spec& spec : specs) {
    GaugeCase g;
    g.name = spec.name;
    g.expect_gauge = spec.expect_gauge;
    g.runs = runs;
    std::vector<double> along, across;
    for (int k = 0; k < runs; ++k) {
      const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(k);
      Result<NetworkRun> r = SolveNetworkFamily(spec.family, seed);
      if (!r.ok()) return r.status();
      const NetworkObservability& o = r->solution.observability;
      g.parameters = o.parameters;
      g.rank_min = k == 0 ? o.rank : std::min(g.rank_min, o.rank);
      g.rank_max = std::max(g.rank_max, o.rank);
      if (k == 0) {
        for (const NetworkGauge& held : o.undetermined)
          g.gauge += (g.gauge.empty() ? "" : "; ") + held.description;
        if (g.gauge.empty()) g.gauge = "none";
      }
      if (o.undetermined.empty() != spec.expect_gauge) ++g.runs_as_expected;
      const std::vector<ParamVector> corrections = NetworkCorrections(*r);
      along.push_back(
          MeanOverTrackers(r->scenario, corrections, true, AlongBaselineAzimuthsDeg(), seed)
              .total_m);
      across.push_back(
          MeanOverTrackers(r->scenario, corrections, true, AcrossBaselineAzimuthsDeg(), seed)
              .total_m);
    }
    g.along_m = Median(along);
    g.across_m = Median(across);
    out.push_back(std::move(g));
  }
  return out;
}

Result<NeesCase> RunNeesCase(int runs, std::uint64_t first_seed, const PlantedFaults& plant) {
  NeesCase c;
  c.runs = runs;
  std::vector<double> tracker_means, target_means;
  double tracker_sum = 0.0, target_sum = 0.0;
  int dimension = 0;
  for (int k = 0; k < runs; ++k) {
    const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(k);
    Result<NetworkRun> r = SolveNetworkFamily({3, 20, 0, false, 5}, seed, true, plant);
    if (!r.ok()) return r.status();
    double trackers = 0.0, targets = 0.0;
    for (std::size_t t = 0; t < r->solution.trackers.size(); ++t) trackers += TrackerNees(*r, t);
    for (std::size_t j = 0; j < r->solution.targets.size(); ++j) targets += TargetNees(*r, j);
    tracker_means.push_back(trackers / static_cast<double>(r->solution.trackers.size()));
    target_means.push_back(targets / static_cast<double>(r->solution.targets.size()));
    dimension = static_cast<int>(r->solution.trackers.front().summary.estimated.size());
    tracker_sum += tracker_means.back();
    target_sum += target_means.back();
    c.tracker_running.push_back(tracker_sum / (k + 1));
    c.target_running.push_back(target_sum / (k + 1));
  }
  c.trackers = Bootstrap(dimension, tracker_means, first_seed ^ 0x626f6f74ULL);
  c.targets = Bootstrap(3, target_means, first_seed ^ 0x7461726774ULL);
  return c;
}

}  // namespace ldst::cli
