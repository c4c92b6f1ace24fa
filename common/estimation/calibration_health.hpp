#pragma once
// Calibration health: does a tracker's current calibration still fit its live sightings of known
// points? A knocked mount (the LDS turned against the INS) moves every position the calibration
// makes; this test sees it in the residuals of sightings of points whose position is known.
//
// Each sighting of a known point gives a residual r_i (observer ENU, m): the point as the current
// calibration positions it, minus the point's known position. Under "the calibration is right"
// r_i is zero-mean with covariance
//   R_i            the sighting's own sensor noise (GNSS, INS attitude, LDS), independent
//                  between sightings
//   + J_i P J_j^T  the calibration's own error: P its 14x14 covariance, J_i = d r_i / d params,
//                  shared by all sightings (cross terms between sightings i and j)
//   + C_p          the known point's position error (survey sigma^2 I for a reference point;
//                  the estimated position's covariance for an associated common target),
//                  shared by every sighting of the same point
// Over a sliding window of the last n sightings, the stacked residual r (3n) with that full
// covariance S gives T = r^T S^-1 r, chi-square with 3n degrees of freedom when the calibration
// is right. The test flags the tracker when T exceeds the chi-square upper quantile of the
// configured false-alarm probability, tested after every sighting (also before the window is
// full, with the dof of what it holds). The flag stays until a new calibration becomes current
// (Reset): a knocked mount does not mend itself, and a flag that cleared on its own would hide it.
//
// Inputs are HealthSightings, not reference sightings, so that any sighting of a point of known
// position feeds it: ReferenceHealthSighting makes one from a reference sighting; an associated
// common target (a network solve's target with its covariance) makes one with its point_id and
// point_covariance_m2. Pure logic: no bus, no clock, no I/O.

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "base/result.hpp"
#include "estimation/sighting.hpp"
#include "model/parameters.hpp"
#include "model/positioning.hpp"

namespace ldst {

/// One live sighting of a point of known position, as the health test sees it.
struct HealthSighting {
  std::int64_t stamp_ns = 0;  ///< the sighting's time, UTC ns
  /// The known point: sightings with the same point_id share point_covariance_m2 (their point's
  /// position error). Reference points: "reference:<reference_id>".
  std::string point_id;
  Eigen::Vector3d residual_enu_m = Eigen::Vector3d::Zero();       ///< positioned minus known, m
  Eigen::Matrix3d noise_covariance_m2 = Eigen::Matrix3d::Zero();  ///< R_i, sensor noise, m^2
  Eigen::Matrix3d point_covariance_m2 = Eigen::Matrix3d::Zero();  ///< C_p, m^2
  ParamJacobian d_params = ParamJacobian::Zero();  ///< J_i, d residual / d parameters
};

/// The HealthSighting of a reference sighting under a calibration: the residual and Jacobian of
/// EvaluateSighting, its sensor noise as R_i and the survey sigma^2 I as C_p.
HealthSighting ReferenceHealthSighting(const ReferenceSighting& sighting,
                                       const TargetLocator& locator);

struct HealthOptions {
  /// Sightings in the sliding window, [1, 64]. Five: a 0.25 deg knock must be flagged within
  /// five sightings, and a longer window dilutes a new offset with the older, clean sightings.
  int window = 5;
  /// Probability that one test of a right calibration flags it, (0, 0.01]. At one sighting per
  /// second, 1e-7 is one false alarm in about 2800 hours (tests/bench/health_bench.cpp measures
  /// it).
  double false_alarm_probability = 1e-7;
};
/// InvalidArgument naming the member ("window", "false_alarm_probability") when out of range.
Status ValidateHealthOptions(const HealthOptions& options);

/// What one sighting's test found.
struct HealthVerdict {
  bool tested = false;           ///< false: the window's covariance was not positive definite
  int sightings = 0;             ///< in the window, this one included
  int dof = 0;                   ///< 3 * sightings
  double statistic = 0.0;        ///< T = r^T S^-1 r over the window
  double threshold = 0.0;        ///< chi-square upper quantile at false_alarm_probability, dof
  double mean_residual_m = 0.0;  ///< |mean of the window's residuals|, m (for people)
  bool alarm = false;    ///< this sighting raised the flag (T > threshold, not flagged before)
  bool flagged = false;  ///< the flag is up (raised by this or an earlier sighting)
};

/// One tracker's test. Not thread-safe.
class CalibrationHealthTest {
 public:
  /// InvalidArgument for bad options (ValidateHealthOptions).
  static Result<CalibrationHealthTest> Create(const HealthOptions& options);

  /// A new calibration is current: its covariance P (14x14, parameters not estimated 0); the
  /// window is emptied and the flag lowered.
  void Reset(const ParamMatrix& calibration_covariance);

  /// Adds a sighting to the window (dropping the oldest past `window`) and tests the window.
  /// InvalidArgument (nothing added) for a non-finite residual, covariance or Jacobian.
  Result<HealthVerdict> Add(const HealthSighting& sighting);

  bool flagged() const { return flagged_; }
  /// The verdict that raised the flag (meaningful while flagged()).
  const HealthVerdict& alarm_verdict() const { return alarm_verdict_; }
  const HealthOptions& options() const { return options_; }

 private:
  explicit CalibrationHealthTest(const HealthOptions& options);
  HealthOptions options_;
  ParamMatrix calibration_covariance_ = ParamMatrix::Zero();
  std::vector<double> thresholds_;  ///< [n - 1]: the threshold for n sightings (3n dof)
  std::deque<HealthSighting> window_;
  bool flagged_ = false;
  HealthVerdict alarm_verdict_;
};

}  // namespace ldst
