#include "sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "geodesy/rotation.hpp"
#include "model/pointing.hpp"

namespace ldst::sim {
namespace {

constexpr double kDeg = geo::kPi / 180.0;

struct Event {
  double stamp_s;
  int reference_index;  // -1 for the target
};

Eigen::Vector3d DirectionEnu(double azimuth_deg, double elevation_deg) {
  return geo::BeamDirectionEnu({azimuth_deg * kDeg, elevation_deg * kDeg, 0.0});
}

double TargetRangeM(const Scenario& s, double t) {
  const TargetTrack& track = s.target;
  return track.range_start_m + (track.range_end_m - track.range_start_m) * (t / s.duration_s);
}

Eigen::Vector3d TargetOffsetEnu(const Scenario& s, double t) {
  const TargetTrack& track = s.target;
  const double az =
      track.azimuth_mean_deg +
      (track.azimuth_period_s > 0
           ? track.azimuth_amplitude_deg * std::sin(2 * geo::kPi * t / track.azimuth_period_s)
           : 0.0);
  const double el =
      track.elevation_mean_deg +
      (track.elevation_period_s > 0
           ? track.elevation_amplitude_deg * std::sin(2 * geo::kPi * t / track.elevation_period_s)
           : 0.0);
  return TargetRangeM(s, t) * DirectionEnu(az, el);
}

std::vector<Event> Schedule(const Scenario& s) {
  std::vector<Event> events;
  if (s.target_rate_hz > 0) {
    const auto n = static_cast<long>(std::floor(s.duration_s * s.target_rate_hz + 1e-9));
    for (long k = 1; k <= n; ++k) events.push_back({static_cast<double>(k) / s.target_rate_hz, -1});
  }
  if (s.reference_rate_hz > 0) {
    const double period = 1.0 / s.reference_rate_hz;
    for (long k = 0; static_cast<double>(k) * period < s.duration_s; ++k) {
      const double epoch = static_cast<double>(k) * period;
      for (std::size_t r = 0; r < s.references.size(); ++r) {
        // Sighted in turn, 20 ms apart, between target samples.
        const double t = epoch + 0.03 + 0.02 * static_cast<double>(r);
        if (t <= s.duration_s) events.push_back({t, static_cast<int>(r)});
      }
    }
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.stamp_s < b.stamp_s; });
  return events;
}

}  // namespace

Status SimulateSighting(const SightingInput& in, NoiseSource& noise, Observation* observation,
                        TruthRow* truth) {
  const ParamVector& errors = in.errors;
  const geo::Installation installation{errors(Index(Param::kAlpha)), errors(Index(Param::kBeta)),
                                       errors(Index(Param::kGamma))};
  const Eigen::Vector3d lever = errors.segment<3>(Index(Param::kLeverX));
  Result<Pointing> pointing = PointAt(in.offset_enu_m, in.roll_rad, installation, lever);
  if (!pointing.ok()) return pointing.status();

  // INS/GPS attitude reading: EnuFromBody(reading - delta) = Exp(psi) * n_R_m.
  const Eigen::Matrix3d tilted = geo::ExpSo3(errors.segment<3>(Index(Param::kPsiE))) *
                                 geo::EnuFromBodyRotation(pointing->attitude);
  Attitude reading = geo::AttitudeFromRotation(tilted);
  reading.heading_rad =
      geo::WrapHeadingRad(reading.heading_rad + errors(Index(Param::kDeltaHeading)) +
                          in.noise.heading_sigma_rad * noise.Normal());
  reading.pitch_rad +=
      errors(Index(Param::kDeltaPitch)) + in.noise.pitch_sigma_rad * noise.Normal();
  reading.roll_rad += errors(Index(Param::kDeltaRoll)) + in.noise.roll_sigma_rad * noise.Normal();

  const double d = pointing->range_m;
  const bool beyond =
      (in.specified_range_m > 0.0 ? in.specified_range_m : d) > in.noise.linearity_threshold_m;
  double range_reading = (1.0 + errors(Index(Param::kRangeScale))) * d +
                         errors(Index(Param::kRangeBias)) + in.noise.range_sigma_m * noise.Normal();
  if (beyond) range_reading += in.noise.range_linearity * d;

  const Eigen::Vector3d gnss_error(noise.Normal(), noise.Normal(), noise.Normal());
  const geo::LocalEnu observer_frame(in.observer);
  Observation& o = *observation;
  o = Observation{};
  o.stamp_s = in.stamp_s;
  o.tracker_id = in.tracker_id;
  o.observer = observer_frame.GeodeticFromEnu(in.noise.gnss_sigma_m * gnss_error);
  o.attitude = reading;
  o.range_m = range_reading;
  o.sigma.position_m = in.noise.gnss_sigma_m;
  o.sigma.heading_rad = in.noise.heading_sigma_rad;
  o.sigma.pitch_rad = in.noise.pitch_sigma_rad;
  o.sigma.roll_rad = in.noise.roll_sigma_rad;
  // The LDS's stated accuracy: its noise, and its linearity spec where it applies.
  o.sigma.range_m = std::hypot(in.noise.range_sigma_m, beyond ? in.noise.range_linearity * d : 0.0);

  TruthRow& t = *truth;
  t = TruthRow{};
  t.stamp_s = in.stamp_s;
  t.tracker_id = in.tracker_id;
  t.point = observer_frame.GeodeticFromEnu(in.offset_enu_m);
  t.point_ecef_m = observer_frame.EcefFromEnu(in.offset_enu_m);
  t.observer = in.observer;
  t.attitude = pointing->attitude;
  t.range_m = d;
  t.errors = errors;
  return Status::Ok();
}

Result<SimulatedRun> Simulate(const Scenario& s, std::uint64_t seed) {
  std::string error;
  if (!s.IsValid(&error)) return InvalidArgument("scenario " + s.name + ": " + error);
  NoiseSource noise(seed);

  const geo::LocalEnu observer_frame(s.observer);
  SimulatedRun run;
  std::vector<Eigen::Vector3d> reference_offsets;
  for (const ReferenceSpec& r : s.references) {
    const Eigen::Vector3d offset = r.range_m * DirectionEnu(r.azimuth_deg, r.elevation_deg);
    reference_offsets.push_back(offset);
    if (!r.common_target)
      run.references.push_back({r.reference_id, observer_frame.GeodeticFromEnu(offset), r.sigma_m});
  }

  ParamVector random_walk = ParamVector::Zero();
  double last_t = 0.0;
  for (const Event& event : Schedule(s)) {
    const double t = event.stamp_s;
    const double dt = t - last_t;
    last_t = t;
    for (int i = 0; i < kParamCount; ++i) {
      const double psd = s.errors[static_cast<std::size_t>(i)].random_walk_psd;
      if (psd > 0.0) random_walk(i) += std::sqrt(psd * dt) * noise.Normal();
    }
    const ParamVector errors = DeterministicErrorsAt(s, t) + random_walk;
    const bool is_target = event.reference_index < 0;
    const Eigen::Vector3d offset =
        is_target ? TargetOffsetEnu(s, t)
                  : reference_offsets[static_cast<std::size_t>(event.reference_index)];

    Observation o;
    TruthRow truth;
    // Beyond the linearity threshold or not is decided on the range the scenario specifies
    // (a reference's range_m, the target track's range at t), not on PointAt's d, which differs
    // from it by round-off: a reference specified at exactly 300 m is never beyond 300 m.
    const double specified_range_m =
        is_target ? TargetRangeM(s, t)
                  : s.references[static_cast<std::size_t>(event.reference_index)].range_m;
    const SightingInput input{t,      s.tracker_id, s.observer, s.roll_deg * kDeg,
                              errors, s.noise,      offset,     specified_range_m};
    if (Status made = SimulateSighting(input, noise, &o, &truth); !made.ok()) return made;
    if (is_target) {
      o.target_id = s.target.target_id;
      truth.target_id = s.target.target_id;
    } else if (const ReferenceSpec& spec =
                   s.references[static_cast<std::size_t>(event.reference_index)];
               spec.common_target) {
      o.target_id = spec.reference_id;
      o.common_target = true;
      truth.target_id = spec.reference_id;
    } else {
      o.reference_id = spec.reference_id;
      truth.reference_id = spec.reference_id;
    }
    run.observations.push_back(std::move(o));
    run.truth.push_back(std::move(truth));
  }
  return run;
}

}  // namespace ldst::sim
