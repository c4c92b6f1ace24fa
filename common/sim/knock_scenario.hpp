#pragma once
// A knocked mount (issue 24, calibration health): one tracker sights its reference points in a
// calibration session, then live, undisturbed, then after its LDS was knocked (the installation
// angles change by a step). The calibration health benchmark (tests/bench/health_bench.cpp), its
// unit test and the service's integration test all run these settings. A run is reproducible
// from (settings, seed).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "base/result.hpp"
#include "model/observation.hpp"
#include "model/parameters.hpp"
#include "sim/scenario.hpp"

namespace ldst::sim {

struct KnockSettings {
  /// Geometry, noise and the true errors before the knock; its duration_s is ignored and its
  /// target sightings are off (only reference sightings are made).
  Scenario base;
  double calibration_s = 120.0;             ///< the calibration session, s
  double before_s = 60.0;                   ///< live sightings before the knock, s
  double after_s = 30.0;                    ///< live sightings after it, s
  ParamVector knock = ParamVector::Zero();  ///< added to the true errors at the knock
};

/// The benchmark's settings: paper condition 12's geometry and errors (R1 at 300 m, R2 at 280 m,
/// tracker errors 0.1-0.2 deg), both references sighted every 2 s, 20 ms apart (one sighting a
/// second on average), surveyed to 2 cm; GNSS 0.2 m, LDS 5 mm and 0.15 % beyond 300 m; INS heading
/// noise 0.03 deg, pitch and roll 0.01 deg; a knock of 0.25 deg of the LDS beam direction, in the
/// installation angle `angle` (Param::kAlpha: tipped up; Param::kGamma: swung sideways).
KnockSettings DefaultKnockSettings(Param angle = Param::kAlpha, double knock_deg = 0.25);

struct KnockRun {
  std::vector<Observation> calibration;  ///< the calibration session's sightings, time ordered
  /// Live sightings, time ordered, after the calibration session; [knock_index, end) were made
  /// with the knocked errors.
  std::vector<Observation> live;
  std::size_t knock_index = 0;
  std::vector<ReferencePoint> references;  ///< the catalog
};

/// InvalidArgument for an invalid base scenario or a negative duration; FailedPrecondition when
/// a point cannot be pointed at.
Result<KnockRun> SimulateKnock(const KnockSettings& settings, std::uint64_t seed);

}  // namespace ldst::sim
