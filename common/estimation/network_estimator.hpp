#pragma once
// Network self-calibration (docs/model.md section 11): the error parameters of several trackers
// and the positions of the targets they sight in common, estimated together, with zero, one or
// more surveyed reference points.
//
// Unknowns: per tracker the parameters of its set (prior-scaled, as the batch estimator), per
// target its ECEF position (m); a moving target has one position per epoch, a constant-velocity
// target its ECEF position X_0 (m) at its reference stamp t_0 (the mean stamp of its
// sightings) and its ECEF velocity V (m/s). Each sighting i of target j by tracker t gives the
// residual, in the observer's ENU (m),
//   r_i = OffsetEnu_theta_t(attitude reading, range reading) - n_R_e(observer) (X_j(t_i) - X_o)
// with X_j(t) = X_j for a static target and X_0 + V (t - t_0) for a constant-velocity one,
// whitened by the sighting's noise covariance at the start point (as the batch estimator does).
// A reference point is a target with a prior: its surveyed position, sigma = its survey sigma
// (at least 1 mm).
//
// Solver: Levenberg-Marquardt on the exact model; every iteration eliminates the 3x3 target
// blocks (Schur complement; 3x3, or 6x6 for a constant-velocity target), solves the small
// tracker system and back-substitutes the targets.
// Robust stages as EstimateBatch: plain fit; if any sighting's chi2 exceeds outlier_chi2, robust
// reweighting, exclusion of the sightings still above it, and a refit on the inliers.
// Observability: eigen-decomposition of the reduced (Schur) information of the tracker
// parameters in prior-scaled units, at the start point with every sighting, and again on the
// inliers at the refit's start when the robust stage excluded any; a direction with singular
// value below determined_threshold is held at its prior (covariance = prior along it) and named
// in words ("common rotation about the baseline trk-a–trk-b"), on the final state and inliers.
// Levenberg-Marquardt stops converged on a step (accepted or rejected) shorter than
// step_tolerance at low damping (lambda <= 1e-3); a step that is short only because it is
// heavily damped is not convergence. A target whose sightings constrain no
// tracker parameter (one tracker, one place) is reported in `unconstraining_targets`, not an
// error; its position is still estimated.

#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "base/result.hpp"
#include "estimation/batch_estimator.hpp"
#include "estimation/summary.hpp"
#include "geodesy/geodesy.hpp"
#include "model/observation.hpp"
#include "model/parameters.hpp"

namespace ldst {

/// A tracker's LDS as the network estimator needs it (sensor settings, from its data sheet).
struct LdsLinearity {
  /// The LDS's linearity bound (data sheet, a fraction: 0.0015 = 0.15 %): a range error of up to
  /// range_linearity * range on readings beyond linearity_threshold_m, the same fraction for
  /// every sighting of this tracker (systematic, not noise). 0: none stated; every sigma is
  /// then white. How it enters (network_linearity.cpp, docs/model.md 11.5):
  /// - the tracker estimates range_scale: the fraction is that parameter; the fit weights a
  ///   sighting beyond the threshold by range_noise_sigma_m (the LDS's white noise), or by its
  ///   stated sigma when that is 0 (conservative: the white part cannot be recovered from a
  ///   stated hypot(noise, l d), l d being known only to 0.15 % while noise << l d);
  /// - it does not: the fit weights by the stated sigma, and the covariances carry one bias per
  ///   tracker with sigma = range_linearity, fully correlated over its sightings. A stated sigma
  ///   below l d leaves the linearity out: it is then added on top of the stated (white) sigma,
  ///   and NetworkSolution::warnings says so (never capped at the stated sigma).
  double range_linearity = 0.0;
  double linearity_threshold_m = 300.0;  ///< range reading (m) beyond which it applies
  /// The LDS's white range noise (data sheet, m, 1 sigma) beyond the linearity threshold, for a
  /// tracker that estimates range_scale; 0: not stated.
  double range_noise_sigma_m = 0.0;

  /// InvalidArgument "<where>range_linearity: ..." unless range_linearity is in [0, 1) and the
  /// other two are finite and >= 0. Inline: the services' config readers use it without the
  /// estimation library.
  Status Check(const std::string& where) const {
    if (!(range_linearity >= 0.0 && range_linearity < 1.0))
      return InvalidArgument(where + "range_linearity: must be in [0, 1) (a fraction: 0.0015)");
    if (!(linearity_threshold_m >= 0.0) || !std::isfinite(linearity_threshold_m))
      return InvalidArgument(where + "linearity_threshold_m: must be finite and >= 0");
    if (!(range_noise_sigma_m >= 0.0) || !std::isfinite(range_noise_sigma_m))
      return InvalidArgument(where + "range_noise_sigma_m: must be finite and >= 0");
    return Status::Ok();
  }
};

/// One tracker of the network: its id, model, parameter set and prior.
struct NetworkTrackerSpec {
  std::string tracker_id;
  AttitudeModel model = AttitudeModel::kTilt;
  /// empty: DefaultParams(model) and range_scale (the LDS's scale, which carries its linearity;
  /// held at the prior and named by the observability report where the geometry does not
  /// determine it). range_bias_m only when listed.
  std::vector<Param> params;
  ParamVector prior_mean = ParamVector::Zero();   ///< also the start point
  ParamVector prior_sigma = DefaultPriorSigma();  ///< scales, and the prior (always applied)
  LdsLinearity lds;  ///< its LDS's linearity bound and white noise (sensor settings)
};

/// The data: trackers, sightings (Observation.tracker_id names the tracker; target_id a common
/// target, or reference_id a surveyed point in `references`), and which targets move.
struct NetworkProblem {
  std::vector<NetworkTrackerSpec> trackers;
  /// Sightings; those with neither target_id nor reference_id are passed over. A sighting of a
  /// tracker not in `trackers` is an InvalidArgument naming it.
  std::vector<Observation> sightings;
  std::vector<ReferencePoint> references;
  /// Targets that move: target_id -> epoch length (s). Their sightings are grouped by epoch
  /// index round(stamp_s / epoch_s), one position per epoch.
  std::map<std::string, double> moving_targets_epoch_s;
  /// Targets that move on a straight line at constant speed (target_ids): 6 unknowns each, the
  /// ECEF position at the mean stamp of its sightings and the ECEF velocity. An id that no
  /// sighting has, that is also in moving_targets_epoch_s, or whose sightings all share one
  /// stamp_s is an InvalidArgument naming it.
  std::set<std::string> constant_velocity_targets;
};

struct NetworkOptions {
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale = 3.0;       ///< robust scale, in units of sqrt(chi2)
  double outlier_chi2 = 16.27;   ///< 3 degrees of freedom, 0.1 % false alarm
  int max_iterations = 50;       ///< per stage
  double step_tolerance = 1e-6;  ///< step norm (prior-scaled parameters, target m and m/s)
  /// Singular value (prior-scaled) below which a direction is held at the prior: 1 holds only
  /// directions on which the data say less than the prior does (10, the batch estimator's,
  /// held directions with up to 100x the prior's information).
  double determined_threshold = 1.0;
  double initial_lambda = 1e-6;  ///< Levenberg-Marquardt damping at the start

  /// Ceres-style check: false with a message naming the bad option.
  bool IsValid(std::string* error) const;
};

/// One term of a network gauge direction: coefficient (physical units, unit vector overall).
struct NetworkTerm {
  std::string tracker_id;
  Param param = Param::kPsiE;
  double coefficient = 0.0;
};

/// One direction of the tracker parameters the data cannot determine.
struct NetworkGauge {
  /// In words: "common rotation about the baseline trk-a–trk-b", or the terms when no known
  /// motion explains it ("0.71*trk-a.beta_rad + ...").
  std::string description;
  std::vector<NetworkTerm> terms;  ///< largest first, |coefficient| >= 0.01
  double singular_value = 0.0;     ///< prior-scaled
};

/// SVD of the reduced information of all tracker parameters (targets eliminated).
struct NetworkObservability {
  int parameters = 0;  ///< tracker parameters over all trackers
  int rank = 0;        ///< determined directions (singular value >= determined_threshold)
  double condition_number = 0.0;           ///< over the determined singular values; 0 if rank 0
  std::vector<double> singular_values;     ///< prior-scaled, descending
  std::vector<NetworkGauge> undetermined;  ///< held at the prior
  std::string ToString() const;
};

/// One estimated target (or one epoch of a moving target, or a reference point).
struct NetworkTargetEstimate {
  std::string target_id;  ///< the target_id, or the reference_id for a surveyed point
  bool is_reference = false;
  int epoch = 0;         ///< epoch index for a moving target; 0 for a static one
  double stamp_s = 0.0;  ///< mean stamp of its sightings
  Eigen::Vector3d ecef_m = Eigen::Vector3d::Zero();
  geo::Geodetic geodetic;
  Eigen::Matrix3d covariance_ecef_m2 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d covariance_enu_m2 = Eigen::Matrix3d::Zero();  ///< ENU at the target
  int sightings = 0;                                            ///< inliers
  int trackers = 0;                                             ///< distinct trackers among them
  bool constrains_trackers = true;  ///< false: its sightings say nothing about the trackers
  /// A constant-velocity target: ecef_m (and its covariances) is its position at stamp_s, the
  /// mean stamp of its sightings; the velocity and its covariance below (zero for the others).
  bool constant_velocity = false;
  Eigen::Vector3d velocity_ecef_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_enu_mps = Eigen::Vector3d::Zero();  ///< ENU at the target
  Eigen::Matrix3d velocity_covariance_ecef_m2ps2 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d velocity_covariance_enu_m2ps2 = Eigen::Matrix3d::Zero();  ///< ENU at the target
  /// E[dX dV^T] (ECEF, m^2/s): position error by velocity error.
  Eigen::Matrix3d position_velocity_covariance_ecef_m2ps = Eigen::Matrix3d::Zero();
};

/// One sighting's fit, with the tracker and target it belongs to.
struct NetworkSightingFit {
  std::size_t source_index = 0;  ///< index in NetworkProblem::sightings
  std::string tracker_id;
  std::string target_id;  ///< or reference_id
  double stamp_s = 0.0;
  Eigen::Vector3d residual_enu_m = Eigen::Vector3d::Zero();
  double chi2 = 0.0;
  bool outlier = false;
};

struct NetworkTrackerSolution {
  std::string tracker_id;
  /// estimator "network"; estimate, covariance (marginal over targets and the other trackers),
  /// this tracker's sightings, its share of the observability (rank = its parameters minus the
  /// held directions that involve it; undetermined = those directions, its terms only).
  EstimationSummary summary;
};

struct NetworkSolution {
  Status status;                                 ///< ok, or why there is no usable estimate
  std::vector<NetworkTrackerSolution> trackers;  ///< in NetworkProblem::trackers order
  std::vector<NetworkTargetEstimate> targets;    ///< sorted by target_id, epoch
  NetworkObservability observability;
  std::vector<NetworkSightingFit> sightings;        ///< every sighting used, in input order
  std::vector<std::size_t> outliers;                ///< source_index of the excluded sightings
  std::vector<std::string> unconstraining_targets;  ///< "id" or "id@epoch"
  int iterations = 0;
  double initial_cost = 0.0;  ///< 0.5 * sum chi2 at the start (targets triangulated)
  double final_cost = 0.0;    ///< 0.5 * sum chi2 of the inliers at the end
  Termination termination = Termination::kFailed;
  std::string message;
  /// Things the caller should know that do not stop the estimate (a stated range sigma that
  /// leaves the tracker's linearity bound out); Report() prints them.
  std::vector<std::string> warnings;

  /// status ok and at least one determined direction.
  bool IsSolutionUsable() const { return status.ok() && observability.rank > 0; }
  /// A multi-line report for people: observability with the gauge named, per-tracker
  /// summaries, outliers, targets that constrain nothing.
  std::string Report() const;
};

/// Runs the network estimator. InvalidArgument (naming the sighting or option) for bad input;
/// FailedPrecondition when there is nothing to estimate from. Never throws.
NetworkSolution EstimateNetwork(const NetworkProblem& problem, const NetworkOptions& options = {});

}  // namespace ldst
