// The spec's `goals:` list: one entry per goal, `kind:` selecting the
// config type (goals/goal_factory.hpp), every other key that kind's fields.
// Schema and examples: docs/spec-format.md.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "problem/sections.hpp"

namespace aerotune::problem_detail {

namespace {

const std::vector<std::string> kCommonKeys = {"kind", "name", "hard", "models"};

std::vector<std::string> with_common(std::vector<std::string> keys) {
  keys.insert(keys.begin(), kCommonKeys.begin(), kCommonKeys.end());
  return keys;
}

// A single name is accepted where a list is expected ("points: dlat").
std::vector<std::string> string_list(const std::optional<YamlNode>& n) {
  if (!n) return {};
  if (n->is_scalar()) return {n->as_string()};
  return n->as_string_vector();
}

std::vector<std::string> string_list(const YamlNode& g, const std::string& key) {
  return string_list(g.optional(key));
}

// A goal's `axes:` (formerly `loops:`).
std::vector<std::string> axis_list(const YamlNode& g) {
  return string_list(g.optional_renamed("axes", "loops"));
}

int positive_int(const YamlNode& g, const std::string& key, int fallback) {
  const long long v = g.get_int(key, fallback);
  if (v < 1 || v > 1000) g.required(key).fail("must be an integer in [1, 1000]");
  return static_cast<int>(v);
}

GoalCommon parse_common(const YamlNode& g, bool default_hard) {
  GoalCommon c;
  c.hard = g.get_bool("hard", default_hard);
  c.name = g.get_string("name", "");
  c.models = string_list(g, "models");
  c.location = g.where();
  return c;
}

MarginsGoalConfig parse_margins(const YamlNode& g) {
  g.check_keys(with_common({"points", "gain_margin_db", "phase_margin_deg", "method", "peaks"}));
  MarginsGoalConfig c;
  c.common = parse_common(g, true);
  c.points = string_list(g, "points");
  c.gain_margin_db = g.get_finite_double("gain_margin_db", c.gain_margin_db);
  c.phase_margin_deg = g.get_finite_double("phase_margin_deg", c.phase_margin_deg);
  if (auto m = g.optional("method")) {
    const std::string method = m->as_string();
    if (method == "disk") {
      c.method = MarginsMethod::kDisk;
    } else if (method == "classical") {
      c.method = MarginsMethod::kClassical;
    } else {
      m->fail(fmt::format("unknown method '{}'{} (disk or classical)", method,
                          did_you_mean(method, {"disk", "classical"})));
    }
  }
  c.peaks = positive_int(g, "peaks", c.peaks);
  return c;
}

// A bound profile: [[frequency_hz, gain_db], ...].
std::vector<BoundPoint> bound_points(const YamlNode& b) {
  const Eigen::MatrixXd m = b.as_matrix(-1, 2);
  if (m.rows() == 0) b.fail("needs at least one [frequency_hz, gain_db] point");
  std::vector<BoundPoint> points;
  for (int i = 0; i < m.rows(); ++i) points.push_back({m(i, 0), m(i, 1)});
  return points;
}

SensitivityGoalConfig parse_sensitivity(const YamlNode& g) {
  g.check_keys(
      with_common({"points", "bound", "peak_db", "low_db", "low_frequency_hz", "peaks"}));
  SensitivityGoalConfig c;
  c.common = parse_common(g, true);
  c.points = string_list(g, "points");
  if (auto b = g.optional("bound")) {
    for (const char* k : {"peak_db", "low_db", "low_frequency_hz"}) {
      if (g.has(k)) g.required(k).fail("give either bound (the points) or the short form, not both");
    }
    c.profile = bound_points(*b);
  } else {
    c.peak_db = g.get_finite_double("peak_db", c.peak_db);
    const bool has_low = g.has("low_db"), has_f = g.has("low_frequency_hz");
    if (has_low != has_f) {
      g.required(has_low ? "low_db" : "low_frequency_hz")
          .fail("low_db and low_frequency_hz go together (|S| <= low_db at and below low_frequency_hz)");
    }
    if (has_low) {
      c.low_db = g.required("low_db").as_finite_double();
      c.low_frequency_hz = g.required("low_frequency_hz").as_finite_double();
    }
  }
  c.peaks = positive_int(g, "peaks", c.peaks);
  return c;
}

WeightFunction parse_weight(const YamlNode& w) {
  w.check_keys({"num", "den"});
  WeightFunction f;
  f.num = w.required("num").as_finite_double_vector();
  f.den = w.required("den").as_finite_double_vector();
  if (f.num.empty() || f.den.empty() || f.den.front() == 0.0 || f.num.size() > f.den.size()) {
    w.fail("expected a proper transfer function: num and den coefficients in descending powers of "
           "s, den[0] != 0, no more num than den coefficients");
  }
  return f;
}

GainGoalConfig parse_gain(const YamlNode& g) {
  g.check_keys(with_common({"pairs", "axes", "loops", "inputs", "outputs", "input_weight",
                            "output_weight", "bound_db", "peaks"}));
  GainGoalConfig c;
  c.common = parse_common(g, true);
  if (auto p = g.optional("pairs")) {
    for (const YamlNode& e : p->elements()) {
      e.check_keys({"from", "to"});
      c.pairs.push_back({e.required("from").as_string(), e.required("to").as_string()});
    }
  }
  c.axes = axis_list(g);
  if (!c.pairs.empty() && !c.axes.empty()) {
    g.required("pairs").fail("give either pairs or axes, not both");
  }
  c.inputs = string_list(g, "inputs");
  c.outputs = string_list(g, "outputs");
  if (g.has("inputs") != g.has("outputs")) {
    g.required(g.has("inputs") ? "inputs" : "outputs").fail("inputs and outputs go together (the vector form)");
  }
  if (g.has("inputs") && (!c.pairs.empty() || !c.axes.empty())) {
    g.required("inputs").fail("give inputs and outputs, or pairs, or axes: one of them");
  }
  for (const char* key : {"input_weight", "output_weight"}) {
    if (g.has(key) && !g.has("inputs")) g.required(key).fail("weights apply to the vector form (inputs and outputs)");
  }
  if (auto w = g.optional("input_weight")) c.input_weight = parse_weight(*w);
  if (auto w = g.optional("output_weight")) c.output_weight = parse_weight(*w);
  c.bound_db = g.required("bound_db").as_finite_double();
  c.peaks = positive_int(g, "peaks", c.peaks);
  return c;
}

// The actuator range of a goal: the template's, unless the goal gives one.
void actuator_range(const YamlNode& g, const TuningSpec& spec, double& lower, double& upper) {
  if (spec.template_table) {
    lower = spec.template_table->actuator_lower;
    upper = spec.template_table->actuator_upper;
  }
  if (auto r = g.optional("actuator_range")) {
    const std::vector<double> range = r->as_finite_double_vector();
    if (range.size() != 2) r->fail("expected [lower, upper]");
    lower = range[0];
    upper = range[1];
  }
}

FeedforwardAuthorityGoalConfig parse_feedforward_authority(const YamlNode& g,
                                                           const TuningSpec& spec) {
  g.check_keys(with_common({"axes", "loops", "step_size", "fraction", "actuator_range", "horizon_s",
                            "include_final_value", "peaks"}));
  FeedforwardAuthorityGoalConfig c;
  c.common = parse_common(g, true);
  c.axes = axis_list(g);
  c.step_size = g.get_finite_double("step_size", c.step_size);
  c.fraction = g.get_finite_double("fraction", c.fraction);
  // The template's actuator range unless the goal gives its own.
  actuator_range(g, spec, c.actuator_lower, c.actuator_upper);
  c.horizon_s = g.get_finite_double("horizon_s", c.horizon_s);
  c.include_final_value = g.get_bool("include_final_value", c.include_final_value);
  c.peaks = positive_int(g, "peaks", c.peaks);
  return c;
}

StepTrackingGoalConfig parse_step_tracking(const YamlNode& g) {
  g.check_keys(with_common({"axes", "loops", "horizon_s", "target_gap"}));
  StepTrackingGoalConfig c;
  c.common = parse_common(g, false);
  c.axes = axis_list(g);
  c.horizon_s = g.get_finite_double("horizon_s", c.horizon_s);
  c.target_gap = g.get_finite_double("target_gap", c.target_gap);
  return c;
}

// The pole bounds the poles and controller_poles goals share.
template <typename Config>
void parse_pole_bounds(const YamlNode& g, Config& c) {
  c.min_decay = g.get_finite_double("min_decay", c.min_decay);
  c.min_damping = g.get_finite_double("min_damping", c.min_damping);
  if (g.has("max_frequency_hz")) {
    c.max_frequency_rad_s = kTwoPi * g.required("max_frequency_hz").as_finite_double();
  }
  c.decay_scale = g.get_finite_double("decay_scale", c.decay_scale);
  c.poles = positive_int(g, "poles", c.poles);
}

PolesGoalConfig parse_poles(const YamlNode& g) {
  g.check_keys(with_common({"min_decay", "min_damping", "max_frequency_hz", "decay_scale", "poles"}));
  PolesGoalConfig c;
  c.common = parse_common(g, true);
  parse_pole_bounds(g, c);
  return c;
}

StabilityGoalConfig parse_stability(const YamlNode& g) {
  g.check_keys(with_common({"min_decay", "decay_scale", "poles"}));
  StabilityGoalConfig c;
  c.common = parse_common(g, true);
  if (!c.common.hard) g.required("hard").fail("the stability goal is always hard");
  c.min_decay = g.get_finite_double("min_decay", c.min_decay);
  c.decay_scale = g.get_finite_double("decay_scale", c.decay_scale);
  c.poles = positive_int(g, "poles", c.poles);
  return c;
}

// A range [lower, upper] from `key`, or the template's actuator range.
ControllerPolesGoalConfig parse_controller_poles(const YamlNode& g) {
  g.check_keys(with_common({"blocks", "min_decay", "min_damping", "max_frequency_hz", "decay_scale", "poles"}));
  ControllerPolesGoalConfig c;
  c.common = parse_common(g, true);
  c.blocks = string_list(g, "blocks");
  parse_pole_bounds(g, c);
  return c;
}

ActuatorUseGoalConfig parse_actuator_use(const YamlNode& g, const TuningSpec& spec) {
  g.check_keys(with_common({"axes", "loops", "signals", "step_size", "fraction", "actuator_range",
                            "horizon_s", "max_total_variation", "peaks"}));
  ActuatorUseGoalConfig c;
  c.common = parse_common(g, true);
  c.axes = axis_list(g);
  c.signals = string_list(g, "signals");
  c.step_size = g.get_finite_double("step_size", c.step_size);
  c.fraction = g.get_finite_double("fraction", c.fraction);
  actuator_range(g, spec, c.actuator_lower, c.actuator_upper);
  c.horizon_s = g.get_finite_double("horizon_s", c.horizon_s);
  c.max_total_variation = g.get_finite_double("max_total_variation", c.max_total_variation);
  c.peaks = positive_int(g, "peaks", c.peaks);
  return c;
}

OvershootGoalConfig parse_overshoot(const YamlNode& g) {
  g.check_keys(with_common({"axes", "loops", "max_percent", "horizon_s", "peaks"}));
  OvershootGoalConfig c;
  c.common = parse_common(g, true);
  c.axes = axis_list(g);
  c.max_percent = g.get_finite_double("max_percent", c.max_percent);
  c.horizon_s = g.get_finite_double("horizon_s", c.horizon_s);
  c.peaks = positive_int(g, "peaks", c.peaks);
  return c;
}

VarianceGoalConfig parse_variance(const YamlNode& g) {
  g.check_keys(with_common({"inputs", "outputs", "input_variance", "max_variance"}));
  VarianceGoalConfig c;
  c.common = parse_common(g, true);
  c.inputs = string_list(g.required("inputs"));
  c.outputs = string_list(g.required("outputs"));
  c.input_variance = g.get_finite_double("input_variance", c.input_variance);
  c.max_variance = g.get_finite_double("max_variance", c.max_variance);
  return c;
}

RejectionGoalConfig parse_rejection(const YamlNode& g) {
  g.check_keys(with_common({"disturbance", "outputs", "bound", "peaks"}));
  RejectionGoalConfig c;
  c.common = parse_common(g, true);
  c.disturbance = g.required("disturbance").as_string();
  c.outputs = string_list(g, "outputs");
  c.profile = bound_points(g.required("bound"));
  c.peaks = positive_int(g, "peaks", c.peaks);
  return c;
}

TrackingGoalConfig parse_tracking(const YamlNode& g) {
  g.check_keys(with_common({"axes", "loops", "bound", "max_error", "peaks"}));
  TrackingGoalConfig c;
  c.common = parse_common(g, false);
  c.axes = axis_list(g);
  if (auto b = g.optional("bound")) {
    if (g.has("max_error")) g.required("max_error").fail("give either bound (the points) or max_error, not both");
    c.profile = bound_points(*b);
  } else {
    c.max_error = g.get_finite_double("max_error", c.max_error);
  }
  c.peaks = positive_int(g, "peaks", c.peaks);
  return c;
}

template <typename Config>
Config parse_loop_gain(const YamlNode& g) {
  g.check_keys(with_common({"points", "bound", "peaks"}));
  Config c;
  c.common = parse_common(g, true);
  c.points = string_list(g, "points");
  c.profile = bound_points(g.required("bound"));
  c.peaks = positive_int(g, "peaks", c.peaks);
  return c;
}

GoalConfig parse_goal(const YamlNode& g, const TuningSpec& spec) {
  g.expect_map();
  const YamlNode kind_node = g.required("kind");
  const std::string kind = kind_node.as_string();
  const auto& kinds = goal_kinds();
  if (kind == kinds[0]) return parse_margins(g);
  if (kind == kinds[1]) return parse_sensitivity(g);
  if (kind == kinds[2]) return parse_gain(g);
  if (kind == kinds[3]) return parse_feedforward_authority(g, spec);
  if (kind == kinds[4]) return parse_step_tracking(g);
  if (kind == kinds[5]) return parse_poles(g);
  if (kind == kinds[6]) return parse_stability(g);
  if (kind == kinds[7]) return parse_controller_poles(g);
  if (kind == kinds[8]) return parse_actuator_use(g, spec);
  if (kind == kinds[9]) return parse_overshoot(g);
  if (kind == kinds[10]) return parse_variance(g);
  if (kind == kinds[11]) return parse_rejection(g);
  if (kind == kinds[12]) return parse_tracking(g);
  if (kind == kinds[13]) return parse_loop_gain<MinLoopGainGoalConfig>(g);
  if (kind == kinds[14]) return parse_loop_gain<MaxLoopGainGoalConfig>(g);
  if (kind == kinds[15]) return parse_loop_gain<LoopShapeGoalConfig>(g);
  kind_node.fail(fmt::format("unknown goal kind '{}'{}", kind, did_you_mean(kind, kinds)));
}

GoalCommon& common_of(GoalConfig& config) {
  return std::visit([](auto& c) -> GoalCommon& { return c.common; }, config);
}

}  // namespace

void parse_goal_section(const YamlNode& root, TuningSpec& spec) {
  spec.goals.clear();
  std::set<std::string> names;
  std::map<std::string, int> next_number;  // per kind: the next number to try (0: none yet)
  bool has_stability = false;
  if (auto goals = root.optional("goals")) {
    goals->expect_sequence();
    // Explicit names first, so a default name never takes one given later.
    for (const YamlNode& g : goals->elements()) {
      if (g.is_map() && g.has("name")) {
        const std::string name = g.required("name").as_string();
        if (name.empty()) g.required("name").fail("a goal name must not be empty");
        if (!names.insert(name).second) {
          g.required("name").fail(fmt::format("goal name '{}' used twice", name));
        }
      }
    }
    for (const YamlNode& g : goals->elements()) {
      GoalConfig config = parse_goal(g, spec);
      GoalCommon& common = common_of(config);
      if (common.name.empty()) {
        // The kind, numbered from the second one of a kind on; each kind's
        // next number is kept, so naming n goals takes O(n log n).
        const std::string kind = goal_kind(config);
        int& next = next_number[kind];
        std::string name = kind;
        if (next > 0 || names.count(name) > 0) {
          next = std::max(next, 2);
          do {
            name = fmt::format("{}-{}", kind, next++);
          } while (names.count(name) > 0);
        } else {
          next = 2;
        }
        names.insert(name);
        common.name = name;
      }
      has_stability = has_stability || std::holds_alternative<StabilityGoalConfig>(config);
      spec.goals.push_back(std::move(config));
    }
  }
  // The implicit hard goal: every model's closed loop stable (with the
  // default minimum decay) unless the spec configures it.
  if (!has_stability) {
    StabilityGoalConfig implicit;
    implicit.common.name = names.count("stability") ? "stability-implicit" : "stability";
    implicit.common.location = root.where() + " (implicit stability goal)";
    spec.goals.push_back(implicit);
  }
}

}  // namespace aerotune::problem_detail

namespace aerotune {

std::vector<std::unique_ptr<Goal>> make_spec_goals(const TuningSpec& spec,
                                                   const Architecture& architecture) {
  std::vector<std::unique_ptr<Goal>> goals;
  goals.reserve(spec.goals.size());
  for (const GoalConfig& config : spec.goals) goals.push_back(make_goal(config, architecture));
  return goals;
}

GoalEvaluation evaluate_spec_goals(const TuningSpec& spec, const Architecture& architecture,
                                   const std::vector<std::unique_ptr<Goal>>& goals) {
  std::vector<const Goal*> pointers;
  for (const auto& g : goals) pointers.push_back(g.get());
  std::unique_ptr<GoalEvaluator> evaluator =
      make_goal_evaluator(architecture, pointers, spec.goal_context);
  const std::vector<int> tunables = architecture.tunable_parameters();
  const Eigen::VectorXd all = architecture.parameter_values();
  Eigen::VectorXd x(static_cast<int>(tunables.size()));
  for (std::size_t i = 0; i < tunables.size(); ++i) x[static_cast<int>(i)] = all[tunables[i]];
  return evaluate_goal_reports(architecture, pointers, *evaluator, x,
                               spec.tuning.feasibility_tolerance);
}

}  // namespace aerotune
