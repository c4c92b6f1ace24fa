#pragma once
// The recursive estimator: an extended Kalman filter over a chosen parameter set, updated at each
// reference sighting (the paper's conditions 8-10: time-varying attitude errors, constant
// installation errors).
//
// State: the selected parameters (parameters.hpp units). Each has a process model:
//   constant            random_walk_psd = 0
//   random walk         x' = w, E[w^2] = random_walk_psd (unit^2/s)
//   Gauss-Markov        x' = -x/tau + w, when gauss_markov_tau_s > 0 (same psd)
// Measurement: the sighting's residual r(theta) (m, observer ENU), noise from its sigmas.
// Innovations whose chi2 exceeds gate_chi2 are rejected and counted, not applied.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "base/result.hpp"
#include "estimation/sighting.hpp"
#include "estimation/summary.hpp"

namespace ldst {

struct RecursiveOptions {
  AttitudeModel model = AttitudeModel::kTilt;
  std::vector<Param> params;  ///< empty: DefaultParams(model)
  ParamVector initial = ParamVector::Zero();
  ParamVector prior_sigma = DefaultPriorSigma();         ///< initial 1-sigma
  ParamVector random_walk_psd = ParamVector::Zero();     ///< unit^2/s; 0 = constant
  ParamVector gauss_markov_tau_s = ParamVector::Zero();  ///< 0 = random walk
  double gate_chi2 = 16.27;       ///< 3 degrees of freedom, 0.1 % false alarm
  int iterations_per_update = 2;  ///< iterated EKF relinearisations

  bool IsValid(std::string* error) const;
};

/// A stated model of a time-varying error, as an INS data sheet gives it: zero mean, RMS
/// `sigma` (parameter units) and correlation time `correlation_time_s`. Process noise is chosen
/// from it, not tuned against the truth of a run (docs/model.md section 4.3).
struct ErrorProcessModel {
  double sigma = 0.0;               ///< RMS of the error (rad for angles)
  double correlation_time_s = 0.0;  ///< > 0
};
/// Gives parameter p of `options` the first-order Gauss-Markov process of `model`:
/// tau = correlation_time_s and psd q = 2 sigma^2 / tau, whose steady-state variance q tau / 2
/// is sigma^2. The initial sigma becomes `model.sigma` as well (the process's own spread).
void SetGaussMarkov(Param p, const ErrorProcessModel& model, RecursiveOptions* options);

class RecursiveEstimator {
 public:
  /// Fails with InvalidArgument when the options are not valid.
  static Result<RecursiveEstimator> Create(const RecursiveOptions& options);

  struct UpdateOutcome {
    bool applied = false;  ///< false: gated out
    double chi2 = 0.0;     ///< innovation chi2 (3 dof)
    Eigen::Vector3d innovation_enu_m = Eigen::Vector3d::Zero();
  };
  /// Predicts to the sighting's stamp and updates. Sightings out of time order are predicted
  /// with zero elapsed time. Invalid sightings give InvalidArgument and change nothing.
  Result<UpdateOutcome> Update(const ReferenceSighting& sighting);

  ParamVector estimate() const;    ///< all 14 (unselected at initial)
  ParamMatrix covariance() const;  ///< all 14
  double stamp_s() const { return stamp_s_; }
  int updates() const { return updates_; }
  int rejected() const { return rejected_; }
  /// The state as a summary (no per-sighting residuals; observability from the covariance).
  EstimationSummary Summary() const;

 private:
  explicit RecursiveEstimator(RecursiveOptions options);
  void Predict(double dt_s);

  RecursiveOptions options_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd p_;
  double stamp_s_ = 0.0;
  bool started_ = false;
  int updates_ = 0;
  int rejected_ = 0;
};

}  // namespace ldst
