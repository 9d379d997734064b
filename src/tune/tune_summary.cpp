#include "aerotune/tune/tune_summary.hpp"

#include <fmt/format.h>

#include <cmath>

namespace aerotune {

const char* to_string(TuneTermination termination) {
  switch (termination) {
    case TuneTermination::kConverged: return "converged";
    case TuneTermination::kSoftTolerance: return "soft_tolerance";
    case TuneTermination::kRoundoffLimited: return "roundoff_limited";
    case TuneTermination::kMaxIterations: return "max_iterations";
    case TuneTermination::kMaxEvaluations: return "max_evaluations";
    case TuneTermination::kMaxTime: return "max_time";
    case TuneTermination::kInfeasible: return "infeasible";
    case TuneTermination::kStopped: return "stopped";
    case TuneTermination::kNumericalFailure: return "numerical_failure";
    case TuneTermination::kNotRun: return "not_run";
  }
  return "unknown";
}

const char* to_string(StartError error) {
  switch (error) {
    case StartError::kNone: return "none";
    case StartError::kEvaluationFailed: return "evaluation_failed";
    case StartError::kSolverFailed: return "solver_failed";
  }
  return "unknown";
}

namespace {

// A value, or what stands for it (never a made-up number).
std::string value_text(double v, const char* none) {
  if (std::isnan(v)) return none;
  return fmt::format("{:.4g}", v);
}

}  // namespace

std::string TuneSummary::brief_report() const {
  return fmt::format("soft {}, hard {} ({}), best start {} of {} ({}), {} evaluations, {:.3g} s",
                     value_text(soft, "none"), value_text(hard, "none"),
                     feasible ? "feasible" : "infeasible", best_start, starts.size(),
                     to_string(termination), evaluations, total_time_s);
}

std::string TuneSummary::full_report() const {
  std::string out = brief_report() + "\n";
  if (!message.empty()) out += message + "\n";
  out += fmt::format("backend {}{}, {} tunable parameters, {} constraints, {} threads, seed {}\n",
                     to_string(backend),
                     backend == TuneBackend::kNlopt
                         ? fmt::format(" ({})", to_string(nlopt_algorithm))
                         : std::string(),
                     num_parameters, num_constraints, threads, seed);
  out += fmt::format("time: setup {:.3g} s, solve {:.3g} s, analysis {:.3g} s, total {:.3g} s\n",
                     setup_time_s, solve_time_s, analysis_time_s, total_time_s);
  out += fmt::format("iterations {}, evaluations {} ({} with gradient)\n", iterations, evaluations,
                     gradient_evaluations);
  out += "starts:\n";
  for (const StartSummary& s : starts) {
    out += fmt::format("  {:3d} {:18s} soft {:>8s} hard {:>8s} {:10s} it {:4d} ev {:5d} {:.3g} s",
                       s.index, to_string(s.termination), value_text(s.soft, "-"),
                       value_text(s.hard, "-"), s.feasible ? "feasible" : "infeasible",
                       s.iterations, s.evaluations, s.time_s);
    if (s.error != StartError::kNone) out += fmt::format(" error {}", to_string(s.error));
    if (!s.message.empty()) out += " (" + s.message + ")";
    out += "\n";
  }
  out += "goals at the best point:\n";
  for (const GoalReport& g : goals) {
    out += fmt::format("  {:4s} {:24s} {:14s} {:16s} {:>10s} {}", g.hard ? "hard" : "soft", g.name,
                       g.kind, g.model_name, value_text(g.value, "NaN"), g.met ? "met" : "NOT MET");
    if (!g.where.empty()) out += " at " + g.where;
    out += "\n";
  }
  return out;
}

}  // namespace aerotune
