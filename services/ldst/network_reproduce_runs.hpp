#pragma once
// The Monte Carlo pieces of `ldst network-reproduce` (network_reproduce.hpp): one network
// scenario solved, a reference-point calibration of the same trackers, the error at 1 km of a
// tracker with a set of corrections, and the NEES of one estimate against the truth.
//
// Frames and units: positions ECEF (m); tracker parameters in parameters.hpp units (rad); the
// azimuths of the 1 km probe sightings in degrees clockwise from north at the tracker.

#include <cstdint>
#include <vector>

#include "base/result.hpp"
#include "estimation/network_estimator.hpp"
#include "model/parameters.hpp"
#include "sim/network_scenario.hpp"

namespace ldst::cli {

/// Faults planted in a solved run to show that the checks fail when they should (the
/// --plant-* flags of `ldst network-reproduce`); 1 = none.
struct PlantedFaults {
  double covariance_factor = 1.0;  ///< every network covariance (trackers, targets) times this
  /// every network tracker estimate moved to truth + factor * (estimate - truth): a calibration
  /// `factor` times worse
  double calibration_factor = 1.0;
};

/// A scenario of the family, simulated and solved per tracker with the paper model and, with
/// `range_scale`, each tracker's range scale (the network default; its LDS linearity bound
/// passed to the estimator as NetworkTrackerSpec::lds either way).
struct NetworkRun {
  sim::NetworkScenario scenario;
  sim::SimulatedRun run;
  NetworkSolution solution;
};
/// InvalidArgument / FailedPrecondition from the scenario or the simulator; an unusable solution
/// (NetworkSolution::IsSolutionUsable false) is FailedPrecondition naming the seed. `plant` is
/// applied to the solution before it is returned.
Result<NetworkRun> SolveNetworkFamily(const sim::NetworkFamily& family, std::uint64_t seed,
                                      bool range_scale = true, const PlantedFaults& plant = {});

/// Reference-point calibration of the family's 3 trackers: each tracker alone (batch estimator,
/// paper model) on `surveyed` surveyed points (1..4), `sightings_per_tracker` sightings each
/// split evenly over the points. One corrections vector per tracker, in tracker order.
Result<std::vector<ParamVector>> ReferenceCalibration(int surveyed, int sightings_per_tracker,
                                                      std::uint64_t seed);

/// The probe azimuths (deg): all round (0, 45, ..., 315), along the trk-a–trk-b baseline (90,
/// 270) and across it (0, 180).
std::vector<double> AllRoundAzimuthsDeg();
std::vector<double> AlongBaselineAzimuthsDeg();
std::vector<double> AcrossBaselineAzimuthsDeg();

/// Errors at 1 km (m), means over fresh simulated sightings by a tracker at 1000 m, one per
/// azimuth at elevation 1 deg: `total`, the sighting positioned with the corrections against
/// the true point (GNSS noise and LDS linearity included); `calibration`, the same reading
/// positioned with the corrections against it positioned with the true values of what they
/// estimate (CalibrationTruth): the calibration's own error, |X(theta_hat) - X(theta_true)|.
/// NaN if a sighting cannot be made.
struct ProbeError {
  double total_m = 0.0;
  double calibration_m = 0.0;
};
ProbeError ErrorsAt1KmM(const sim::NetworkTrackerSim& tracker, const ParamVector& theta,
                        const ParamVector& theta_true, const std::vector<double>& azimuths_deg,
                        std::uint64_t seed);

/// The true values of the paper model's unknowns: psi_u absorbs gamma (docs/model.md 11.6); the
/// range scale is the LDS's linearity (it acts as one beyond its threshold, 300 m).
ParamVector PaperTruth(const sim::NetworkTrackerSim& tracker);
/// The truth a calibration is measured against: PaperTruth, with range_scale 0 when the
/// calibration does not estimate it (the linearity is then part of the floor, not of it).
ParamVector CalibrationTruth(const sim::NetworkTrackerSim& tracker, bool estimates_range_scale);

/// NEES of tracker t's estimated parameters (dimension: its estimated set) against the truth.
double TrackerNees(const NetworkRun& r, std::size_t t);
/// NEES (3 dof) of the estimated target positions[j] against the scenario's true position; NaN
/// when the target is not in the scenario.
double TargetNees(const NetworkRun& r, std::size_t j);

}  // namespace ldst::cli
