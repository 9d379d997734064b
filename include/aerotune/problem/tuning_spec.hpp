// A tuning problem assembled from a spec file: the file's models and
// architecture (io/spec_file.hpp) with its goals and tuning options read
// into the goal and tuner layers' own types, the architecture built around
// every model's plant, and the goals built on it. Schema:
// docs/spec-format.md.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/architecture/architecture.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "aerotune/goals/goal_factory.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/io/spec_file.hpp"
#include "aerotune/tune/tune.hpp"
#include "aerotune/tune/tune_options.hpp"

namespace aerotune {

struct TuningSpec : SpecFile {
  // `goals:` in file order, each named (a goal without a name gets its kind,
  // numbered from the second of a kind: "margins", "margins-2"), then the
  // implicit stability goal unless the list has a `kind: stability` entry.
  std::vector<GoalConfig> goals;
  // `tuning:`; defaults where absent. `progress` is never set by a spec.
  TuneOptions tuning;
  // The goals' grid (the file's `frequency_grid`) and peak refinement
  // (`tuning.refine_*`).
  GoalContextOptions goal_context;
};

// Reads, validates and assembles a spec (models loaded, blocks built, every
// goal built once on the architecture); throws InputError
// "file:line: key.path: message" on any problem.
TuningSpec load_tuning_spec(const std::string& path);
TuningSpec parse_tuning_spec(const std::string& text, const std::string& source);

// The architecture of the spec around every model's plant (discretised at
// the controller rate as the spec says).
Architecture build_architecture(const SpecFile& spec);
// The same around `models` instead of the spec's own (e.g. a spec model at
// other parameter values), without copying the spec.
Architecture build_architecture(const SpecFile& spec, const std::vector<SpecModel>& models);

// The spec's goals, built on `architecture` (one of build_architecture(spec)).
// Throws InputError located at the goal's entry for names the architecture
// does not know (load_tuning_spec has already checked this once).
std::vector<std::unique_ptr<Goal>> make_spec_goals(const TuningSpec& spec,
                                                   const Architecture& architecture);

// Every spec goal on every model at `architecture`'s current values, by the
// evaluator and grid a tune's final analysis uses (so `analyze --gains` of a
// tune's gains file reproduces its numbers bit for bit).
GoalEvaluation evaluate_spec_goals(const TuningSpec& spec, const Architecture& architecture,
                                   const std::vector<std::unique_ptr<Goal>>& goals);

// The frequency grid (rad/s) of the spec for the architecture's sample time:
// the goals' grid, on which analyze measures the margins too.
std::vector<double> frequency_grid_rad_s(const TuningSpec& spec);

// The options `analyze` measures with: margins on the spec's grid, every
// pole's decay >= 0 for stability.
AnalysisOptions analysis_options(const TuningSpec& spec);

// A tuned design's gains file: gains_from_architecture(architecture), the
// provenance (spec path and hash, engine version, the options' seed and
// backend, the time now, UTC) and the result and goal values of `goals`
// (evaluated at these gains).
GainsFile tuned_gains_file(const TuningSpec& spec, const Architecture& architecture,
                           const TuneOptions& options, const GoalEvaluation& goals);

}  // namespace aerotune
