#include "scenario_json.hpp"

#include <cstdlib>

#include "io/config_reader.hpp"

namespace ldst::cli {

using io::ConfigReader;
using io::JsonValue;

Result<sim::Scenario> ScenarioFromJson(const JsonValue& json) {
  sim::Scenario s;
  s.name = "file";
  ConfigReader top(json, "scenario");
  top.String("name", &s.name)
      .String("description", &s.description)
      .String("tracker_id", &s.tracker_id);
  top.Number("roll_deg", &s.roll_deg).Number("duration_s", &s.duration_s);
  top.Number("target_rate_hz", &s.target_rate_hz).Number("reference_rate_hz", &s.reference_rate_hz);
  if (const JsonValue* o = top.Child("observer")) {
    ConfigReader r(*o, "scenario.observer");
    r.Number("lat_deg", &s.observer.lat_deg)
        .Number("lon_deg", &s.observer.lon_deg)
        .Number("height_m", &s.observer.height_m);
    if (Status st = r.Finish(); !st.ok()) return st;
  }
  if (const JsonValue* t = top.Child("target")) {
    sim::TargetTrack& tr = s.target;
    ConfigReader r(*t, "scenario.target");
    r.String("target_id", &tr.target_id);
    r.Number("azimuth_mean_deg", &tr.azimuth_mean_deg)
        .Number("azimuth_amplitude_deg", &tr.azimuth_amplitude_deg);
    r.Number("azimuth_period_s", &tr.azimuth_period_s)
        .Number("elevation_mean_deg", &tr.elevation_mean_deg);
    r.Number("elevation_amplitude_deg", &tr.elevation_amplitude_deg)
        .Number("elevation_period_s", &tr.elevation_period_s);
    r.Number("range_start_m", &tr.range_start_m).Number("range_end_m", &tr.range_end_m);
    if (Status st = r.Finish(); !st.ok()) return st;
  }
  if (const JsonValue* refs = top.Child("references")) {
    if (!refs->is_array()) return InvalidArgument("scenario.references: expected an array");
    for (std::size_t i = 0; i < refs->size(); ++i) {
      sim::ReferenceSpec spec;
      ConfigReader r((*refs)[i], "scenario.references[" + std::to_string(i) + "]");
      r.String("reference_id", &spec.reference_id).Number("range_m", &spec.range_m);
      r.Number("azimuth_deg", &spec.azimuth_deg)
          .Number("elevation_deg", &spec.elevation_deg)
          .Number("sigma_m", &spec.sigma_m)
          .Bool("common_target", &spec.common_target);
      if (Status st = r.Finish(); !st.ok()) return st;
      s.references.push_back(spec);
    }
  }
  if (const JsonValue* errors = top.Child("errors")) {
    if (!errors->is_object()) return InvalidArgument("scenario.errors: expected an object");
    for (const auto& [key, value] : errors->AsObject()) {
      const auto p = ParamFromName(key);
      if (!p) return InvalidArgument("scenario.errors." + key + ": unknown parameter");
      sim::ErrorSignal& e = s.errors[static_cast<std::size_t>(Index(*p))];
      if (value.is_number()) {
        e.constant = value.AsNumber();
        continue;
      }
      ConfigReader r(value, "scenario.errors." + key);
      r.Number("constant", &e.constant)
          .Number("amplitude", &e.amplitude)
          .Number("period_s", &e.period_s);
      r.Number("phase_rad", &e.phase_rad).Number("random_walk_psd", &e.random_walk_psd);
      if (Status st = r.Finish(); !st.ok()) return st;
    }
  }
  if (const JsonValue* n = top.Child("noise")) {
    sim::NoiseSpec& ns = s.noise;
    ConfigReader r(*n, "scenario.noise");
    r.Number("gnss_sigma_m", &ns.gnss_sigma_m).Number("range_sigma_m", &ns.range_sigma_m);
    r.Number("range_linearity", &ns.range_linearity)
        .Number("linearity_threshold_m", &ns.linearity_threshold_m);
    r.Number("heading_sigma_rad", &ns.heading_sigma_rad)
        .Number("pitch_sigma_rad", &ns.pitch_sigma_rad);
    r.Number("roll_sigma_rad", &ns.roll_sigma_rad);
    if (Status st = r.Finish(); !st.ok()) return st;
  }
  if (Status st = top.Finish(); !st.ok()) return st;
  std::string error;
  if (!s.IsValid(&error)) return InvalidArgument("scenario: " + error);
  return s;
}

Result<sim::Scenario> LoadScenario(const std::string& spec) {
  if (spec.rfind("paper:", 0) == 0) {
    const std::string number = spec.substr(6);
    char* end = nullptr;
    const long condition = std::strtol(number.c_str(), &end, 10);
    if (number.empty() || *end != '\0')
      return InvalidArgument("--scenario " + spec + ": expected paper:1 .. paper:13");
    return sim::PaperScenario(static_cast<int>(condition));
  }
  Result<JsonValue> json = io::ReadJsonFile(spec);
  if (!json.ok()) return json.status();
  return ScenarioFromJson(*json);
}

}  // namespace ldst::cli
