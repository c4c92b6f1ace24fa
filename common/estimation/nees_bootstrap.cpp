#include "estimation/nees_bootstrap.hpp"

#include <algorithm>
#include <random>

namespace ldst {

BootstrapNees Bootstrap(int dimension, const std::vector<double>& run_means, std::uint64_t seed) {
  BootstrapNees b;
  b.dimension = dimension;
  b.runs = static_cast<int>(run_means.size());
  if (run_means.empty()) return b;
  double sum = 0.0;
  for (double x : run_means) sum += x;
  b.mean = sum / static_cast<double>(run_means.size());
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, run_means.size() - 1);
  std::vector<double> means;
  constexpr int kResamples = 2000;
  means.reserve(kResamples);
  for (int k = 0; k < kResamples; ++k) {
    double s = 0.0;
    for (std::size_t i = 0; i < run_means.size(); ++i) s += run_means[pick(rng)];
    means.push_back(s / static_cast<double>(run_means.size()));
  }
  std::sort(means.begin(), means.end());
  b.low = means[static_cast<std::size_t>(0.025 * kResamples)];
  b.high = means[static_cast<std::size_t>(0.975 * kResamples) - 1];
  return b;
}

}  // namespace ldst
