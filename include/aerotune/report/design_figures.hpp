// The figures of a design report, as data for the report page
// (report_page.hpp draws them): what systune's viewGoal shows for each goal,
// and the loop Bode plot at each analysis point. Everything is computed
// here, by the engine; the page only draws it. The figure format is
// described in docs/report.md.
//
// Goal figures (one per spec goal, id "goal-<index in spec.goals>"), every
// model the goal applies to as its own curve, the goal's worst point on
// each model marked where the goal report (`goals`) says it lies:
//   margins                 disk method: |S - 1/2| against the disk bound
//                           1/alpha per analysis point; both methods: the
//                           Nichols plot of L = 1/S - 1 with the region the
//                           required margins exclude
//   sensitivity             |S| (dB) against its bound profile per point
//   gain                    |H| (dB) against its bound per signal pair
//   step_tracking           y against the reference y_ref per axis, the
//                           tracking gap shaded
//   feedforward_authority   u_ff and the actuator command for the goal's
//                           step, against the limit and the actuator range
//   poles, stability        the closed-loop poles s = log(z)/Ts, the region
//                           the goal excludes shaded
// Loop figures (id "loop-<point>"): |L| and the phase of L with the gain
// and phase margins at every crossover of `analysis` (the numbers
// `aerotune analyze` reports) marked.
#pragma once

#include <nlohmann/json.hpp>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/architecture/architecture.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/tune/tune.hpp"

namespace aerotune {

// `architecture` at the gains analysed (build_architecture(spec) with the
// gains applied); `goals` = evaluate_spec_goals at those gains; `analysis`
// = analyze_architecture on the spec's grid. Returns the goal figures then
// the loop figures. Throws InputError for a goal whose signals the
// architecture does not know (load_tuning_spec has checked them already).
nlohmann::ordered_json design_figures(const TuningSpec& spec, const Architecture& architecture,
                                      const GoalEvaluation& goals,
                                      const ArchitectureAnalysis& analysis);

}  // namespace aerotune
