#include "reproduce.hpp"

#include <array>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <tuple>

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include "estimation/batch_estimator.hpp"
#include "estimation/paper_estimator.hpp"
#include "io/csv.hpp"
#include "io/file_io.hpp"
#include "plot/plot.hpp"
#include "reproduce_nees.hpp"
#include "reproduce_runs.hpp"
#include "sim/simulator.hpp"

namespace ldst::cli {
namespace {

using io::JsonValue;
constexpr double kRadToDeg = 180.0 / geo::kPi;

// fmt, not printf: the decimal point does not depend on the locale.
std::string Fixed(double value, int decimals) { return fmt::format("{:.{}f}", value, decimals); }

struct Writer {
  std::string dir;
  std::vector<std::string> files;
  Status Csv(const std::string& name, const io::CsvWriter& csv) {
    files.push_back(name);
    return csv.WriteFile(dir + "/" + name);
  }
  Status Svg(const std::string& name, const plot::Figure& figure) {
    files.push_back(name);
    return plot::WriteSvg(figure, dir + "/" + name);
  }
};

// The pass/fail checks against the paper, in the order they are made.
struct Checks {
  JsonValue list = JsonValue::Array{};
  void Add(const std::string& name, bool pass, const std::string& detail) {
    JsonValue c;
    c.Set("name", name);
    c.Set("pass", pass);
    c.Set("detail", detail);
    list.Push(std::move(c));
  }
};

// The headline errors at 1 km (m, medians) of one calibration condition.
struct Headline {
  double uncalibrated, paper_pair, paper_all, batch, filter, floor;
};

// What the figures yield for the checks, summary.json and summary.md.
struct Findings {
  std::array<double, 5> median_1km{};  // conditions 1-4 (index 0 unused), uncalibrated
  std::vector<Headline> headline = std::vector<Headline>(14);  // conditions 5-13
  JsonValue conditions;                                        // summary.json "conditions"
  JsonValue rms_table;  // conditions 5-13: RMS estimation error per parameter (deg)
};

plot::Series Line(std::string label, std::vector<double> x, std::vector<double> y,
                  std::string color, bool dashed = false, double width = 1.5) {
  plot::Series s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = std::move(color);
  s.dashed = dashed;
  s.stroke_width = width;
  return s;
}

const char* kParamLabels[3] = {"dphi (pitch error)", "dH_gamma (heading error + gamma)",
                               "alpha (installation tip)"};
const char* kParamKeys[3] = {"dphi", "dH_gamma", "alpha"};

// ---- Figure 3: conditions 1-4, uncalibrated error against range ----------------------------

Status WriteFigure3(const std::vector<RangeErrors>& curves, Writer& writer) {
  plot::Figure fig;
  fig.title = "Figure 3: positioning error without calibration";
  fig.columns = 3;
  auto panel = [&](std::string title, const std::vector<int>& which) {
    plot::Axes axes;
    axes.title = std::move(title);
    axes.x_label = "Range (m)";
    axes.y_label = "Positioning error (m)";
    const char* colors[] = {"", "#1f77b4", "#2ca02c", "#ff7f0e", "#d62728"};
    for (int c : which)
      axes.series.push_back(Line("condition " + std::to_string(c),
                                 curves[static_cast<std::size_t>(c)].range_m,
                                 curves[static_cast<std::size_t>(c)].error_m, colors[c]));
    axes.legend_position = plot::LegendPosition::kTopLeft;
    return axes;
  };
  fig.panels = {panel("INS/GPS and LDS errors (condition 1)", {1}),
                panel("installation error (conditions 2, 3)", {2, 3}),
                panel("both (conditions 1, 3, 4)", {1, 3, 4})};
  return writer.Svg("figure3_error_vs_range.svg", fig);
}

Status ReproduceFigure3(const ReproduceOptions& options, Writer& writer, Findings* findings,
                        std::ostream& log) {
  std::vector<RangeErrors> curves(5);
  for (int c = 1; c <= 4; ++c) {
    const sim::Scenario scenario = sim::PaperScenario(c).value();
    std::vector<double> at_1km;
    for (int k = 0; k < options.monte_carlo_runs; ++k) {
      Result<sim::SimulatedRun> run =
          sim::Simulate(scenario, options.seed + static_cast<std::uint64_t>(k));
      if (!run.ok()) return run.status();
      at_1km.push_back(ErrorAtLastTarget(*run, ExactWith(ParamVector::Zero())));
      if (k == 0)
        curves[static_cast<std::size_t>(c)] = TargetErrors(*run, ExactWith(ParamVector::Zero()));
    }
    double& median = findings->median_1km[static_cast<std::size_t>(c)];
    median = Median(at_1km);
    JsonValue entry;
    entry.Set("statement", scenario.description);
    entry.Set("uncalibrated_error_at_1km_m_median", median);
    findings->conditions.Set(std::to_string(c), std::move(entry));
    io::CsvWriter csv({"range_m", "error_m"});
    const RangeErrors& curve = curves[static_cast<std::size_t>(c)];
    for (std::size_t i = 0; i < curve.range_m.size(); ++i) {
      csv.AddFixed(curve.range_m[i], 3).AddFixed(curve.error_m[i], 4);
      if (Status st = csv.EndRow(); !st.ok()) return st;
    }
    if (Status st = writer.Csv("condition_" + std::to_string(c) + "_error_vs_range.csv", csv);
        !st.ok())
      return st;
    log << "condition " << c << ": uncalibrated error at 1 km " << Fixed(median, 2) << " m\n";
  }
  return WriteFigure3(curves, writer);
}

void CheckFigure3(const Findings& f, Checks* checks) {
  const std::array<double, 5>& m = f.median_1km;
  checks->Add("condition 4: uncalibrated error at 1 km near the paper's 9 m (8 to 10 m)",
              m[4] > 8.0 && m[4] < 10.0, Fixed(m[4], 2) + " m");
  checks->Add("conditions 2 < 3: a larger installation error gives a larger error", m[2] < m[3],
              Fixed(m[2], 2) + " m < " + Fixed(m[3], 2) + " m");
  checks->Add("condition 4 > conditions 1 and 3: the two error kinds add",
              m[4] > m[1] && m[4] > m[3],
              Fixed(m[4], 2) + " m vs " + Fixed(m[1], 2) + " m and " + Fixed(m[3], 2) + " m");
}

// ---- Conditions 5-13: calibration (Figures 4, 5, 6) ----------------------------------------

// One calibration condition over its Monte Carlo runs.
struct ConditionRuns {
  Headline headline{};
  JsonValue rms;        // per parameter key: paper_per_epoch_deg, recursive_deg[, batch_deg]
  CalibratedRun first;  // run 0, drawn in the figures
};

Result<ConditionRuns> RunCondition(const sim::Scenario& scenario, bool time_varying,
                                   const ReproduceOptions& options) {
  std::vector<double> e_raw, e_pair, e_all, e_batch, e_filter, e_floor;
  std::array<std::vector<double>, 3> paper_err, filter_err, batch_err;
  ConditionRuns out;
  for (int k = 0; k < options.monte_carlo_runs; ++k) {
    Result<CalibratedRun> result =
        RunCalibrated(scenario, options.seed + static_cast<std::uint64_t>(k), time_varying);
    if (!result.ok()) return result.status();
    const CalibratedRun& r = *result;
    e_raw.push_back(ErrorAtLastTarget(r.run, ExactWith(ParamVector::Zero())));
    e_pair.push_back(
        ErrorAtLastTarget(r.run, PaperLinearWith(PaperUnknownsOf(r.paper_pair.estimate))));
    e_all.push_back(ErrorAtLastTarget(r.run, ExactWith(r.paper_all.estimate)));
    e_batch.push_back(ErrorAtLastTarget(r.run, ExactWith(r.batch.estimate)));
    e_filter.push_back(ErrorAtLastTarget(r.run, ExactWith(r.filter_final)));
    const std::size_t last = r.run.observations.size() - 1;
    e_floor.push_back(ErrorAtLastTarget(r.run, ExactWith(r.run.truth[last].errors)));
    for (std::size_t e = 0; e < r.epoch_t.size(); ++e) {
      for (int p = 0; p < 3; ++p) {
        const auto i = static_cast<std::size_t>(p);
        paper_err[i].push_back(r.epoch_paper[e](p) - r.epoch_truth[e](p));
        // The filter converges over the first 10 s; its RMS counts from then on.
        if (r.epoch_t[e] >= 10.0)
          filter_err[i].push_back(r.epoch_filter[e](p) - r.epoch_truth[e](p));
        if (!time_varying)
          batch_err[i].push_back(PaperUnknownsOf(r.batch.estimate)(p) - r.epoch_truth[e](p));
      }
    }
    if (k == 0) out.first = *result;
  }
  out.headline = {Median(e_raw),   Median(e_pair),   Median(e_all),
                  Median(e_batch), Median(e_filter), Median(e_floor)};
  for (int p = 0; p < 3; ++p) {
    const auto i = static_cast<std::size_t>(p);
    JsonValue per;
    per.Set("paper_per_epoch_deg", Rms(paper_err[i]) * kRadToDeg);
    per.Set("recursive_deg", Rms(filter_err[i]) * kRadToDeg);
    if (!time_varying) per.Set("batch_deg", Rms(batch_err[i]) * kRadToDeg);
    out.rms.Set(kParamKeys[p], std::move(per));
  }
  return out;
}

// summary.json's entry of condition c and its progress line.
void RecordCondition(int c, const sim::Scenario& scenario, const ConditionRuns& runs,
                     Findings* findings, std::ostream& log) {
  const Headline& h = runs.headline;
  findings->headline[static_cast<std::size_t>(c)] = h;
  JsonValue entry;
  entry.Set("statement", scenario.description);
  JsonValue at_1km;
  at_1km.Set("uncalibrated", h.uncalibrated);
  at_1km.Set("paper_one_pair", h.paper_pair);
  at_1km.Set("paper_eq28_all_sightings", h.paper_all);
  at_1km.Set("batch", h.batch);
  at_1km.Set("recursive", h.filter);
  at_1km.Set("sensor_floor", h.floor);
  entry.Set("error_at_1km_m_median", std::move(at_1km));
  entry.Set("rms_estimation_error", runs.rms);
  findings->rms_table.Set(std::to_string(c), runs.rms);
  entry.Set("batch_report_first_run", runs.first.batch.observability.ToString());
  findings->conditions.Set(std::to_string(c), std::move(entry));
  log << "condition " << c << ": error at 1 km uncalibrated " << Fixed(h.uncalibrated, 2)
      << " m, paper pair " << Fixed(h.paper_pair, 2) << " m, paper eq.28 " << Fixed(h.paper_all, 2)
      << " m, batch " << Fixed(h.batch, 2) << " m, recursive " << Fixed(h.filter, 2) << " m, floor "
      << Fixed(h.floor, 2) << " m\n";
}

// The estimates over time of the first run (the data of Figures 4, 5).
Status WriteEstimatesCsv(int c, const CalibratedRun& first, Writer& writer) {
  io::CsvWriter est({"stamp_s", "true_dphi_deg", "true_dH_gamma_deg", "true_alpha_deg",
                     "paper_dphi_deg", "paper_dH_gamma_deg", "paper_alpha_deg",
                     "recursive_dphi_deg", "recursive_dH_gamma_deg", "recursive_alpha_deg"});
  for (std::size_t e = 0; e < first.epoch_t.size(); ++e) {
    est.AddFixed(first.epoch_t[e], 3);
    for (const auto* v : {&first.epoch_truth[e], &first.epoch_paper[e], &first.epoch_filter[e]})
      for (int p = 0; p < 3; ++p) est.AddFixed((*v)(p)*kRadToDeg, 6);
    if (Status st = est.EndRow(); !st.ok()) return st;
  }
  return writer.Csv("condition_" + std::to_string(c) + "_estimates.csv", est);
}

// Figure 4 (constant errors) or 5 (time-varying): one panel per unknown for condition c.
void AddEstimatePanels(int c, const CalibratedRun& first, bool time_varying, plot::Figure* fig) {
  for (int p = 0; p < 3; ++p) {
    plot::Axes axes;
    axes.title = "condition " + std::to_string(c) + ": " + kParamLabels[p];
    axes.x_label = "Time (s)";
    axes.y_label = "Angle (deg)";
    std::vector<double> truth, paper, filter, batch;
    for (std::size_t e = 0; e < first.epoch_t.size(); ++e) {
      truth.push_back(first.epoch_truth[e](p) * kRadToDeg);
      paper.push_back(first.epoch_paper[e](p) * kRadToDeg);
      filter.push_back(first.epoch_filter[e](p) * kRadToDeg);
      batch.push_back(PaperUnknownsOf(first.batch.estimate)(p) * kRadToDeg);
    }
    axes.series.push_back(Line("paper, per epoch", first.epoch_t, paper, "#9ecae1", false, 1.0));
    axes.series.push_back(Line("recursive (Kalman)", first.epoch_t, filter, "#d62728", false, 2.0));
    if (!time_varying)
      axes.series.push_back(
          Line("batch, all sightings", first.epoch_t, batch, "#2ca02c", false, 2.0));
    axes.series.push_back(Line("actual error", first.epoch_t, truth, "black", true, 1.5));
    axes.legend = p == 0;
    fig->panels.push_back(std::move(axes));
  }
}

// Figure 6: condition c's error against range before and after calibration, and its CSV.
Status AddCalibratedPanel(int c, const CalibratedRun& first, plot::Figure* fig6, Writer& writer) {
  plot::Axes axes;
  axes.title = "condition " + std::to_string(c);
  axes.x_label = "Range (m)";
  axes.y_label = "Positioning error (m)";
  const RangeErrors raw = TargetErrors(first.run, ExactWith(ParamVector::Zero()));
  const RangeErrors pair =
      TargetErrors(first.run, PaperLinearWith(PaperUnknownsOf(first.paper_pair.estimate)));
  const RangeErrors all = TargetErrors(first.run, ExactWith(first.paper_all.estimate));
  const RangeErrors batch = TargetErrors(first.run, ExactWith(first.batch.estimate));
  const std::size_t last = first.run.observations.size() - 1;
  const RangeErrors floor = TargetErrors(first.run, ExactWith(first.run.truth[last].errors));
  axes.series.push_back(Line("uncalibrated", raw.range_m, raw.error_m, "#d62728"));
  axes.series.push_back(
      Line("paper, one pair (eq. 27, 29)", pair.range_m, pair.error_m, "#ff7f0e"));
  axes.series.push_back(Line("paper, all sightings (eq. 28)", all.range_m, all.error_m, "#1f77b4"));
  axes.series.push_back(Line("batch, exact", batch.range_m, batch.error_m, "#2ca02c"));
  axes.series.push_back(Line("sensor floor", floor.range_m, floor.error_m, "black", true, 1.0));
  axes.legend_position = plot::LegendPosition::kTopLeft;
  axes.legend = c == 11;
  fig6->panels.push_back(std::move(axes));
  io::CsvWriter csv(
      {"range_m", "uncalibrated_m", "paper_pair_m", "paper_all_m", "batch_m", "floor_m"});
  for (std::size_t i = 0; i < raw.range_m.size(); ++i) {
    csv.AddFixed(raw.range_m[i], 3)
        .AddFixed(raw.error_m[i], 4)
        .AddFixed(pair.error_m[i], 4)
        .AddFixed(all.error_m[i], 4)
        .AddFixed(batch.error_m[i], 4)
        .AddFixed(floor.error_m[i], 4);
    if (Status st = csv.EndRow(); !st.ok()) return st;
  }
  return writer.Csv("condition_" + std::to_string(c) + "_error_vs_range.csv", csv);
}

Status ReproduceCalibration(const ReproduceOptions& options, Writer& writer, Findings* findings,
                            std::ostream& log) {
  plot::Figure fig4, fig5, fig6;
  fig4.title = "Figure 4: estimates and actual errors (constant errors)";
  fig5.title = "Figure 5: estimates and actual errors (time-varying errors)";
  fig6.title = "Figure 6: positioning error before and after calibration";
  fig4.columns = fig5.columns = 3;
  fig6.columns = 3;
  for (int c = 5; c <= 13; ++c) {
    const sim::Scenario scenario = sim::PaperScenario(c).value();
    const bool time_varying = c >= 8 && c <= 10;
    Result<ConditionRuns> runs = RunCondition(scenario, time_varying, options);
    if (!runs.ok()) return runs.status();
    RecordCondition(c, scenario, *runs, findings, log);
    if (Status st = WriteEstimatesCsv(c, runs->first, writer); !st.ok()) return st;
    if (c <= 10) AddEstimatePanels(c, runs->first, time_varying, time_varying ? &fig5 : &fig4);
    if (c >= 11) {
      if (Status st = AddCalibratedPanel(c, runs->first, &fig6, writer); !st.ok()) return st;
    }
  }
  for (const auto& [name, fig] : {std::pair{"figure4_estimates_constant.svg", &fig4},
                                  std::pair{"figure5_estimates_varying.svg", &fig5},
                                  std::pair{"figure6_calibrated_error.svg", &fig6}}) {
    if (Status st = writer.Svg(name, *fig); !st.ok()) return st;
  }
  return Status::Ok();
}

void CheckCalibration(const Findings& f, Checks* checks) {
  for (int c : {12, 13}) {
    const Headline& h = f.headline[static_cast<std::size_t>(c)];
    checks->Add("condition " + std::to_string(c) +
                    ": error at 1 km after calibration (paper's estimator, eq. 28) below 2 m",
                h.paper_all < 2.0, Fixed(h.paper_all, 3) + " m");
    checks->Add(
        "condition " + std::to_string(c) + ": batch estimator within 5 % of the sensor floor",
        h.batch <= 1.05 * h.floor,
        Fixed(h.batch, 3) + " m vs floor " + Fixed(h.floor, 3) + " m (" +
            Fixed(100.0 * (h.batch / h.floor - 1.0), 2) + " %)");
    checks->Add(
        "condition " + std::to_string(c) + ": recursive estimator within 5 % of the sensor floor",
        h.filter <= 1.05 * h.floor, Fixed(h.filter, 3) + " m vs floor " + Fixed(h.floor, 3) + " m");
  }
  checks->Add(
      "condition 11: close to 0 at 1 km after calibration (under 0.5 m with GNSS noise alone)",
      f.headline[11].paper_all < 0.5, Fixed(f.headline[11].paper_all, 3) + " m");
  for (int c = 5; c <= 10; ++c) {
    // Tracking: the filter, using every sighting so far, beats the paper's one-pair estimate of
    // each epoch on every identifiable parameter.
    const JsonValue* rms = f.rms_table.Find(std::to_string(c));
    for (const char* key : kParamKeys) {
      const double filter = rms->Find(key)->Find("recursive_deg")->AsNumber();
      const double pair = rms->Find(key)->Find("paper_per_epoch_deg")->AsNumber();
      checks->Add("condition " + std::to_string(c) + ": recursive " + key +
                      " RMS error below the per-epoch paper estimate's",
                  filter < pair, Fixed(filter, 4) + " deg < " + Fixed(pair, 4) + " deg");
    }
  }
}

// ---- Consistency: NEES over Monte Carlo runs -----------------------------------------------

// The headline configuration's NEES (reproduce_nees.hpp): parameters, calibrated and
// uncalibrated positions, each with its check.
Result<JsonValue> ReproduceHeadlineNees(const ReproduceOptions& options, Checks* checks,
                                        std::ostream& log) {
  Result<HeadlineNees> h = RunHeadlineNees(options.consistency_runs, 200000 + options.seed);
  if (!h.ok()) return h.status();
  JsonValue out;
  out.Set("runs", h->runs);
  for (const auto& [key, label, figure] :
       {std::tuple{"batch_4_parameters_map", "batch (4 parameters, MAP, gamma + psi_u held)",
                   &h->parameters},
        std::tuple{"calibrated_position_1km", "calibrated position at 1 km",
                   &h->calibrated_position},
        std::tuple{"uncalibrated_position_1km", "uncalibrated position at 1 km (prior propagated)",
                   &h->uncalibrated_position}}) {
    JsonValue f;
    f.Set("dimension", figure->dimension);
    f.Set("mean", figure->mean);
    f.Set("band_95_low", figure->band_low);
    f.Set("band_95_high", figure->band_high);
    out.Set(key, std::move(f));
    checks->Add(std::string("consistency: ") + label + " NEES inside its 95 % chi-square band",
                figure->Inside(),
                Fixed(figure->mean, 3) + " in [" + Fixed(figure->band_low, 3) + ", " +
                    Fixed(figure->band_high, 3) + "] (dimension " +
                    std::to_string(figure->dimension) + ", " + std::to_string(h->runs) + " runs)");
    log << "consistency: NEES " << label << " " << Fixed(figure->mean, 3) << ", 95 % band ["
        << Fixed(figure->band_low, 3) << ", " << Fixed(figure->band_high, 3) << "]\n";
  }
  return out;
}

Result<JsonValue> ReproduceConsistency(const ReproduceOptions& options, Checks* checks,
                                       std::ostream& log) {
  sim::Scenario scenario = sim::PaperScenario(5).value();
  scenario.errors[Index(Param::kGamma)] = {};  // the paper's three unknowns are then the model
  scenario.target_rate_hz = 0.0;
  scenario.duration_s = 20.0;
  BatchOptions batch;
  batch.params = {Param::kPsiE, Param::kPsiU, Param::kAlpha};
  batch.apply_prior = false;
  double nees_batch = 0.0, nees_paper = 0.0;
  for (int k = 0; k < options.consistency_runs; ++k) {
    Result<sim::SimulatedRun> run =
        sim::Simulate(scenario, 100000 + options.seed + static_cast<std::uint64_t>(k));
    if (!run.ok()) return run.status();
    const auto sightings = PrepareReferenceSightings(run->observations, run->references).value();
    const ParamVector truth = run->truth[0].errors;
    for (const auto& [summary_of, sum] : {std::pair{EstimateBatch(sightings, batch), &nees_batch},
                                          std::pair{EstimatePaper(sightings), &nees_paper}}) {
      Eigen::Vector3d error;
      Eigen::Matrix3d cov;
      for (int r = 0; r < 3; ++r) {
        const int i = Index(batch.params[static_cast<std::size_t>(r)]);
        error(r) = summary_of.estimate(i) - truth(i);
        for (int col = 0; col < 3; ++col)
          cov(r, col) =
              summary_of.covariance(i, Index(batch.params[static_cast<std::size_t>(col)]));
      }
      *sum += error.dot(cov.ldlt().solve(error));
    }
  }
  const double dof = 3.0 * options.consistency_runs;
  const double lo = ChiSquareQuantile(dof, -1.959964) / options.consistency_runs;
  const double hi = ChiSquareQuantile(dof, 1.959964) / options.consistency_runs;
  JsonValue nees;
  nees.Set("runs", options.consistency_runs);
  nees.Set("dimension", 3);
  nees.Set("batch_mean", nees_batch / options.consistency_runs);
  nees.Set("paper_mean", nees_paper / options.consistency_runs);
  nees.Set("band_95_low", lo);
  nees.Set("band_95_high", hi);
  const double b = nees_batch / options.consistency_runs, p = nees_paper / options.consistency_runs;
  checks->Add("consistency: batch NEES inside its 95 % chi-square band", b >= lo && b <= hi,
              Fixed(b, 3) + " in [" + Fixed(lo, 3) + ", " + Fixed(hi, 3) + "] over " +
                  std::to_string(options.consistency_runs) + " runs");
  checks->Add("consistency: paper estimator NEES inside its 95 % chi-square band",
              p >= lo && p <= hi, Fixed(p, 3) + " in [" + Fixed(lo, 3) + ", " + Fixed(hi, 3) + "]");
  log << "consistency: NEES batch " << Fixed(b, 3) << ", paper " << Fixed(p, 3) << ", 95 % band ["
      << Fixed(lo, 3) << ", " << Fixed(hi, 3) << "]\n";
  Result<JsonValue> headline = ReproduceHeadlineNees(options, checks, log);
  if (!headline.ok()) return headline.status();
  nees.Set("headline", *headline);
  return nees;
}

// ---- summary.md ----------------------------------------------------------------------------

std::string SummaryMarkdown(const ReproduceOptions& options, const Findings& f,
                            const Checks& checks, const JsonValue& nees,
                            const std::vector<std::string>& files) {
  std::ostringstream md;
  md << "# lds-tracker: the paper reproduced\n\n"
     << "Cheng et al., \"A Simultaneously Calibration Approach for Installation and Attitude "
        "Errors "
        "of an INS/GPS/LDS Target Tracker\", Sensors 2015, 15(2), 3575-3592, "
        "doi:10.3390/s150203575; conditions 1-13 (docs/model.md section 6), built from the model "
        "in docs/model.md, not from the paper's printed equations (section 5). "
     << options.monte_carlo_runs << " Monte Carlo runs per condition (seeds " << options.seed
     << ".." << options.seed + static_cast<std::uint64_t>(options.monte_carlo_runs) - 1
     << "); error at 1 km = 3D error of the last target sighting (true range 1000 m), median over "
        "runs.\n\n"
     << "Reference points: R1 azimuth 20 deg, elevation +1 deg; R2 azimuth 110 deg, elevation -0.5 "
        "deg "
        "(ranges per condition; docs/model.md section 6.1). Sign mapping (section 5.3): paper "
        "dphi = psi_e, dH = -psi_u, alpha = alpha, "
        "gamma = -gamma_rad (so the two error kinds add, as the paper states).\n\n"
     << "## Checks\n\n| check | result | value |\n|---|---|---|\n";
  for (const JsonValue& c : checks.list.AsArray())
    md << "| " << c.Find("name")->AsString() << " | "
       << (c.Find("pass")->AsBool() ? "pass" : "FAIL") << " | " << c.Find("detail")->AsString()
       << " |\n";
  md << "\n## Uncalibrated error at 1 km (Figure 3)\n\n| condition | paper says | median error at "
        "1 km (m) |\n|---|---|---|\n";
  for (int c = 1; c <= 4; ++c)
    md << "| " << c << " | " << sim::PaperScenario(c).value().description << " | "
       << Fixed(f.median_1km[static_cast<std::size_t>(c)], 3) << " |\n";
  md << "\n## Error at 1 km before and after calibration (Figure 6), metres, median\n\n"
     << "| condition | uncalibrated | paper, one pair | paper, eq. 28 all sightings | batch | "
        "recursive | sensor floor |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (int c = 5; c <= 13; ++c) {
    const Headline& h = f.headline[static_cast<std::size_t>(c)];
    md << "| " << c << " | " << Fixed(h.uncalibrated, 3) << " | " << Fixed(h.paper_pair, 3) << " | "
       << Fixed(h.paper_all, 3) << " | " << Fixed(h.batch, 3) << " | " << Fixed(h.filter, 3)
       << " | " << Fixed(h.floor, 3) << " |\n";
  }
  md << "\n## RMS estimation error (Figures 4, 5), degrees\n\n"
     << "Per-epoch paper estimate (one pair of sightings per epoch); recursive = Kalman filter "
        "from t = 10 s; "
        "batch = one estimate from all sightings (constant conditions only).\n\n"
     << "| condition | dphi paper | dphi recursive | dH_gamma paper | dH_gamma recursive | alpha "
        "paper | alpha recursive |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (int c = 5; c <= 10; ++c) {
    const JsonValue* rms = f.rms_table.Find(std::to_string(c));
    md << "| " << c;
    for (const char* key : kParamKeys)
      md << " | " << Fixed(rms->Find(key)->Find("paper_per_epoch_deg")->AsNumber(), 4) << " | "
         << Fixed(rms->Find(key)->Find("recursive_deg")->AsNumber(), 4);
    md << " |\n";
  }
  md << "\n## Consistency\n\nNEES (3 parameters, " << options.consistency_runs << " runs): batch "
     << Fixed(nees.Find("batch_mean")->AsNumber(), 3) << ", paper "
     << Fixed(nees.Find("paper_mean")->AsNumber(), 3) << "; 95 % band ["
     << Fixed(nees.Find("band_95_low")->AsNumber(), 3) << ", "
     << Fixed(nees.Find("band_95_high")->AsNumber(), 3) << "].\n\n"
     << "Headline configuration (condition 12 geometry, true errors drawn from the priors: 1 deg "
        "for the estimate, 0.2 deg UncalibratedPrior for the uncalibrated row, "
     << options.consistency_runs << " runs):\n\n| NEES of | dimension | mean | 95 % band |\n"
     << "|---|---|---|---|\n";
  for (const char* key :
       {"batch_4_parameters_map", "calibrated_position_1km", "uncalibrated_position_1km"}) {
    const JsonValue* row = nees.Find("headline")->Find(key);
    md << "| " << key << " | " << row->Find("dimension")->AsNumber() << " | "
       << Fixed(row->Find("mean")->AsNumber(), 3) << " | ["
       << Fixed(row->Find("band_95_low")->AsNumber(), 3) << ", "
       << Fixed(row->Find("band_95_high")->AsNumber(), 3) << "] |\n";
  }
  md << "\n## Files\n\n";
  for (const std::string& file : files) md << "- " << file << "\n";
  md << "- summary.json\n";
  return md.str();
}

}  // namespace

Result<JsonValue> RunReproduction(const ReproduceOptions& options, std::ostream& log) {
  if (options.monte_carlo_runs < 1 || options.consistency_runs < 1)
    return InvalidArgument("reproduce: --runs and --consistency-runs must be >= 1");
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec) return IoError("reproduce: cannot create " + options.out_dir + ": " + ec.message());
  Writer writer{options.out_dir, {}};
  JsonValue summary;
  summary.Set("format", "ldst.reproduce.v1");
  summary.Set("monte_carlo_runs", options.monte_carlo_runs);
  summary.Set("first_seed", static_cast<double>(options.seed));
  Findings findings;
  Checks checks;

  if (Status st = ReproduceFigure3(options, writer, &findings, log); !st.ok()) return st;
  CheckFigure3(findings, &checks);
  if (Status st = ReproduceCalibration(options, writer, &findings, log); !st.ok()) return st;
  CheckCalibration(findings, &checks);
  Result<JsonValue> nees = ReproduceConsistency(options, &checks, log);
  if (!nees.ok()) return nees.status();
  summary.Set("consistency_nees", *nees);

  summary.Set("conditions", std::move(findings.conditions));
  bool all_pass = true;
  for (const JsonValue& c : checks.list.AsArray()) all_pass &= c.Find("pass")->AsBool();
  summary.Set("checks", checks.list);
  summary.Set("all_checks_pass", all_pass);

  if (Status st =
          io::WriteTextFileAtomic(options.out_dir + "/summary.md",
                                  SummaryMarkdown(options, findings, checks, *nees, writer.files));
      !st.ok())
    return st;
  JsonValue files = JsonValue::Array{};
  for (const std::string& f : writer.files) files.Push(f);
  summary.Set("files", std::move(files));
  if (Status st = io::WriteJsonFile(options.out_dir + "/summary.json", summary); !st.ok())
    return st;
  return summary;
}

}  // namespace ldst::cli
