#pragma once
// `ldst reproduce`'s consistency checks beyond the paper's three unknowns: NEES (normalised
// estimation error squared) over Monte Carlo runs whose true errors are drawn from the prior
// the estimate or position claims, so that a consistent covariance gives a mean NEES equal to
// its dimension (docs/model.md section 7.4):
//
//   headline   the batch estimator as the services run it: four parameters (psi_e, psi_u,
//              alpha, gamma), MAP with the default 1 deg priors, one held direction
//              (gamma + psi_u, section 3.5); NEES of the 4 parameters with their 4x4 covariance
//   calibrated the last target sighting (true range 1000 m) positioned with that calibration
//              and its covariance (3D, ENU at the target)
//   uncalibrated the same sighting with no calibration, its covariance carrying the prior
//              attitude and installation uncertainty (model/parameters.hpp UncalibratedPrior)
//
// Each run draws the four estimated parameters from their 1 deg priors for the first two, and
// psi_e, psi_n, psi_u, alpha, gamma from UncalibratedPrior (0.2 deg) for the third, on the
// paper's condition 12 geometry (R1 20 deg / 300 m, R2 110 deg / 280 m, GNSS 0.2 m, LDS 5 mm
// and linearity).

#include <cstdint>
#include <ostream>

#include "base/result.hpp"
#include "estimation/summary.hpp"
#include "model/parameters.hpp"

namespace ldst::cli {

/// Wilson-Hilferty chi-square quantile at standard-normal quantile z (dof degrees of freedom).
double ChiSquareQuantile(double dof, double z);

/// NEES of an estimate's selected parameters (dimension: their number) against `truth`.
double ParameterNees(const EstimationSummary& estimate, const ParamVector& truth);

/// A mean NEES over runs and its two-sided 95 % band.
struct NeesFigure {
  int dimension = 0;
  double mean = 0.0;
  double band_low = 0.0, band_high = 0.0;
  bool Inside() const { return mean >= band_low && mean <= band_high; }
};
/// The band of the mean NEES of `runs` runs of dimension `dimension`.
NeesFigure NeesBand(int dimension, int runs, double nees_sum);

struct HeadlineNees {
  int runs = 0;
  NeesFigure parameters, calibrated_position, uncalibrated_position;
};

/// Runs `runs` Monte Carlo runs from seed `first_seed`.
Result<HeadlineNees> RunHeadlineNees(int runs, std::uint64_t first_seed);

}  // namespace ldst::cli
