// The spec's `tuning:` map: TuneOptions fields under their own names (see
// tune/tune_options.hpp for meanings, units and defaults), plus the goal
// context's peak-refinement settings. Validated here, so a bad option is
// reported at its line rather than when the tune starts.
#include <fmt/format.h>

#include <limits>

#include "aerotune/core/suggest.hpp"
#include "problem/sections.hpp"

namespace aerotune::problem_detail {

namespace {

template <typename Parse>
void parse_enum(const YamlNode& t, const std::string& key, const std::vector<std::string>& names,
                Parse parse) {
  auto n = t.optional(key);
  if (!n) return;
  const std::string name = n->as_string();
  if (!parse(name)) {
    std::string list;
    for (const std::string& v : names) list += (list.empty() ? "" : ", ") + v;
    n->fail(fmt::format("unknown {} '{}'{} (one of {})", key, name, did_you_mean(name, names), list));
  }
}

int int_value(const YamlNode& t, const std::string& key, int fallback) {
  const long long v = t.get_int(key, fallback);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    t.required(key).fail("out of range");
  }
  return static_cast<int>(v);
}

}  // namespace

void parse_tuning_section(const YamlNode& root, TuningSpec& spec) {
  TuneOptions& o = spec.tuning;
  o = TuneOptions{};
  auto node = root.optional("tuning");
  if (!node) return;
  const YamlNode& t = *node;
  t.check_keys({"backend", "algorithm", "starts", "seed", "threads", "max_iterations",
                "max_evaluations", "max_time_s", "function_tolerance", "parameter_tolerance",
                "optimality_tolerance", "feasibility_tolerance", "soft_tolerance",
                "soft_tolerance_window", "stabilise_first", "scaling", "log_floor_fraction",
                "start_spread", "evaluation_errors", "refine_extra", "refine_fraction"});
  parse_enum(t, "backend", tune_backend_names(),
             [&](const std::string& n) { return parse_tune_backend(n, &o.backend); });
  parse_enum(t, "algorithm", nlopt_algorithm_names(),
             [&](const std::string& n) { return parse_nlopt_algorithm(n, &o.nlopt_algorithm); });
  parse_enum(t, "scaling", {"auto", "linear"},
             [&](const std::string& n) { return parse_parameter_scaling(n, &o.scaling); });
  parse_enum(t, "evaluation_errors", {"fail", "skip-start"}, [&](const std::string& n) {
    return parse_evaluation_error_policy(n, &o.evaluation_errors);
  });
  o.starts = int_value(t, "starts", o.starts);
  if (auto s = t.optional("seed")) {
    const long long seed = s->as_int();
    if (seed < 0) s->fail("must be >= 0");
    o.seed = static_cast<std::uint64_t>(seed);
  }
  o.threads = int_value(t, "threads", o.threads);
  o.max_iterations = int_value(t, "max_iterations", o.max_iterations);
  o.max_evaluations = int_value(t, "max_evaluations", o.max_evaluations);
  o.max_time_in_seconds = t.get_finite_double("max_time_s", o.max_time_in_seconds);
  o.function_tolerance = t.get_finite_double("function_tolerance", o.function_tolerance);
  o.parameter_tolerance = t.get_finite_double("parameter_tolerance", o.parameter_tolerance);
  o.optimality_tolerance = t.get_finite_double("optimality_tolerance", o.optimality_tolerance);
  o.feasibility_tolerance = t.get_finite_double("feasibility_tolerance", o.feasibility_tolerance);
  o.soft_tolerance = t.get_finite_double("soft_tolerance", o.soft_tolerance);
  o.soft_tolerance_window = int_value(t, "soft_tolerance_window", o.soft_tolerance_window);
  o.stabilise_first = t.get_bool("stabilise_first", o.stabilise_first);
  o.log_floor_fraction = t.get_finite_double("log_floor_fraction", o.log_floor_fraction);
  o.start_spread = t.get_finite_double("start_spread", o.start_spread);
  std::string message;
  if (!validate(o, &message)) t.fail(message);

  GoalContextOptions& c = spec.goal_context;
  c.refine_extra = int_value(t, "refine_extra", c.refine_extra);
  if (c.refine_extra < 0) t.required("refine_extra").fail("must be >= 0");
  c.refine_fraction = t.get_finite_double("refine_fraction", c.refine_fraction);
  if (!(c.refine_fraction >= 0.0 && c.refine_fraction <= 1.0)) {
    t.required("refine_fraction").fail("must lie in [0, 1]");
  }
}

}  // namespace aerotune::problem_detail
