// The network estimator's reports for people (network_estimator.hpp).

#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "estimation/network_estimator.hpp"

namespace ldst {

std::string NetworkObservability::ToString() const {
  std::ostringstream out;
  out << "rank " << rank << " of " << parameters << " tracker parameters, condition number "
      << fmt::format("{:.3g}", condition_number);
  if (undetermined.empty()) out << "; no undetermined direction";
  for (const NetworkGauge& g : undetermined)
    out << "\n  undetermined, held at prior: " << g.description << " (information "
        << fmt::format("{:.3g}", g.singular_value) << " in prior-sigma units)";
  return out.str();
}

std::string NetworkSolution::Report() const {
  std::ostringstream out;
  out << "network calibration: " << TerminationName(termination) << " after " << iterations
      << " iteration(s); " << message << "\n";
  if (!status.ok()) {
    out << "status: " << status.ToString() << "\n";
    return out.str();
  }
  for (const std::string& w : warnings) out << "warning: " << w << "\n";
  out << "cost " << fmt::format("{:.6g}", initial_cost) << " -> "
      << fmt::format("{:.6g}", final_cost) << " over " << sightings.size() << " sighting(s), "
      << targets.size() << " target(s)\n";
  out << "observability: " << observability.ToString() << "\n";
  for (const NetworkTrackerSolution& t : trackers)
    out << "\ntracker " << t.tracker_id << ":\n" << t.summary.Report();
  out << "\noutliers: " << outliers.size() << "\n";
  for (const NetworkSightingFit& fit : sightings)
    if (fit.outlier)
      out << fmt::format("  sighting {} (tracker {}, target {}, stamp_s {:.3f}): chi2 {:.1f}\n",
                         fit.source_index, fit.tracker_id, fit.target_id, fit.stamp_s, fit.chi2);
  out << "targets that constrain nothing (seen by one tracker from one place): "
      << unconstraining_targets.size() << "\n";
  for (const std::string& id : unconstraining_targets) out << "  " << id << "\n";
  out << "\ntargets:\n";
  for (const NetworkTargetEstimate& t : targets) {
    const Eigen::Vector3d sigma = t.covariance_enu_m2.diagonal().cwiseMax(0.0).cwiseSqrt();
    out << fmt::format(
        "  {}{}{}: lat {:.8f} lon {:.8f} h {:.3f} m, sigma ENU {:.3f} {:.3f} {:.3f} m, {} "
        "sighting(s) by {} tracker(s)\n",
        t.is_reference ? "reference " : "", t.target_id,
        t.epoch != 0 ? fmt::format("@{}", t.epoch) : "", t.geodetic.lat_deg, t.geodetic.lon_deg,
        t.geodetic.height_m, sigma(0), sigma(1), sigma(2), t.sightings, t.trackers);
    if (!t.constant_velocity) continue;
    const Eigen::Vector3d v = t.velocity_enu_mps;
    const Eigen::Vector3d v_sigma =
        t.velocity_covariance_enu_m2ps2.diagonal().cwiseMax(0.0).cwiseSqrt();
    out << fmt::format(
        "    constant velocity, position above at stamp_s {:.3f}: velocity ENU {:.3f} {:.3f} "
        "{:.3f} m/s, sigma {:.3f} {:.3f} {:.3f} m/s\n",
        t.stamp_s, v(0), v(1), v(2), v_sigma(0), v_sigma(1), v_sigma(2));
  }
  return out.str();
}

}  // namespace ldst
