#pragma once
// The general batch estimator: a MAP (prior-regularised) Gauss-Newton fit of a chosen parameter
// set to reference sightings on the exact model, weighted by each sighting's noise covariance,
// with a robust loss against wrong sightings and an SVD observability report. Directions the
// data cannot determine (information below the prior's) are held at the prior and named.
//
// Stages: (1) Gauss-Newton without robust weights; (2) if any sighting's chi2 exceeds
// outlier_chi2, iteratively reweighted least squares with the robust loss, then the sightings
// still above outlier_chi2 are excluded; (3) the held directions are decided again at that
// estimate on the inliers, and Gauss-Newton on the inliers solves in that determined subspace.
// The observability report (singular values, rank, held list) is that decision's, so it
// describes one point. The covariance is the inverse information of the final solve (plus the
// prior in the undetermined directions).
// Each sighting's noise covariance is evaluated once, at the start point.

#include <string>
#include <vector>

#include "estimation/sighting.hpp"
#include "estimation/summary.hpp"

namespace ldst {

enum class RobustLoss { kNone, kHuber, kCauchy };

/// The iteratively-reweighted-least-squares weight of a residual with whitened chi2 under the
/// loss with the given scale (units of sqrt(chi2)): 1 for kNone and inside Huber's scale.
double RobustWeight(RobustLoss loss, double chi2, double scale);

struct BatchOptions {
  AttitudeModel model = AttitudeModel::kTilt;
  std::vector<Param> params;                      ///< empty: DefaultParams(model)
  ParamVector prior_mean = ParamVector::Zero();   ///< also the start point
  ParamVector prior_sigma = DefaultPriorSigma();  ///< scales, and the prior when applied
  bool apply_prior = true;                        ///< MAP; false = least squares
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale = 3.0;      ///< robust scale, in units of sqrt(chi2)
  double outlier_chi2 = 16.27;  ///< 3 degrees of freedom, 0.1 % false alarm
  int max_iterations = 50;
  double step_tolerance = 1e-10;  ///< step norm in prior-scaled units (1e-10 x the prior sigma)
  /// Minimum singular value (prior-scaled) of a determined direction: 10 means the data must pin
  /// it to a tenth of its prior sigma; weaker directions are held at the prior and reported.
  double determined_threshold = 10.0;

  /// Ceres-style check: false with a message naming the bad option.
  bool IsValid(std::string* error) const;
};

EstimationSummary EstimateBatch(const std::vector<ReferenceSighting>& sightings,
                                const BatchOptions& options);

}  // namespace ldst
