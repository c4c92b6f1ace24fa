#pragma once
// Internals of the network estimator (network_estimator.hpp): the problem laid out in blocks,
// its linearisation with the target blocks eliminated (Schur complement), and the gauge naming.
// Private to common/estimation; nothing outside it includes this header.
//
// Coordinates: a (P) stacks every tracker's selected parameters in prior-scaled units,
// theta_t = prior_mean_t + prior_sigma_t * a_t; targets are ECEF positions (m), and a
// constant-velocity target adds its ECEF velocity (m/s): X(t) = X_0 + V (t - t_0), t_0 its
// reference stamp. A target's block has 3 or 6 unknowns, [X_0; V].

#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/network_estimator.hpp"
#include "model/positioning.hpp"

namespace ldst::network {

struct TrackerBlock {
  NetworkTrackerSpec spec;  ///< params resolved (never empty)
  Eigen::Index offset = 0;  ///< first column in a
  Eigen::VectorXd scale;    ///< prior sigma of each selected parameter
  Eigen::Vector3d mean_observer_ecef_m = Eigen::Vector3d::Zero();
  int sightings = 0;
  bool estimates_attitude_bias = false;  ///< params hold kDeltaHeading, kDeltaPitch or kDeltaRoll
  Eigen::Index size() const { return scale.size(); }
};

struct TargetBlock {
  std::string target_id;
  bool is_reference = false;
  int epoch = 0;
  bool constant_velocity = false;
  double reference_stamp_s = 0.0;  ///< t_0: mean stamp of its sightings (constant velocity)
  Eigen::Vector3d prior_ecef_m = Eigen::Vector3d::Zero();  ///< references only
  double prior_sigma_m = 0.0;                              ///< references only
  std::vector<std::size_t> sightings;                      ///< indices into Layout::sightings
  std::string Label() const;                               ///< "id" or "id@epoch"
  Eigen::Index Dim() const { return constant_velocity ? 6 : 3; }
};

struct SightingBlock {
  std::size_t source_index = 0;
  int tracker = 0;
  int target = 0;
  const Observation* observation = nullptr;
  Eigen::Vector3d observer_ecef_m = Eigen::Vector3d::Zero();
  double dt_s = 0.0;  ///< stamp_s - the target's reference stamp (constant velocity; else 0)
  Eigen::Matrix3d n_R_e = Eigen::Matrix3d::Identity();   ///< ECEF -> observer ENU
  Eigen::Matrix3d whiten = Eigen::Matrix3d::Identity();  ///< L^-1, L L^T = noise covariance
  /// The reading's attitude frame, made once when its tracker estimates no attitude bias (the
  /// frame is then the same at every state).
  bool has_frame = false;
  TargetLocator::AttitudeFrame frame;
};

struct Layout {
  std::vector<TrackerBlock> trackers;
  std::vector<TargetBlock> targets;
  std::vector<SightingBlock> sightings;
  Eigen::Index parameters = 0;        ///< P
  std::vector<std::string> warnings;  ///< NetworkSolution::warnings
};

/// The state: scaled tracker parameters, target positions (at the reference stamp for a
/// constant-velocity target) and velocities (ECEF m/s; zero for the others).
struct State {
  Eigen::VectorXd a;
  std::vector<Eigen::Vector3d> x;
  std::vector<Eigen::Vector3d> v;
};

/// A target's position (ECEF, m) at a sighting: x + v dt.
inline Eigen::Vector3d PositionAt(const State& state, const SightingBlock& sighting) {
  const std::size_t j = static_cast<std::size_t>(sighting.target);
  return state.x[j] + sighting.dt_s * state.v[j];
}

/// A target block's matrices and vectors: 3 or 6 rows, never on the heap.
using TargetMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
using TargetVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
/// The inverse of a target's (symmetric positive definite) information block.
TargetMatrix InverseOfTarget(const TargetMatrix& v);

/// Blocks from the problem: validates sightings, groups them into targets (epochs for moving
/// ones), whitening at the prior, targets started at the mean of their located sightings.
Result<Layout> BuildLayout(const NetworkProblem& problem, State* start);

/// theta of tracker t (all 14) at scaled coordinates a.
ParamVector TrackerTheta(const TrackerBlock& tracker, const Eigen::VectorXd& a);

/// One locator per tracker, at the state's parameters.
std::vector<TargetLocator> Locators(const Layout& layout, const State& state);

/// A sighting's offset (observer ENU, m) from its tracker's locator, with Jacobians when
/// `jacobians` is not null; uses the sighting's attitude frame when it has one.
Eigen::Vector3d SightingOffset(const SightingBlock& sighting, const TargetLocator& locator,
                               OffsetJacobians* jacobians = nullptr);

/// Whitened residual of every sighting at the state (no Jacobians).
std::vector<Eigen::Vector3d> WhitenedResiduals(const Layout& layout, const State& state);

/// The normal equations at a state with per-sighting weights, targets not yet eliminated:
/// U (P x P, data only), per target V_j (d x d, d = 3 or 6, with a reference's prior), W_j
/// (P x d), gradients.
struct Normal {
  Eigen::MatrixXd u;
  Eigen::VectorXd g_a;
  std::vector<TargetMatrix> v;
  std::vector<Eigen::MatrixXd> w;
  std::vector<TargetVector> g_x;
  double cost = 0.0;  ///< 0.5 * (weighted chi2 + reference priors), tracker prior not included
  std::vector<double> chi2;                     ///< per sighting, unweighted
  std::vector<Eigen::Vector3d> residual_enu_m;  ///< per sighting, observer ENU (m)
  /// Per target, its sightings' share of u (filled only when asked): the target constrains the
  /// trackers by u_by_target[j] - W_j V_j^-1 W_j^T.
  std::vector<Eigen::MatrixXd> u_by_target;
};
Normal BuildNormal(const Layout& layout, const State& state, const std::vector<double>& weights,
                   bool per_target = false);

/// Reduced information of the tracker parameters: U - sum_j W_j V_j^-1 W_j^T (data only).
Eigen::MatrixXd ReducedInformation(const Normal& normal);

/// The gauge: names the directions of `null_basis` (P x g, orthonormal, scaled coordinates) in
/// words; returns one NetworkGauge per column of the (possibly rotated) basis.
std::vector<NetworkGauge> NameGauge(const Layout& layout, const State& state,
                                    const Eigen::MatrixXd& null_basis,
                                    const Eigen::MatrixXd& reduced_information);

/// A sighting's LDS linearity (NetworkTrackerSpec::lds, network_linearity.cpp).
struct LinearityShare {
  double bias_m = 0.0;           ///< range_linearity * range at 1 sigma; 0 when none applies
  bool in_stated_sigma = false;  ///< the stated range sigma includes it (sigma >= bias_m (1-2l))
  bool estimated = false;        ///< the tracker estimates range_scale: the bias is that
};
LinearityShare LinearityOf(const TrackerBlock& tracker, const Observation& o);
/// The range sigma (m) the fit weights a sighting by: the stated one, or the tracker's
/// range_noise_sigma_m (never more than the stated) when its range_scale carries the linearity.
double WeightingRangeSigmaM(const TrackerBlock& tracker, const Observation& o);
/// Per tracker whose stated sigmas leave its (not estimated) linearity out: one warning.
std::vector<std::string> LinearityWarnings(const Layout& layout);

/// What the trackers' LDS linearity biases (NetworkTrackerSpec::lds) change in the
/// covariances: the fit whitened each sighting's share as white noise, but one tracker's
/// sightings share one bias fraction. cov_a is added to the trackers' covariance (scaled
/// coordinates, P x P); cov_x[j] (d x d, as V_j) to target j's beyond what flows through cov_a
/// (its direct part and the cross terms). gain_a: the map from a reduced right-hand side to the
/// tracker step (determined basis B: B (B^T R B + I)^-1 B^T). Zero when no tracker states a
/// linearity.
struct SystematicCorrection {
  Eigen::MatrixXd cov_a;
  std::vector<TargetMatrix> cov_x;
};
SystematicCorrection LinearityCorrection(const Layout& layout, const State& state,
                                         const Normal& normal, const Eigen::MatrixXd& gain_a,
                                         const std::vector<double>& weights);

/// Fills the solution from the final state: covariances (determined part from the final
/// information, held part at the prior), per-tracker summaries, targets, sighting fits.
void FillSolution(const Layout& layout, const State& state, const Eigen::MatrixXd& determined,
                  const Eigen::MatrixXd& held, const std::vector<double>& weights,
                  const std::vector<double>& start_chi2, double threshold,
                  NetworkSolution* solution);

}  // namespace ldst::network
