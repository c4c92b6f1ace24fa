#pragma once
// A mean NEES over simulated runs with its run-level bootstrap 95 % interval (docs/model.md
// 11.8): each run contributes the mean of its samples (every tracker, or every target), and the
// runs, not the samples, are resampled with replacement, so the correlation within a run (the
// trackers of one run share its sightings) widens the interval as it should.

#include <cstdint>
#include <vector>

namespace ldst {

struct BootstrapNees {
  int dimension = 0;  ///< the degrees of freedom a consistent NEES averages to
  int runs = 0;
  double mean = 0.0;
  double low = 0.0, high = 0.0;  ///< 2.5 % and 97.5 % of the resampled means
  /// Consistent: the interval holds the dimension.
  bool Inside() const { return low <= dimension && dimension <= high; }
};

/// The mean of `run_means` (one value per run) and its interval from 2000 resamples drawn with
/// `seed`. An empty input gives runs = 0 and a zero interval.
BootstrapNees Bootstrap(int dimension, const std::vector<double>& run_means, std::uint64_t seed);

}  // namespace ldst
