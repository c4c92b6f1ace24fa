#pragma once
// Scenario files for `ldst simulate --scenario FILE`: JSON, every member optional (defaults are
// the paper's scenario without errors). Angles in degrees in the file, as the names say:
//   {"name": "...", "tracker_id": "t1",
//    "observer": {"lat_deg": 45, "lon_deg": 120, "height_m": 50}, "roll_deg": 0,
//    "duration_s": 100, "target_rate_hz": 10, "reference_rate_hz": 1,
//    "target": {"target_id": "T1", "azimuth_mean_deg": 30, "azimuth_amplitude_deg": 7,
//               "azimuth_period_s": 7, "elevation_mean_deg": 2, "elevation_amplitude_deg": 1,
//               "elevation_period_s": 7, "range_start_m": 1, "range_end_m": 1000},
//    "references": [{"reference_id": "R1", "range_m": 300, "azimuth_deg": 20,
//                    "elevation_deg": 1, "sigma_m": 0, "common_target": false}],
//      ("common_target": true makes the point an unsurveyed common target: sighted as
//       target_id = reference_id with OBS_COMMON_TARGET, not listed in the catalog)
//    "errors": {"psi_e_rad": {"constant": 0.0017, "amplitude": 0, "period_s": 0,
//                             "phase_rad": 0, "random_walk_psd": 0}, "alpha_rad": 0.001, ...},
//    "noise": {"gnss_sigma_m": 0.2, "range_sigma_m": 0.005, "range_linearity": 0.0015,
//              "linearity_threshold_m": 300, "heading_sigma_rad": 0, ...}}
// An error may be a number (a constant) or an object. Unknown members are errors.

#include "base/result.hpp"
#include "io/json.hpp"
#include "sim/scenario.hpp"

namespace ldst::cli {

Result<sim::Scenario> ScenarioFromJson(const io::JsonValue& json);

/// "paper:N" or a path to a scenario file.
Result<sim::Scenario> LoadScenario(const std::string& spec);

}  // namespace ldst::cli
