// Tunes a spec from C++ with the installed library: one start, then every
// tunable gain as a hexadecimal float (every bit).
#include <aerotune/aerotune.hpp>

#include <cstdio>

int main(int argc, char** argv) try {
  const aerotune::TuningSpec spec = aerotune::load_tuning_spec(argc > 1 ? argv[1] : "spec.yaml");
  const aerotune::Architecture architecture = aerotune::build_architecture(spec);
  const auto goals = aerotune::make_spec_goals(spec, architecture);
  aerotune::TuneOptions options = spec.tuning;
  options.starts = 1;
  const aerotune::TuneResult result = aerotune::tune(architecture, goals, options, spec.goal_context);
  std::printf("%s\n", result.summary.brief_report().c_str());
  for (int p = 0; p < architecture.num_parameters(); ++p) {
    std::printf("%s %a\n", architecture.parameter_ref(p).name.c_str(), result.parameters(p));
  }
  return result.summary.feasible ? 0 : 1;
} catch (const aerotune::Error& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
