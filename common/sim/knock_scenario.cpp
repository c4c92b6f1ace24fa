#include "sim/knock_scenario.hpp"

#include <cmath>
#include <utility>

#include "sim/simulator.hpp"

namespace ldst::sim {

KnockSettings DefaultKnockSettings(Param angle, double knock_deg) {
  KnockSettings k;
  k.base = PaperScenario(12).value();
  k.base.name = "knock";
  k.base.description = "calibration health: a knocked LDS mount";
  k.base.target_rate_hz = 0.0;
  k.base.reference_rate_hz = 0.5;
  for (ReferenceSpec& r : k.base.references) r.sigma_m = 0.02;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  k.base.noise.heading_sigma_rad = 0.03 * kDeg;
  k.base.noise.pitch_sigma_rad = 0.01 * kDeg;
  k.base.noise.roll_sigma_rad = 0.01 * kDeg;
  k.knock(Index(angle)) = knock_deg * kDeg;
  return k;
}

namespace {

// One phase: the base scenario for `duration_s` with `extra` added to its constant errors, its
// stamps shifted by `start_s`.
Result<SimulatedRun> Phase(const KnockSettings& k, double start_s, double duration_s,
                           const ParamVector& extra, std::uint64_t seed) {
  Scenario s = k.base;
  s.duration_s = duration_s;
  for (int i = 0; i < kParamCount; ++i) s.errors[static_cast<std::size_t>(i)].constant += extra(i);
  Result<SimulatedRun> run = Simulate(s, seed);
  if (!run.ok()) return run;
  for (Observation& o : run->observations) o.stamp_s += start_s;
  return run;
}

}  // namespace

Result<KnockRun> SimulateKnock(const KnockSettings& k, std::uint64_t seed) {
  if (!(k.calibration_s > 0.0) || !(k.before_s >= 0.0) || !(k.after_s >= 0.0))
    return InvalidArgument("knock durations: calibration_s must be > 0, before_s and after_s >= 0");
  KnockRun out;
  // Three independent noise streams from one seed (seed, seed + 1, seed + 2 would overlap the
  // next run's; these are spread apart).
  const std::uint64_t stream = seed * 3;
  Result<SimulatedRun> calibration = Phase(k, 0.0, k.calibration_s, ParamVector::Zero(), stream);
  if (!calibration.ok()) return calibration.status();
  out.calibration = std::move(calibration->observations);
  out.references = std::move(calibration->references);
  if (k.before_s > 0.0) {
    Result<SimulatedRun> before =
        Phase(k, k.calibration_s, k.before_s, ParamVector::Zero(), stream + 1);
    if (!before.ok()) return before.status();
    out.live = std::move(before->observations);
  }
  out.knock_index = out.live.size();
  if (k.after_s > 0.0) {
    Result<SimulatedRun> after =
        Phase(k, k.calibration_s + k.before_s, k.after_s, k.knock, stream + 2);
    if (!after.ok()) return after.status();
    for (Observation& o : after->observations) out.live.push_back(std::move(o));
  }
  return out;
}

}  // namespace ldst::sim
