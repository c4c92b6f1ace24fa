#pragma once
// The SVG figures of `ldst network-reproduce` (common/plot; byte-identical for the same runs):
//   network_error_per_tracker.svg  error at 1 km per tracker, total (left) and calibration-only
//                                  (right): before / network / network + range scale /
//                                  reference (2 surveyed points) / sensor floor
//   network_error_vs_targets.svg   calibration-only error vs the number of common targets, the
//                                  1- and 2-point reference calibrations as lines
//   network_gauge.svg              the gauge cases: error along and across the trk-a–trk-b
//                                  baseline, and the rank
//   network_nees.svg               running mean of the run-level NEES of the tracker parameters
//                                  and the target positions, their bootstrap 95 % intervals

#include <string>
#include <vector>

#include "network_reproduce_cases.hpp"
#include "plot/plot.hpp"

namespace ldst::cli {

plot::Figure PerTrackerFigure(const HeadlineCase& h);
plot::Figure TargetSweepFigure(const TargetSweepCase& c);
plot::Figure GaugeFigure(const std::vector<GaugeCase>& cases);
plot::Figure NeesFigurePlot(const NeesCase& c);

}  // namespace ldst::cli
