#pragma once
// The chi-square distribution's upper tail and its inverse, for the consistency tests of the
// estimators and of calibration health (estimation/calibration_health.hpp).

namespace ldst {

/// P(X > x) for X ~ chi-square with `dof` degrees of freedom (dof >= 1, x >= 0): the regularized
/// upper incomplete gamma function Q(dof / 2, x / 2), by its series below a + 1 and its continued
/// fraction above (relative error below 1e-12 over dof in [1, 1000]). 1 for x <= 0.
double ChiSquareSurvival(double x, int dof);

/// The x with ChiSquareSurvival(x, dof) = p, for p in (0, 1): the threshold a chi-square test of
/// false-alarm probability p uses. Found by bisection on ChiSquareSurvival to 1e-10 relative.
double ChiSquareUpperQuantile(double p, int dof);

}  // namespace ldst
