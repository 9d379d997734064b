// Tuning spec files (YAML): the models, the controller architecture (a
// template with an axis table, or explicit blocks and signals), the
// frequency grid, the goals and the tuning options. Schema:
// docs/spec-format.md. Paths inside a spec are relative to the spec file.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/cascaded_inner_loop.hpp"
#include "aerotune/architecture/diagram.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "aerotune/goals/goal_factory.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/spec/model_file.hpp"
#include "aerotune/tune/tune.hpp"
#include "aerotune/tune/tune_options.hpp"

namespace aerotune {

struct SpecModel {
  std::string name;  // as the spec names it (defaults to the model file's name)
  std::string path;  // resolved path of the model file
  Model model;
};

struct PlantSettings {
  DiscretizationMethod discretization = DiscretizationMethod::kZeroOrderHold;
  int computation_delay_samples = 0;  // whole samples of input delay (flight computer)
};

struct FrequencyGridSettings {
  double from_hz = 0.01;  // lowest grid frequency (Hz), > 0
  // Highest grid frequency (Hz); default 0.999 x Nyquist ("just below Nyquist").
  std::optional<double> to_hz;
  int points = 400;  // log-spaced points, >= 2
};

struct TuningSpec {
  std::string path;  // the spec file as given
  std::string hash;  // content_hash() of its bytes
  std::string name;
  std::string description;
  std::vector<SpecModel> models;
  PlantSettings plant;
  // The template table when the architecture came from one (for `spec
  // expand` and the sweep, which moves wn); the expanded diagram always.
  std::optional<CascadedInnerLoopSpec> template_table;
  Diagram diagram;
  FrequencyGridSettings grid;
  // `goals:` in file order, each named (a goal without a name gets its kind,
  // numbered from the second of a kind: "margins", "margins-2"), then the
  // implicit stability goal unless the list has a `kind: stability` entry.
  std::vector<GoalConfig> goals;
  // `tuning:`; defaults where absent. `progress` is never set by a spec.
  TuneOptions tuning;
  // The goals' grid (= `grid`) and peak refinement (`tuning.refine_*`).
  GoalContextOptions goal_context;
};

// Reads, validates and expands a spec (models loaded, blocks built); throws
// InputError "file:line: key.path: message" on any problem.
TuningSpec load_tuning_spec(const std::string& path);
TuningSpec parse_tuning_spec(const std::string& text, const std::string& source);

// The architecture of the spec around every model's plant (discretised at
// the controller rate as the spec says).
Architecture build_architecture(const TuningSpec& spec);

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

// The frequency grid (rad/s) of the spec for the architecture's sample time.
std::vector<double> frequency_grid_rad_s(const TuningSpec& spec);

// The explicit form of a diagram as spec YAML (`architecture:` section),
// loadable in place of the template (`aerotune spec expand`).
std::string diagram_to_yaml(const Diagram& diagram);

}  // namespace aerotune
