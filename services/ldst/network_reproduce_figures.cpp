#include "network_reproduce_figures.hpp"

#include <fmt/format.h>

namespace ldst::cli {
namespace {

plot::Series Line(std::string label, std::vector<double> x, std::vector<double> y,
                  std::string color, bool dashed, bool markers) {
  return {.label = std::move(label),
          .x = std::move(x),
          .y = std::move(y),
          .color = std::move(color),
          .dashed = dashed,
          .markers = markers};
}

std::vector<double> Indices(std::size_t n) {
  std::vector<double> x;
  for (std::size_t i = 0; i < n; ++i) x.push_back(static_cast<double>(i + 1));
  return x;
}

// A horizontal line at y over [x0, x1].
plot::Series Level(std::string label, double x0, double x1, double y, std::string color) {
  return Line(std::move(label), {x0, x1}, {y, y}, std::move(color), true, false);
}

}  // namespace

plot::Figure PerTrackerFigure(const HeadlineCase& h) {
  plot::Figure fig;
  fig.columns = 2;
  auto panel = [&](const char* what, auto member) {
    plot::Axes axes;
    axes.title = fmt::format("{} ({} runs)", what, h.runs);
    axes.x_label = "Tracker (1 = trk-a, 2 = trk-b, 3 = trk-c)";
    axes.y_label = "Error at 1 km, median (m)";
    const std::vector<double> x = Indices(h.network.total_m.size());
    axes.series.push_back(Line("before calibration", x, h.before.*member, "#7f7f7f", false, true));
    axes.series.push_back(
        Line("network, paper model", x, h.network.*member, "#1f77b4", false, true));
    axes.series.push_back(
        Line("network + range scale", x, h.network_scale.*member, "#2ca02c", false, true));
    axes.series.push_back(
        Line(fmt::format("reference calibration, 2 points, {} sightings", h.sightings_per_tracker),
             x, h.reference.*member, "#ff7f0e", false, true));
    axes.series.push_back(
        Line("sensor floor (true parameters)", x, h.floor.*member, "black", true, true));
    axes.x_min = 0.5;
    axes.x_max = 3.5;
    axes.y_min = 0.0;
    return axes;
  };
  fig.title = "3 trackers, 20 common targets, no surveyed point";
  fig.panels.push_back(panel("Total", &PerTrackerErrors::total_m));
  fig.panels.push_back(panel("Calibration only", &PerTrackerErrors::calibration_m));
  fig.panel_width_px = 480;
  return fig;
}

plot::Figure TargetSweepFigure(const TargetSweepCase& c) {
  plot::Axes axes;
  axes.title =
      fmt::format("Calibration-only error vs common targets ({} runs, mean of 3 trackers)", c.runs);
  axes.x_label = "Common targets (5 sightings per tracker each)";
  axes.y_label = "Calibration-only error at 1 km, median (m)";
  std::vector<double> x;
  for (int t : c.targets) x.push_back(t);
  const double x0 = x.front(), x1 = x.back();
  axes.series.push_back(Line("network calibration", x, c.network_m, "#1f77b4", false, true));
  axes.series.push_back(
      Level(fmt::format("reference, 1 surveyed point ({} sightings)", c.reference_sightings), x0,
            x1, c.one_point_m, "#d62728"));
  axes.series.push_back(
      Level(fmt::format("reference, 2 surveyed points ({} sightings)", c.reference_sightings), x0,
            x1, c.two_points_m, "#ff7f0e"));
  axes.y_min = 0.0;
  plot::Figure fig;
  fig.panels.push_back(std::move(axes));
  return fig;
}

plot::Figure GaugeFigure(const std::vector<GaugeCase>& cases) {
  plot::Figure fig;
  fig.columns = 2;
  std::vector<double> along, across, rank, parameters;
  std::string names;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    along.push_back(cases[i].along_m);
    across.push_back(cases[i].across_m);
    rank.push_back(cases[i].rank_min);
    parameters.push_back(cases[i].parameters);
    names += fmt::format("{}{} = {}", i == 0 ? "" : ", ", i + 1, cases[i].name);
  }
  const std::vector<double> x = Indices(cases.size());
  plot::Axes error;
  error.title = "Error at 1 km after network calibration";
  error.x_label = "Case";
  error.y_label = "Median error (m)";
  error.series.push_back(
      Line("along the trk-a - trk-b baseline", x, along, "#1f77b4", false, true));
  error.series.push_back(Line("across the baseline", x, across, "#d62728", false, true));
  error.x_min = 0.5;
  error.x_max = static_cast<double>(cases.size()) + 0.5;
  error.y_min = 0.0;
  plot::Axes ranks;
  ranks.title = "Rank of the tracker parameters";
  ranks.x_label = "Case";
  ranks.y_label = "Directions";
  ranks.series.push_back(Line("determined (rank)", x, rank, "#1f77b4", false, true));
  ranks.series.push_back(Line("parameters", x, parameters, "black", true, true));
  ranks.x_min = error.x_min;
  ranks.x_max = error.x_max;
  ranks.y_min = 0.0;
  ranks.legend_position = plot::LegendPosition::kBottomRight;
  fig.title = "Gauge cases (" + names + ")";
  fig.panels.push_back(std::move(error));
  fig.panels.push_back(std::move(ranks));
  fig.panel_width_px = 480;
  return fig;
}

plot::Figure NeesFigurePlot(const NeesCase& c) {
  plot::Figure fig;
  fig.columns = 2;
  auto panel = [&](const char* title, const std::vector<double>& running,
                   const BootstrapNees& nees) {
    plot::Axes axes;
    axes.title = fmt::format("{}: mean {:.2f}, bootstrap 95 % [{:.2f}, {:.2f}]", title, nees.mean,
                             nees.low, nees.high);
    axes.x_label = "Runs (one run-level mean each)";
    axes.y_label = fmt::format("Mean NEES ({} dof)", nees.dimension);
    const std::vector<double> x = Indices(running.size());
    axes.series.push_back(Line("running mean", x, running, "#1f77b4", false, false));
    axes.series.push_back(
        Level("bootstrap 95 % interval (all runs)", x.front(), x.back(), nees.low, "black"));
    axes.series.push_back(Level("", x.front(), x.back(), nees.high, "black"));
    axes.series.push_back(Level("dimension", x.front(), x.back(), nees.dimension, "#7f7f7f"));
    axes.y_min = 0.0;
    axes.y_max = 2.0 * nees.dimension + 2.0;
    return axes;
  };
  fig.title = fmt::format("NEES, 3 trackers + 20 targets ({} runs)", c.runs);
  fig.panels.push_back(panel("Tracker parameters", c.tracker_running, c.trackers));
  fig.panels.push_back(panel("Target positions", c.target_running, c.targets));
  fig.panel_width_px = 480;
  return fig;
}

}  // namespace ldst::cli
