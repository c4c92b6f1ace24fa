#pragma once
// Simulation scenarios: the paper's 13 conditions (docs/model.md section 6) and arbitrary
// geometry. Everything a run needs is in a Scenario; a run is reproducible from (scenario, seed).
//
// Frames: reference and target directions are azimuth (clockwise from true north) and elevation
// in the observer's ENU. Error signals use the parameters.hpp meaning and units.

#include <array>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "geodesy/geodesy.hpp"
#include "model/parameters.hpp"

namespace ldst::sim {

/// One error parameter over time: constant + amplitude * sin(2 pi t / period + phase), plus a
/// random walk of the given power spectral density (unit^2/s), sampled at the sighting times.
struct ErrorSignal {
  double constant = 0.0;
  double amplitude = 0.0;
  double period_s = 0.0;  ///< 0: no sinusoid
  double phase_rad = 0.0;
  double random_walk_psd = 0.0;
};

/// A reference point placed by range and direction from the observer.
struct ReferenceSpec {
  std::string reference_id;
  double range_m = 300.0;
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
  double sigma_m = 0.0;  ///< survey 1-sigma per axis (the truth is exact; this is what is told)
  /// An unsurveyed common target instead (network calibration): sighted on the same schedule,
  /// but its observations carry target_id = reference_id and common_target, not reference_id,
  /// and the run's reference catalog does not list it.
  bool common_target = false;
};

/// The paper's target swing: heading and elevation sinusoids, range growing linearly.
struct TargetTrack {
  std::string target_id = "T1";
  double azimuth_mean_deg = 30.0, azimuth_amplitude_deg = 7.0, azimuth_period_s = 7.0;
  double elevation_mean_deg = 2.0, elevation_amplitude_deg = 1.0, elevation_period_s = 7.0;
  double range_start_m = 1.0, range_end_m = 1000.0;
};

/// Sensor noise.
struct NoiseSpec {
  double gnss_sigma_m = 0.2;             ///< observer position, per ENU axis, white
  double range_sigma_m = 0.005;          ///< LDS white noise
  double range_linearity = 0.0015;       ///< LDS linearity error: + linearity * range ...
  double linearity_threshold_m = 300.0;  ///< ... beyond this range
  double heading_sigma_rad = 0.0, pitch_sigma_rad = 0.0, roll_sigma_rad = 0.0;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string tracker_id = "tracker-1";
  geo::Geodetic observer{45.0, 120.0, 50.0};
  double roll_deg = 0.0;  ///< platform roll held during the run
  double duration_s = 100.0;
  double target_rate_hz = 10.0;    ///< target sightings per second (0: none)
  double reference_rate_hz = 1.0;  ///< sightings of each reference per second (0: none)
  TargetTrack target;
  std::vector<ReferenceSpec> references;
  std::array<ErrorSignal, kParamCount> errors{};  ///< indexed by Index(Param)
  NoiseSpec noise;

  bool IsValid(std::string* error) const;
};

/// The paper's condition 1..13; InvalidArgument otherwise. Reference bearings (not given by the
/// paper): R1 at azimuth 20 deg, elevation +1 deg; R2 at azimuth 110 deg, elevation -0.5 deg.
Result<Scenario> PaperScenario(int condition);

/// The true error parameters at time t_s, without the random-walk part.
ParamVector DeterministicErrorsAt(const Scenario& scenario, double t_s);

}  // namespace ldst::sim
