#include "aerotune/problem/tuning_spec.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ctime>

#include "aerotune/blocks/factory.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/lti/analysis.hpp"
#include "aerotune/lti/discretize.hpp"
#include "problem/sections.hpp"

namespace aerotune {

namespace {

// Every plant input and output the diagram names exists in every model,
// else an InputError at the line that names it, suggesting from the model's
// inputs that no other axis uses yet (or its outputs).
void check_plant_signals(const SpecFile& s) {
  const auto check = [&](const std::vector<std::string>& names, const Channels& channels,
                         const SpecModel& m, bool inputs) {
    const std::vector<std::string> all = channel_names(channels);
    for (const std::string& name : names) {
      if (std::find(all.begin(), all.end(), name) != all.end()) continue;
      std::vector<std::string> free;
      for (const std::string& c : all) {
        if (!inputs || std::find(names.begin(), names.end(), c) == names.end()) free.push_back(c);
      }
      const auto where = s.plant_signal_locations.find(name);
      const std::string prefix = where == s.plant_signal_locations.end() ? "" : where->second + ": ";
      throw InputError(fmt::format("{}model '{}' has no {} '{}'{}; its {}{}: {}", prefix, m.name,
                                   inputs ? "input" : "output", name, did_you_mean(name, free),
                                   inputs ? "inputs" : "outputs",
                                   inputs && free.size() < all.size() ? " not used by another axis" : "",
                                   fmt::join(free, ", ")));
    }
  };
  for (const SpecModel& m : s.models) {
    check(s.diagram.plant_inputs, m.model.system.inputs(), m, true);
    check(s.diagram.plant_outputs, m.model.system.outputs(), m, false);
  }
}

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
  check_plant_signals(s);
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

Architecture build_architecture(const SpecFile& s) { return build_architecture(s, s.models); }

Architecture build_architecture(const SpecFile& s, const std::vector<SpecModel>& models) {
  std::vector<std::unique_ptr<Block>> plants;
  std::vector<std::string> names;
  const double ts = s.diagram.sample_time;
  for (const SpecModel& m : models) {
    StateSpace sys = m.model.system;
    if (!sys.is_discrete()) {
      // A pole that grows by more than double's range over one sample
      // (e^709) has no discrete model: the matrix exponential is not a
      // number, however its scaling and squaring rounds it.
      // An entry whose effect over one sample is beyond 1e10 leaves the
      // discrete model's rounding error (eps |A| Ts) above 1e-6 of its
      // entries: its poles are then numbers of no meaning.
      Eigen::Index row = 0, col = 0;
      const double largest_a =
          sys.num_states() > 0 ? sys.a().cwiseAbs().maxCoeff(&row, &col) : 0.0;
      if (!(largest_a * ts <= 1e10)) {
        throw InputError(fmt::format(
            "{}: model '{}': A[{}][{}] = {:.3g} 1/s is beyond what a sample time of {} s "
            "represents (|A_ij| Ts <= 1e10); check the model's units and entries",
            m.path, m.name, row, col, sys.a()(row, col), ts));
      }
      const double fastest = sys.num_states() > 0 ? spectral_abscissa(sys) : 0.0;
      if (!(fastest * ts < 700.0)) {
        throw InputError(fmt::format(
            "{}: model '{}' has a pole with Re s = {:.3g} 1/s: over one sample of {} s it grows by "
            "e^{:.3g}, beyond what any number represents (non-finite discrete model); check the "
            "model's units and entries",
            m.path, m.name, fastest, ts, fastest * ts));
      }
      DiscretizationOptions opt;
      opt.method = s.plant.discretization;
      sys = discretize(sys, ts, opt);
    }
    if (s.plant.computation_delay_samples > 0) {
      sys = add_input_delay(sys, s.plant.computation_delay_samples);
    }
    // A model whose entries are beyond what the sample rate can represent
    // (the matrix exponential overflows) is bad input, not a design.
    if (!sys.a().allFinite() || !sys.b().allFinite() || !sys.c().allFinite() ||
        !sys.d().allFinite()) {
      const StateSpace& given = m.model.system;
      const double largest = std::max({given.a().size() ? given.a().cwiseAbs().maxCoeff() : 0.0,
                                       given.b().size() ? given.b().cwiseAbs().maxCoeff() : 0.0,
                                       given.c().size() ? given.c().cwiseAbs().maxCoeff() : 0.0});
      throw InputError(fmt::format(
          "{}: model '{}' sampled at {} s has non-finite matrices (its largest entry is {:.3g}): "
          "the model's dynamics are beyond what the controller's rate can represent",
          m.path, m.name, ts, largest));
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

AnalysisOptions analysis_options(const TuningSpec& spec) {
  AnalysisOptions o;
  o.grid_rad_s = frequency_grid_rad_s(spec);
  o.min_decay = 0.0;
  return o;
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
