#include "aerotune/problem/tuning_spec.hpp"

#include <fmt/format.h>

#include <cmath>
#include <ctime>

#include "aerotune/blocks/factory.hpp"
#include "aerotune/lti/discretize.hpp"
#include "problem/sections.hpp"

namespace aerotune {

namespace {

// The sections above the file layer, read into the spec; then the
// architecture and every goal built once, so that every diagram or goal
// error surfaces at load time, located.
TuningSpec assembled(SpecFile file) {
  TuningSpec s;
  static_cast<SpecFile&>(s) = std::move(file);
  const io::YamlNode& root = *s.root;
  problem_detail::parse_goal_section(root, s);
  problem_detail::parse_tuning_section(root, s);
  s.goal_context.grid = s.grid;  // the goals' frequency grid is the spec's
  const Architecture built =
      io::rethrow_located(root.required("architecture"), [&] { return build_architecture(s); });
  make_spec_goals(s, built);
  return s;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

TuningSpec parse_tuning_spec(const std::string& text, const std::string& source) {
  return assembled(parse_spec_file(text, source));
}

TuningSpec load_tuning_spec(const std::string& path) { return assembled(load_spec_file(path)); }

Architecture build_architecture(const SpecFile& s) {
  std::vector<std::unique_ptr<Block>> plants;
  std::vector<std::string> names;
  const double ts = s.diagram.sample_time;
  for (const SpecModel& m : s.models) {
    StateSpace sys = m.model.system;
    if (!sys.is_discrete()) {
      DiscretizationOptions opt;
      opt.method = s.plant.discretization;
      sys = discretize(sys, ts, opt);
    }
    if (s.plant.computation_delay_samples > 0) {
      sys = add_input_delay(sys, s.plant.computation_delay_samples);
    }
    BlockSpec spec;
    spec.type = "plant";
    spec.name = "plant";
    spec.sample_time = ts;
    spec.model = sys;
    plants.push_back(make_block(spec));
    names.push_back(m.name);
  }
  return Architecture(s.diagram, std::move(plants), names);
}

std::vector<double> frequency_grid_rad_s(const TuningSpec& s) {
  return frequency_grid_rad_s(s.goal_context.grid, s.diagram.sample_time);
}

GainsFile tuned_gains_file(const TuningSpec& spec, const Architecture& architecture,
                           const TuneOptions& options, const GoalEvaluation& goals) {
  GainsFile g = gains_from_architecture(architecture);
  g.spec_path = spec.path;
  g.spec_hash = spec.hash;
  g.engine_version = std::string("aerotune ") + AEROTUNE_VERSION;
  g.seed = options.seed;
  g.backend = options.backend == TuneBackend::kNlopt
                  ? fmt::format("nlopt-{}", to_string(options.nlopt_algorithm))
                  : std::string(to_string(options.backend));
  g.created_utc = utc_now();
  if (std::isfinite(goals.soft)) g.soft = goals.soft;
  if (std::isfinite(goals.hard)) g.hard = goals.hard;
  g.feasible = goals.feasible;
  for (const GoalReport& r : goals.goals) {
    g.goals.push_back({r.name, r.kind, r.model_name, r.hard, r.value});
  }
  return g;
}

}  // namespace aerotune
