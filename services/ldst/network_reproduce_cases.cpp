#include "network_reproduce_cases.hpp"

#include <algorithm>
#include <cmath>

#include "network_reproduce_runs.hpp"

namespace ldst::cli {
namespace {

double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The mean over the scenario's trackers of the error at 1 km with corrections[t].
double MeanOverTrackersM(const sim::NetworkScenario& scenario,
                         const std::vector<ParamVector>& corrections,
                         const std::vector<double>& azimuths_deg, std::uint64_t seed) {
  double sum = 0.0;
  for (std::size_t t = 0; t < scenario.trackers.size(); ++t)
    sum += ErrorAt1KmM(scenario.trackers[t], corrections[t], azimuths_deg, seed * 7 + t);
  return sum / static_cast<double>(scenario.trackers.size());
}

std::vector<ParamVector> NetworkCorrections(const NetworkRun& r) {
  std::vector<ParamVector> out;
  for (const NetworkTrackerSolution& t : r.solution.trackers) out.push_back(t.summary.estimate);
  return out;
}

std::vector<ParamVector> TrueCorrections(const sim::NetworkScenario& s) {
  std::vector<ParamVector> out;
  for (const sim::NetworkTrackerSim& t : s.trackers) out.push_back(t.errors);
  return out;
}

}  // namespace

Result<HeadlineCase> RunHeadlineCase(int runs, std::uint64_t first_seed) {
  HeadlineCase h;
  h.runs = runs;
  std::vector<std::vector<double>> before(3), network(3), reference(3), floor(3);
  double tracker_sum = 0.0, target_sum = 0.0, tracker_all = 0.0, target_all = 0.0;
  int tracker_all_n = 0, target_all_n = 0;
  for (int k = 0; k < runs; ++k) {
    const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(k);
    Result<NetworkRun> r = SolveNetworkFamily({3, 20, 0, false, 5}, seed);
    if (!r.ok()) return r.status();
    Result<std::vector<ParamVector>> ref = ReferenceCalibration(2, h.sightings_per_tracker, seed);
    if (!ref.ok()) return ref.status();
    for (std::size_t t = 0; t < 3; ++t) {
      const sim::NetworkTrackerSim& tracker = r->scenario.trackers[t];
      const std::uint64_t probe = seed * 7 + t;
      const std::vector<double> all = AllRoundAzimuthsDeg();
      before[t].push_back(ErrorAt1KmM(tracker, ParamVector::Zero(), all, probe));
      network[t].push_back(
          ErrorAt1KmM(tracker, r->solution.trackers[t].summary.estimate, all, probe));
      reference[t].push_back(ErrorAt1KmM(tracker, (*ref)[t], all, probe));
      floor[t].push_back(ErrorAt1KmM(tracker, tracker.errors, all, probe));
    }
    const std::size_t k_size = static_cast<std::size_t>(k);
    tracker_sum += TrackerNees(*r, k_size % r->solution.trackers.size());
    target_sum += TargetNees(*r, k_size % r->solution.targets.size());
    h.tracker_nees_running.push_back(tracker_sum / (k + 1));
    h.target_nees_running.push_back(target_sum / (k + 1));
    for (std::size_t t = 0; t < r->solution.trackers.size(); ++t, ++tracker_all_n)
      tracker_all += TrackerNees(*r, t);
    for (std::size_t j = 0; j < r->solution.targets.size(); ++j, ++target_all_n)
      target_all += TargetNees(*r, j);
  }
  for (std::size_t t = 0; t < 3; ++t) {
    h.before_m.push_back(Median(before[t]));
    h.network_m.push_back(Median(network[t]));
    h.reference_m.push_back(Median(reference[t]));
    h.floor_m.push_back(Median(floor[t]));
  }
  h.tracker_nees = NeesBand(3, runs, tracker_sum);
  h.target_nees = NeesBand(3, runs, target_sum);
  h.tracker_nees_all = tracker_all / std::max(1, tracker_all_n);
  h.target_nees_all = target_all / std::max(1, target_all_n);
  return h;
}

Result<TargetSweepCase> RunTargetSweepCase(int runs, std::uint64_t first_seed) {
  TargetSweepCase c;
  c.runs = runs;
  c.targets = {2, 5, 10, 20, 40};
  const std::vector<double> all = AllRoundAzimuthsDeg();
  std::vector<double> one, two, floor;
  for (int k = 0; k < runs; ++k) {
    const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(k);
    Result<std::vector<ParamVector>> r1 = ReferenceCalibration(1, c.reference_sightings, seed);
    if (!r1.ok()) return r1.status();
    Result<std::vector<ParamVector>> r2 = ReferenceCalibration(2, c.reference_sightings, seed);
    if (!r2.ok()) return r2.status();
    const sim::NetworkScenario scenario =
        sim::NetworkFamilyScenario({3, 1, 0, false, 5}, seed).value();
    one.push_back(MeanOverTrackersM(scenario, *r1, all, seed));
    two.push_back(MeanOverTrackersM(scenario, *r2, all, seed));
    floor.push_back(MeanOverTrackersM(scenario, TrueCorrections(scenario), all, seed));
  }
  c.one_point_m = Median(one);
  c.two_points_m = Median(two);
  c.floor_m = Median(floor);
  for (int targets : c.targets) {
    std::vector<double> errors;
    for (int k = 0; k < runs; ++k) {
      const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(k);
      Result<NetworkRun> r = SolveNetworkFamily({3, targets, 0, false, 5}, seed);
      // Too few targets can leave no determined direction: the run counts as uncalibrated.
      errors.push_back(r.ok() ? MeanOverTrackersM(r->scenario, NetworkCorrections(*r), all, seed)
                              : std::nan(""));
    }
    c.network_m.push_back(Median(errors));
  }
  for (std::size_t i = c.targets.size(); i-- > 0;) {
    if (c.network_m[i] <= c.one_point_m) c.worth_one_point = c.targets[i];
    if (c.network_m[i] <= c.two_points_m) c.worth_two_points = c.targets[i];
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
          MeanOverTrackersM(r->scenario, corrections, AlongBaselineAzimuthsDeg(), seed));
      across.push_back(
          MeanOverTrackersM(r->scenario, corrections, AcrossBaselineAzimuthsDeg(), seed));
    }
    g.along_m = Median(along);
    g.across_m = Median(across);
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace ldst::cli
