// Closed-loop analysis of an architecture on every model: poles and
// stability; loop-at-a-time margins at each analysis point (every other loop
// closed); peak |S| and |T|; the step response of each axis's command.
//
// An unstable design is analysed, not rejected: its poles and stability are
// reported with the axes whose command excites an unstable pole that their
// outputs show; margins (which describe a stable loop) and the step metrics
// of a diverging axis are absent, each with a note saying why.
#pragma once

#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/lti/analysis.hpp"
#include "aerotune/lti/margins.hpp"
#include "aerotune/lti/step_metrics.hpp"

namespace aerotune {

struct AnalysisOptions {
  // Frequency grid (rad/s, ascending, inside (0, pi/Ts)) for the margins;
  // crossings and peaks are refined on the exact response.
  std::vector<double> grid_rad_s;
  // Length of the simulated command step (s) for the step metrics.
  double step_horizon_s = 10.0;
  // Command step size (units of the command, e.g. rad).
  double step_size = 1.0;
  // Stability requires every pole's decay rate >= min_decay (1/s).
  double min_decay = 0.0;
  LoopMarginOptions margins;
};

struct ModelAnalysis {
  int model = 0;
  bool stable = false;           // with the options' min_decay
  double spectral_radius = 0.0;  // max |z| of the closed loop
  double min_decay_rate = 0.0;   // min over poles of -Re(s) (1/s), s = log(z)/Ts
  std::vector<Pole> poles;
  // Axes whose command excites an unstable pole that their controlled
  // variable or actuator shows (empty when the closed loop is stable).
  std::vector<std::string> unstable_axes;
};

struct LoopAnalysis {
  std::string point;
  int model = 0;
  // False when the closed loop is unstable: the margins are then left at
  // their defaults and mean nothing; `note` says why.
  bool valid = true;
  std::string note;
  LoopMargins margins;
};

struct StepAnalysis {
  std::string axis;
  int model = 0;
  // False when the step diverges (the axis sees an unstable pole): the
  // metrics mean nothing; `note` says why.
  bool valid = true;
  std::string note;
  StepMetrics metrics;  // of the controlled variable; peak_actuator of the axis's actuator
};

struct ArchitectureAnalysis {
  std::vector<ModelAnalysis> models;
  std::vector<LoopAnalysis> loops;  // point-major, then model
  std::vector<StepAnalysis> steps;  // axis-major, then model
};

// Throws InputError for an empty grid or a loop without a command.
ArchitectureAnalysis analyze_architecture(const Architecture& architecture,
                                          const AnalysisOptions& options);
// The same, the margins' evaluator sharing the plant's grid responses of
// `plant_source` (an evaluator of `architecture` on options.grid_rad_s with
// every model; else it is not used) instead of computing them again: the
// same numbers, bit for bit.
ArchitectureAnalysis analyze_architecture(const Architecture& architecture,
                                          const AnalysisOptions& options,
                                          const ClosedLoopFrequencyResponse* plant_source);

}  // namespace aerotune
