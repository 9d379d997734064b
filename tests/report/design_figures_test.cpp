// The report's figure data against the goals' own values and closed forms:
// every worst point marked on a figure reproduces the goal's value from the
// figure's own curve, the margins marked on the Bode plots are the
// analysis's crossovers, and the drawn regions are the bounds' formulas.
#include "aerotune/report/design_figures.hpp"

#include <gtest/gtest.h>

#include "aerotune/goals/actuator_use_goal.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>
#include <string>

#include "aerotune/core/constants.hpp"
#include "aerotune/goals/poles_goal.hpp"
#include "aerotune/lti/margins.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

using Json = nlohmann::ordered_json;
using testing::reference_spec;
using testing::source_path;

struct ReferenceReport {
  Architecture arch;
  ArchitectureAnalysis analysis;
  GoalEvaluation goals;
  Json figures;
};

const ReferenceReport& reference_report() {
  static const ReferenceReport r = [] {
    const TuningSpec& spec = reference_spec();
    Architecture arch = build_architecture(spec);
    const std::string gains = source_path("tests/fixtures/tune/r50.gains.yaml");
    apply_gains(load_gains_file(gains), gains, arch);
    AnalysisOptions o;
    o.grid_rad_s = frequency_grid_rad_s(spec);
    ArchitectureAnalysis a = analyze_architecture(arch, o);
    GoalEvaluation g = evaluate_spec_goals(spec, arch, make_spec_goals(spec, arch));
    Json f = design_figures(spec, arch, g, a);
    return ReferenceReport{std::move(arch), std::move(a), std::move(g), std::move(f)};
  }();
  return r;
}

const Json& figure(const std::string& id) {
  for (const Json& f : reference_report().figures) {
    if (f["id"] == id) return f;
  }
  static const Json none;
  ADD_FAILURE() << "no figure " << id;
  return none;
}

const GoalReport& goal_report(const std::string& name, const std::string& model) {
  for (const GoalReport& r : reference_report().goals.goals) {
    if (r.name == name && r.model_name == model) return r;
  }
  throw std::runtime_error("no goal " + name);
}

std::vector<Json> series_of(const Json& panel, const std::string& role) {
  std::vector<Json> out;
  for (const Json& s : panel["series"]) {
    if (s["role"] == role) out.push_back(s);
  }
  return out;
}

// The models a worst point stands for: its label's "model, model: ...".
std::vector<std::string> models_of(const Json& worst) {
  std::string label = worst["labels"][0];
  if (label.rfind("gap ", 0) == 0) label = label.substr(4);
  std::vector<std::string> out;
  std::stringstream in(label.substr(0, label.find(": ")));
  for (std::string m; std::getline(in, m, ',');) out.push_back(m.substr(m.find_first_not_of(' ')));
  return out;
}

// The figure index of the goal named `name` in the reference spec.
std::string goal_id(const std::string& name) {
  const auto& goals = reference_spec().goals;
  for (std::size_t g = 0; g < goals.size(); ++g) {
    const std::string n = std::visit([](const auto& c) { return c.common.name; }, goals[g]);
    if (n == name) return "goal-" + std::to_string(g);
  }
  throw std::runtime_error("no goal " + name);
}

// Plotted coordinates keep six significant digits.
constexpr double kPlotRel = 1e-5;

TEST(DesignFigures, OneFigurePerGoalThenOnePerAnalysisPoint) {
  const Json& figures = reference_report().figures;
  const std::size_t goals = reference_spec().goals.size();
  ASSERT_EQ(figures.size(), goals + 4);
  for (std::size_t g = 0; g < goals; ++g) {
    EXPECT_EQ(figures[g]["id"], "goal-" + std::to_string(g));
    EXPECT_EQ(figures[g]["goal"], g);
    EXPECT_FALSE(figures[g]["panels"].empty()) << figures[g]["id"];
  }
  EXPECT_EQ(figures[goals]["id"], "loop-dlat");
}

TEST(DesignFigures, DiskMarginWorstPointsGiveTheGoalValue) {
  // value = alpha max |S - 1/2|: the marked worst point, times alpha, is the
  // goal's value on that model (the goal's refined peak, re-evaluated).
  const double alpha = required_disk_alpha(6.0, 45.0);
  const Json& f = figure(goal_id("disk-margins"));
  int checked = 0;
  for (const Json& panel : f["panels"]) {
    for (const Json& w : series_of(panel, "worst")) {
      if (panel["title"].get<std::string>().rfind("|S - 1/2|", 0) != 0) continue;
      for (const std::string& model : models_of(w)) {
        const GoalReport& r = goal_report("disk-margins", model);
        EXPECT_NEAR(alpha * w["y"][0].get<double>(), r.value, kPlotRel * r.value) << w.dump();
        EXPECT_NEAR(w["x"][0].get<double>(), r.frequency_hz, kPlotRel * r.frequency_hz);
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 3);  // one per model
}

TEST(DesignFigures, CoincidentWorstPointsAreOneLabelledPoint) {
  // All three models share the yaw and heave loops: where the worst points
  // coincide they are drawn once, naming every model.
  int merged = 0;
  for (const Json& f : reference_report().figures) {
    for (const Json& panel : f["panels"]) {
      const std::vector<Json> worst = series_of(panel, "worst");
      for (std::size_t i = 0; i < worst.size(); ++i) {
        if (models_of(worst[i]).size() > 1) {
          ++merged;
          EXPECT_EQ(worst[i]["group"], "worst");
        }
        for (std::size_t j = i + 1; j < worst.size(); ++j) {
          EXPECT_FALSE(worst[i]["x"] == worst[j]["x"] && worst[i]["y"] == worst[j]["y"]) << panel["title"];
        }
      }
    }
  }
  EXPECT_GT(merged, 0);
}

TEST(DesignFigures, NicholsExcludedRegionIsTheDiskBoundary) {
  // Every point of the drawn boundary has |1/(1 + L) - 1/2| = 1/alpha.
  const double alpha = required_disk_alpha(6.0, 45.0);
  const Json& f = figure(goal_id("disk-margins"));
  const Json& nichols = f["panels"][1];
  ASSERT_EQ(nichols["title"], "Nichols plot of L at dlat");
  const Json region = series_of(nichols, "violation").at(0);
  ASSERT_GT(region["x"].size(), 50u);
  for (std::size_t k = 0; k < region["x"].size(); ++k) {
    const double phase = region["x"][k].get<double>() * kDegToRad;
    const double gain = std::pow(10.0, region["y"][k].get<double>() / 20.0);
    const std::complex<double> l = std::polar(gain, phase);
    EXPECT_NEAR(std::abs(1.0 / (1.0 + l) - 0.5), 1.0 / alpha, 1e-4) << k;
  }
}

TEST(DesignFigures, SensitivityAndGainWorstPointsGiveTheGoalValue) {
  // value = |S| / B(f): worst |S| dB minus the bound at f is 20 log10 value.
  const BoundProfile bound = BoundProfile::low_frequency_step(5.0, -21.2, 0.05);
  int checked = 0;
  for (const Json& panel : figure(goal_id("sensitivity"))["panels"]) {
    for (const Json& w : series_of(panel, "worst")) {
      for (const std::string& model : models_of(w)) {
        const GoalReport& r = goal_report("sensitivity", model);
        EXPECT_NEAR(w["y"][0].get<double>() - bound.gain_db(r.frequency_hz), 20.0 * std::log10(r.value), 1e-4);
        ++checked;
      }
    }
  }
  for (const Json& panel : figure(goal_id("feedforward-gain"))["panels"]) {
    for (const Json& w : series_of(panel, "worst")) {
      for (const std::string& model : models_of(w)) {
        const GoalReport& r = goal_report("feedforward-gain", model);
        EXPECT_NEAR(w["y"][0].get<double>() - 29.5, 20.0 * std::log10(r.value), 1e-4);
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 6);
}

TEST(DesignFigures, SensitivityBoundIsTheProfile) {
  const Json& panel = figure(goal_id("sensitivity"))["panels"][0];
  const Json bound = series_of(panel, "bound").at(0);
  // Flat -21.2 dB up to 0.05 Hz, a step there, flat 5 dB above.
  std::vector<double> y;
  for (const Json& v : bound["y"]) y.push_back(v.get<double>());
  EXPECT_EQ(y, (std::vector<double>{-21.2, -21.2, 5.0, 5.0}));
  EXPECT_DOUBLE_EQ(bound["x"][1].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(bound["x"][2].get<double>(), 0.05);
}

TEST(DesignFigures, StepTrackingCurvesGiveTheGap) {
  // gap = ||y - y_ref|| / ||1 - y_ref|| over the plotted samples.
  int checked = 0;
  for (const Json& panel : figure(goal_id("step-tracking"))["panels"]) {
    const Json ref = series_of(panel, "reference").at(0);
    for (const Json& y : series_of(panel, "measured")) {
      const GoalReport& r = goal_report("step-tracking", y["name"]);
      if (r.where != panel["title"].get<std::string>().substr(0, r.where.size())) continue;
      double num = 0.0, den = 0.0;
      for (std::size_t k = 0; k < y["y"].size(); ++k) {
        const double yr = ref["y"][k].get<double>();
        num += std::pow(y["y"][k].get<double>() - yr, 2);
        den += std::pow(1.0 - yr, 2);
      }
      EXPECT_NEAR(std::sqrt(num / den), r.value, 1e-4 * r.value) << r.where << " " << r.model_name;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3);  // the worst axis of each model
}

TEST(DesignFigures, FeedforwardWorstSampleGivesTheGoalValue) {
  const double limit = 0.3;  // fraction 0.3 of the half-range of [-1, 1]
  int checked = 0;
  for (const Json& panel : figure(goal_id("feedforward-authority"))["panels"]) {
    for (const Json& w : series_of(panel, "worst")) {
      for (const std::string& model : models_of(w)) {
        const GoalReport& r = goal_report("feedforward-authority", model);
        if (r.where.find("steady state") != std::string::npos) continue;
        EXPECT_NEAR(std::abs(w["y"][0].get<double>()) / limit, r.value, 1e-5 * r.value) << r.where;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 0);
}

TEST(DesignFigures, StabilityMarksTheSlowestPole) {
  // value = 1 + (Re s + min_decay) / decay_scale of the slowest pole.
  const Json& panel = figure(goal_id("stability"))["panels"][0];
  int checked = 0;
  for (const Json& w : series_of(panel, "worst")) {
    for (const std::string& model : models_of(w)) {
      const GoalReport& r = goal_report("stability", model);
      EXPECT_NEAR(1.0 + (w["x"][0].get<double>() + 0.01), r.value, 1e-5) << r.where;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3);
  // The excluded region starts at Re s = -min_decay.
  EXPECT_DOUBLE_EQ(series_of(panel, "violation").at(0)["x"][0].get<double>(), -0.01);
}

TEST(DesignFigures, PolesFigureMarksTheWorstPoleAndDrawsEveryBound) {
  // The reference design with a poles goal added: the worst pole marked
  // gives the goal's value by the goal's formulas (goals/poles_goal.hpp),
  // and the shaded regions are the bounds' loci.
  TuningSpec spec = reference_spec();
  PolesGoalConfig poles;
  poles.common.name = "poles";
  poles.min_decay = 0.5;
  poles.min_damping = 0.4;
  poles.max_frequency_rad_s = 60.0;
  poles.decay_scale = 2.0;
  spec.goals.push_back(poles);
  const ReferenceReport& rr = reference_report();
  const GoalEvaluation goals = evaluate_spec_goals(spec, rr.arch, make_spec_goals(spec, rr.arch));
  const Json figures = design_figures(spec, rr.arch, goals, rr.analysis);
  const int goal = static_cast<int>(spec.goals.size()) - 1;
  const Json& figure = figures.at(static_cast<std::size_t>(goal));
  ASSERT_EQ(figure["id"], "goal-" + std::to_string(goal));
  const Json& panel = figure["panels"].at(0);

  int checked = 0;
  for (const Json& w : series_of(panel, "worst")) {
    const double re = w["x"][0].get<double>(), im = w["y"][0].get<double>();
    const double wn = std::hypot(re, im);
    const double value = std::max({1.0 + (re + 0.5) / 2.0, 1.0 + (0.4 - (-re / wn)), wn / 60.0});
    for (const std::string& model : models_of(w)) {
      for (const GoalReport& r : goals.goals) {
        if (r.goal != goal || r.model_name != model) continue;
        EXPECT_NEAR(value, r.value, 1e-4 * std::abs(r.value)) << model;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 3);  // one per model

  const std::vector<Json> regions = series_of(panel, "violation");
  ASSERT_EQ(regions.size(), 2u);
  // Decay: the band right of Re s = -min_decay.
  EXPECT_DOUBLE_EQ(regions[0]["x"][0].get<double>(), -0.5);
  // Damping: a sector from the origin whose edges have zeta = min_damping.
  const Json& sector = regions[1];
  ASSERT_GT(sector["x"].size(), 3u);
  EXPECT_EQ(sector["x"][0].get<double>(), 0.0);
  for (std::size_t k : {std::size_t{1}, sector["x"].size() - 2}) {
    const double x = sector["x"][k].get<double>(), y = sector["y"][k].get<double>();
    EXPECT_NEAR(-x / std::hypot(x, y), 0.4, 1e-5) << k;  // zeta = -Re s / |s|
  }
  // Frequency: the circle |s| = max_frequency.
  const Json circle = series_of(panel, "bound").at(0);
  for (std::size_t k = 0; k < circle["x"].size(); ++k) {
    EXPECT_NEAR(std::hypot(circle["x"][k].get<double>(), circle["y"][k].get<double>()), 60.0, 1e-3) << k;
  }
}

// A goal kind the report has no dedicated view of (here actuator_use): a
// figure of its value on each model, the points at the goal's own values.
TEST(DesignFigures, AnyOtherGoalKindShowsItsValuePerModel) {
  TuningSpec spec = reference_spec();
  ActuatorUseGoalConfig use;
  use.common.name = "use";
  use.axes = {"roll"};
  use.step_size = 0.3;
  spec.goals.push_back(use);
  const ReferenceReport& rr = reference_report();
  const GoalEvaluation goals = evaluate_spec_goals(spec, rr.arch, make_spec_goals(spec, rr.arch));
  const Json figures = design_figures(spec, rr.arch, goals, rr.analysis);
  const int goal = static_cast<int>(spec.goals.size()) - 1;
  const Json& figure = figures.at(static_cast<std::size_t>(goal));
  EXPECT_EQ(figure["title"], "use");
  const Json& panel = figure["panels"].at(0);
  const std::vector<Json> points = series_of(panel, "worst");
  ASSERT_EQ(points.size(), 3u);  // one per model
  int checked = 0;
  for (const Json& w : points) {
    for (const GoalReport& r : goals.goals) {
      if (r.goal != goal || r.model_name != w["name"].get<std::string>()) continue;
      EXPECT_NEAR(w["y"][0].get<double>(), r.value, 1e-5 * std::abs(r.value));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3);
  EXPECT_DOUBLE_EQ(series_of(panel, "bound").at(0)["y"][0].get<double>(), 1.0);
}

TEST(DesignFigures, BodeMarkersAreTheAnalysisCrossovers) {
  // At a phase crossover |L| = 10^(-GM/20); at a gain crossover the marked
  // phase is -180 + PM (mod 360).
  const ReferenceReport& rr = reference_report();
  const Json& f = figure("loop-dlat");
  const Json& magnitude = f["panels"][0];
  const Json& phase = f["panels"][1];
  std::size_t gm = 0, pm = 0;
  for (const LoopAnalysis& la : rr.analysis.loops) {
    if (la.point != "dlat") continue;
    gm += la.margins.classical.phase_crossovers.size();
    pm += la.margins.classical.gain_crossovers.size();
  }
  const auto gm_markers = series_of(magnitude, "markers");
  const auto pm_markers = series_of(phase, "markers");
  ASSERT_EQ(gm_markers.size(), gm);
  ASSERT_EQ(pm_markers.size(), pm);
  std::size_t i = 0, j = 0;
  for (const LoopAnalysis& la : rr.analysis.loops) {
    if (la.point != "dlat") continue;
    for (const PhaseCrossover& p : la.margins.classical.phase_crossovers) {
      EXPECT_NEAR(gm_markers[i]["y"][0].get<double>(), -p.gain_margin_db, 1e-4);
      EXPECT_NEAR(gm_markers[i++]["x"][0].get<double>(), p.frequency_rad_s / kTwoPi, 1e-5 * p.frequency_rad_s);
    }
    for (const GainCrossover& g : la.margins.classical.gain_crossovers) {
      const double marked = pm_markers[j++]["y"][0].get<double>();
      EXPECT_NEAR(std::remainder(marked - (-180.0 + g.phase_margin_deg), 360.0), 0.0, 1e-3);
    }
  }
  // Per model, the one crossover labelled on the plot is the one analyze
  // reports as the loop's gain (phase) margin.
  i = j = 0;
  for (const LoopAnalysis& la : rr.analysis.loops) {
    if (la.point != "dlat") continue;
    const ClassicalMargins& cm = la.margins.classical;
    int gm_labels = 0, pm_labels = 0;
    for (std::size_t k = 0; k < cm.phase_crossovers.size(); ++k, ++i) {
      if (!gm_markers[i]["show_label"].get<bool>()) continue;
      ++gm_labels;
      EXPECT_NEAR(gm_markers[i]["x"][0].get<double>(), cm.gain_margin_rad_s / kTwoPi, 1e-5 * cm.gain_margin_rad_s);
      EXPECT_NEAR(gm_markers[i]["y"][0].get<double>(), -cm.gain_margin_db, 1e-4);
    }
    for (std::size_t k = 0; k < cm.gain_crossovers.size(); ++k, ++j) {
      if (!pm_markers[j]["show_label"].get<bool>()) continue;
      ++pm_labels;
      EXPECT_NEAR(pm_markers[j]["x"][0].get<double>(), cm.phase_margin_rad_s / kTwoPi, 1e-5 * cm.phase_margin_rad_s);
    }
    EXPECT_EQ(gm_labels, std::isnan(cm.gain_margin_rad_s) ? 0 : 1) << la.model;
    EXPECT_EQ(pm_labels, std::isnan(cm.phase_margin_rad_s) ? 0 : 1) << la.model;
  }
}

}  // namespace
}  // namespace aerotune
