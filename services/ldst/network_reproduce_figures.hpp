#pragma once
// The SVG figures of `ldst network-reproduce` (common/plot; byte-identical for the same runs):
//   network_error_per_tracker.svg  error at 1 km per tracker: before / network / reference
//                                  (2 surveyed points) / sensor floor
//   network_error_vs_targets.svg   error after calibration vs the number of common targets, the
//                                  1- and 2-point reference calibrations and the floor as lines
//   network_gauge.svg              the gauge cases: error along and across the trk-a–trk-b
//                                  baseline, and the rank
//   network_nees.svg               running mean NEES of the tracker parameters and the target
//                                  positions with their 95 % bands

#include <string>
#include <vector>

#include "network_reproduce_cases.hpp"
#include "plot/plot.hpp"

namespace ldst::cli {

plot::Figure PerTrackerFigure(const HeadlineCase& h);
plot::Figure TargetSweepFigure(const TargetSweepCase& c);
plot::Figure GaugeFigure(const std::vector<GaugeCase>& cases);
plot::Figure NeesFigurePlot(const HeadlineCase& h);

}  // namespace ldst::cli
