// association_bench (issue 24): targets of opportunity over seeded untagged sessions
// (sim::SimulateUntaggedSession: 3 trackers with 0.1-0.3 deg errors, 4 groups of 4 static
// targets spacing_m apart, 2 moving targets, 2 surveyed points, 5 % clutter, 6 scans). For
// every spacing: the association's correctness against the truth, the per-run counts (pairs
// gated, sightings associated, rejected as clutter; the precision and recall of the first,
// uncalibrated round alone beside the final ones), the tracker parameter RMS of the untagged
// solve against the tagged one on the same sightings, and NEES / dof of both with the untagged
// one's run-level bootstrap 95 % interval (estimation/nees_bootstrap.hpp). Checks the goals and
// exits 1 if one fails.
//
//   ./association_bench [--runs 100] [--spacings 10,20,50,100,200] [--seed 1] [--check 0]
// (--check 0: print only, exit 0).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "estimation/nees_bootstrap.hpp"
#include "untagged_case.hpp"

namespace {

/// The mean of a run's samples (0 when it has none).
double Mean(const std::vector<double>& xs) {
  double sum = 0.0;
  for (double x : xs) sum += x;
  return xs.empty() ? 0.0 : sum / static_cast<double>(xs.size());
}

struct Totals {
  ldst::sim::AssociationScore score, first_round;  // first_round: the uncalibrated round alone
  int runs = 0, unusable = 0, rounds = 0;
  double gated = 0, candidates = 0, associated = 0, clutter = 0;
  double tagged_sq = 0, untagged_sq = 0;
  int tagged_n = 0, untagged_n = 0;
  double tagged_nees = 0, untagged_nees = 0;
  int tagged_nees_n = 0, untagged_nees_n = 0, dof = 0;
  std::vector<double> tagged_run_means, untagged_run_means;  ///< per run: mean NEES of its trackers
};

}  // namespace

int main(int argc, char** argv) {
  int runs = 100;
  bool check = true;
  std::uint64_t seed0 = 1;
  std::vector<double> spacings = {10, 20, 50, 100, 200};
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--runs") {
      runs = std::atoi(value.c_str());
    } else if (flag == "--check") {
      check = value != "0";
    } else if (flag == "--seed") {
      seed0 = std::strtoull(value.c_str(), nullptr, 10);
    } else if (flag == "--spacings") {
      spacings.clear();
      std::stringstream in(value);
      for (std::string part; std::getline(in, part, ',');)
        spacings.push_back(std::atof(part.c_str()));
    } else {
      std::fprintf(stderr, "unknown flag %s (--runs N, --spacings a,b, --seed S)\n", flag.c_str());
      return 2;
    }
  }
  if (runs < 1 || spacings.empty()) {
    std::fprintf(stderr, "--runs must be >= 1 and --spacings non-empty\n");
    return 2;
  }
  bool all_met = true;
  std::printf(
      "spacing_m runs | round-1 precision recall | precision recall clutter_rejected splits | per "
      "run: candidates gated "
      "associated clutter rounds | RMS_deg tagged untagged ratio | NEES/dof tagged untagged "
      "interval\n");
  for (double spacing : spacings) {
    ldst::sim::UntaggedSession session;
    session.spacing_m = spacing;
    Totals t;
    for (int r = 0; r < runs; ++r) {
      ldst::Result<ldst::testing::UntaggedCase> c =
          ldst::testing::RunUntaggedCase(session, seed0 + static_cast<std::uint64_t>(r));
      if (!c.ok()) {
        std::fprintf(stderr, "seed %d: %s\n", r, c.status().ToString().c_str());
        return 1;
      }
      ++t.runs;
      t.score += c->score;
      ldst::Result<ldst::testing::UntaggedCase> one =
          ldst::testing::RunUntaggedCase(session, seed0 + static_cast<std::uint64_t>(r), {}, 1);
      if (one.ok()) t.first_round += one->score;
      t.rounds += static_cast<int>(c->rounds.size());
      const ldst::AssociationStats& last = c->rounds.back().stats;
      t.candidates += last.candidate_pairs;
      t.gated += last.pairs_gated;
      t.associated += last.associated;
      t.clutter += last.clutter;
      if (!c->tagged.usable || !c->untagged.usable) {
        ++t.unusable;
        continue;
      }
      for (double e : c->tagged.error_rad) t.tagged_sq += e * e, ++t.tagged_n;
      for (double e : c->untagged.error_rad) t.untagged_sq += e * e, ++t.untagged_n;
      for (double n : c->tagged.nees) t.tagged_nees += n, ++t.tagged_nees_n;
      for (double n : c->untagged.nees) t.untagged_nees += n, ++t.untagged_nees_n;
      t.tagged_run_means.push_back(Mean(c->tagged.nees));
      t.untagged_run_means.push_back(Mean(c->untagged.nees));
      t.dof = c->tagged.dof;
    }
    const double deg = 180.0 / M_PI;
    const double rms_tagged = std::sqrt(t.tagged_sq / std::max(1, t.tagged_n)) * deg;
    const double rms_untagged = std::sqrt(t.untagged_sq / std::max(1, t.untagged_n)) * deg;
    const double ratio = rms_untagged / rms_tagged;
    const double nees_tagged = t.tagged_nees / std::max(1, t.tagged_nees_n) / std::max(1, t.dof);
    const double nees_untagged =
        t.untagged_nees / std::max(1, t.untagged_nees_n) / std::max(1, t.dof);
    // The run-level bootstrap 95 % interval of the mean NEES (estimation/nees_bootstrap.hpp:
    // the trackers of one run share its sightings, so runs, not samples, are resampled); as a
    // band around 1 for NEES/dof.
    const ldst::BootstrapNees boot_tagged = ldst::Bootstrap(t.dof, t.tagged_run_means, 0x6e656573);
    const ldst::BootstrapNees boot_untagged =
        ldst::Bootstrap(t.dof, t.untagged_run_means, 0x6e656573);
    const double dof = std::max(1, t.dof);
    std::printf(
        "%9.0f %4d | %17.4f %6.4f | %9.4f %6.4f %16.4f %6d | %18.1f %5.1f %10.1f %7.1f %6.2f | "
        "%15.4f %8.4f "
        "%5.3f | %16.3f %9.3f [%.3f, %.3f]\n",
        spacing, t.runs, t.first_round.Precision(), t.first_round.Recall(), t.score.Precision(),
        t.score.Recall(), t.score.ClutterRejection(), t.score.split_targets, t.candidates / t.runs,
        t.gated / t.runs, t.associated / t.runs, t.clutter / t.runs, double(t.rounds) / t.runs,
        rms_tagged, rms_untagged, ratio, nees_tagged, nees_untagged, boot_untagged.low / dof,
        boot_untagged.high / dof);
    const double goal = spacing >= 20.0 ? 0.99 : 0.95;
    std::string failed;
    if (t.score.Precision() < goal) failed += fmt::format(" precision < {:.2f};", goal);
    if (!(ratio <= 1.1)) failed += " RMS ratio > 1.1;";
    if (t.unusable > 0) failed += fmt::format(" {} runs unusable;", t.unusable);
    // The NEES is the estimator's; the association's share shows as untagged against tagged.
    if (!boot_untagged.Inside())
      failed += fmt::format(
          " untagged NEES/dof out of its interval (tagged {:.3f} [{:.3f}, {:.3f}]: {});",
          nees_tagged, boot_tagged.low / dof, boot_tagged.high / dof,
          boot_tagged.Inside() ? "in" : "also out");
    if (!failed.empty()) {
      all_met = false;
      std::printf("  goal NOT met at %.0f m:%s\n", spacing, failed.c_str());
    }
  }
  std::printf("%s\n", all_met ? "all goals met" : "some goals not met");
  return all_met || !check ? 0 : 1;
}
