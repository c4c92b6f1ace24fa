#include "estimation/chi_square.hpp"

#include <cmath>
#include <limits>

namespace ldst {
namespace {

// Regularized lower incomplete gamma P(a, x) by its power series (x < a + 1).
double LowerSeries(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < 10000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-16) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Regularized upper incomplete gamma Q(a, x) by its continued fraction (x >= a + 1), modified
// Lentz.
double UpperFraction(double a, double x) {
  constexpr double kTiny =
      std::numeric_limits<double>::min() / std::numeric_limits<double>::epsilon();
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double ChiSquareSurvival(double x, int dof) {
  if (!(x > 0.0)) return 1.0;
  const double a = 0.5 * dof, half = 0.5 * x;
  return half < a + 1.0 ? 1.0 - LowerSeries(a, half) : UpperFraction(a, half);
}

double ChiSquareUpperQuantile(double p, int dof) {
  double lo = 0.0, hi = dof + 10.0;
  while (ChiSquareSurvival(hi, dof) > p) hi *= 2.0;
  while (hi - lo > 1e-10 * hi) {
    const double mid = 0.5 * (lo + hi);
    (ChiSquareSurvival(mid, dof) > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace ldst
