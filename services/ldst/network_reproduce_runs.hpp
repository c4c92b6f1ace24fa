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

/// A scenario of the family, simulated and solved with the paper model per tracker (its LDS
/// linearity bound passed to the estimator as NetworkTrackerSpec::range_linearity).
struct NetworkRun {
  sim::NetworkScenario scenario;
  sim::SimulatedRun run;
  NetworkSolution solution;
};
/// InvalidArgument / FailedPrecondition from the scenario or the simulator; an unusable solution
/// (NetworkSolution::IsSolutionUsable false) is FailedPrecondition naming the seed.
Result<NetworkRun> SolveNetworkFamily(const sim::NetworkFamily& family, std::uint64_t seed);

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

/// Mean position error (m) of fresh simulated sightings by `tracker` at 1000 m, one per azimuth
/// at elevation 1 deg, positioned with corrections `theta`; NaN if a sighting cannot be made.
double ErrorAt1KmM(const sim::NetworkTrackerSim& tracker, const ParamVector& theta,
                   const std::vector<double>& azimuths_deg, std::uint64_t seed);

/// The true values of the paper model's unknowns: psi_u absorbs gamma (docs/model.md 11.6).
ParamVector PaperTruth(const ParamVector& errors);

/// NEES of tracker t's estimated parameters (dimension: its estimated set) against the truth.
double TrackerNees(const NetworkRun& r, std::size_t t);
/// NEES (3 dof) of the estimated target positions[j] against the scenario's true position; NaN
/// when the target is not in the scenario.
double TargetNees(const NetworkRun& r, std::size_t j);

}  // namespace ldst::cli
