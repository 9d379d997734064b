#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>
#include <nlopt.hpp>
#include <stdexcept>

#include "tune/backend.hpp"

namespace aerotune::tune_detail {

namespace {

struct NloptData {
  EpigraphProblem* problem = nullptr;
  nlopt::opt* opt = nullptr;
  // The solver sees tau = t / t_scale (CCSA: its trust radius for a
  // variable without bounds is 1, so tau's unit must be how far t moves).
  double t_scale = 1.0;
  std::vector<double> z;  // (y, t) for the problem
  std::string failure;    // an error in the adapter itself
  // Trial points with a non-finite goal value (an unstable loop's step
  // response overflowing, say) are rejected rather than ending the run:
  // NLopt sees constraints violated by kRejected and backtracks. Only a run
  // of kMaxRejections of them in a row stops the start.
  int rejected = 0, rejected_in_a_row = 0;
  std::string first_rejection;
};

constexpr double kRejected = 1e20;
constexpr int kMaxRejections = 10;

// Objective t: its gradient is the last unit vector.
double objective(unsigned n, const double* z, double* grad, void* /*data*/) {
  if (grad != nullptr) {
    for (unsigned i = 0; i + 1 < n; ++i) grad[i] = 0.0;
    grad[n - 1] = 1.0;
  }
  return z[n - 1];
}

void fill(unsigned m, double* result, unsigned n, double* grad, double value) {
  for (unsigned r = 0; r < m; ++r) result[r] = value;
  if (grad != nullptr) {
    for (unsigned k = 0; k < m * n; ++k) grad[k] = 0.0;
  }
}

void constraints(unsigned m, double* result, unsigned n, const double* z, double* grad,
                 void* data_) {
  auto* data = static_cast<NloptData*>(data_);
  try {
    for (unsigned i = 0; i + 1 < n; ++i) data->z[i] = z[i];
    data->z[n - 1] = data->t_scale * z[n - 1];
    const auto status = data->problem->evaluate(data->z.data(), grad != nullptr);
    if (status == EpigraphProblem::Status::kOk) {
      data->rejected_in_a_row = 0;
      data->problem->constraints(data->z.data(), result);
      if (grad != nullptr) {
        data->problem->jacobian(grad);
        for (unsigned r = 0; r < m; ++r) grad[r * n + n - 1] *= data->t_scale;
      }
      return;
    }
    if (status == EpigraphProblem::Status::kNonFinite) {
      if (data->rejected == 0) data->first_rejection = data->problem->non_finite_message();
      ++data->rejected;
      if (++data->rejected_in_a_row < kMaxRejections) {
        fill(m, result, n, grad, kRejected);
        return;
      }
      data->problem->request_stop(
          StopReason::kNonFinite,
          fmt::format("{} ({} trial points in a row had non-finite values)",
                      data->problem->non_finite_message(), data->rejected_in_a_row));
    }
  } catch (const std::exception& e) {  // the adapter itself (bad_alloc, ...)
    data->failure = e.what();
  } catch (...) {
    data->failure = "unknown exception in the NLopt adapter";
  }
  fill(m, result, n, grad, std::numeric_limits<double>::infinity());
  data->opt->force_stop();
}

}  // namespace

BackendOutcome solve_with_nlopt(EpigraphProblem& problem, const TuneOptions& options,
                                std::vector<double>& z) {
  BackendOutcome outcome;
  const unsigned nv = static_cast<unsigned>(problem.num_variables());
  const unsigned m = static_cast<unsigned>(problem.num_constraints());
  const nlopt::algorithm algorithm =
      options.nlopt_algorithm == NloptAlgorithm::kCcsaq ? nlopt::LD_CCSAQ : nlopt::LD_SLSQP;
  NloptData data;
  data.problem = &problem;
  data.z.resize(nv);
  if (algorithm == nlopt::LD_CCSAQ) data.t_scale = 10.0 * std::max(1.0, std::abs(z[nv - 1]));
  try {
    nlopt::opt opt(algorithm, nv);
    data.opt = &opt;
    std::vector<double> lower(nv), upper(nv);
    problem.variable_bounds(lower.data(), upper.data());

    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(objective, nullptr);
    opt.add_inequality_mconstraint(constraints, &data,
                                   std::vector<double>(m, options.feasibility_tolerance));
    if (algorithm == nlopt::LD_CCSAQ) {
      // CCSA solves a dual subproblem per inner iteration to 1e-14 with up
      // to 1e5 evaluations by default: with an infeasible start (dual
      // bounds 1e40) that dominates everything. A modest budget suffices.
      opt.set_param("dual_maxeval", 1000);
      opt.set_param("dual_ftol_rel", 1e-12);
    }
    opt.set_ftol_rel(options.function_tolerance);
    opt.set_xtol_rel(options.parameter_tolerance);
    opt.set_xtol_abs(std::vector<double>(nv, options.parameter_tolerance));
    double f = 0.0;
    z[nv - 1] /= data.t_scale;
    struct Unscale {  // z back in problem units however optimize() ends
      std::vector<double>& z;
      double scale;
      ~Unscale() { z.back() *= scale; }
    } unscale{z, data.t_scale};
    try {
      const nlopt::result result = opt.optimize(z, f);
      switch (result) {
        case nlopt::MAXEVAL_REACHED: outcome.termination = TuneTermination::kMaxEvaluations; break;
        case nlopt::MAXTIME_REACHED: outcome.termination = TuneTermination::kMaxTime; break;
        default: outcome.termination = TuneTermination::kConverged; break;
      }
    } catch (const nlopt::forced_stop&) {
      outcome.termination = termination_for(problem.stop_reason());
      outcome.message = problem.stop_message();
      if (problem.stop_reason() == StopReason::kEvaluationError) {
        outcome.error = StartError::kEvaluationFailed;
      } else if (problem.stop_reason() == StopReason::kNone) {
        outcome.termination = TuneTermination::kStopped;
        outcome.error = data.failure.empty() ? StartError::kNone : StartError::kSolverFailed;
        outcome.message = data.failure.empty() ? "NLopt stopped" : data.failure;
      }
    } catch (const nlopt::roundoff_limited&) {
      outcome.termination = TuneTermination::kRoundoffLimited;
      outcome.message = "NLopt: roundoff limited";
    } catch (const std::invalid_argument& e) {
      outcome.termination = TuneTermination::kNumericalFailure;
      outcome.error = StartError::kSolverFailed;
      outcome.message = fmt::format("NLopt rejected the problem: {}", e.what());
    } catch (const std::bad_alloc&) {
      outcome.termination = TuneTermination::kNumericalFailure;
      outcome.error = StartError::kSolverFailed;
      outcome.message = "NLopt ran out of memory";
    } catch (const std::runtime_error& e) {
      outcome.termination = TuneTermination::kNumericalFailure;
      outcome.message = fmt::format("NLopt {} failed: {}", opt.get_algorithm_name(), e.what());
    }
  } catch (const std::exception& e) {  // setting the problem up
    outcome.termination = TuneTermination::kNumericalFailure;
    outcome.error = StartError::kSolverFailed;
    outcome.message = fmt::format("NLopt set-up failed: {}", e.what());
  }
  if (data.rejected > 0 && problem.stop_reason() != StopReason::kNonFinite) {
    outcome.message += fmt::format("{}{} trial point{} rejected for non-finite values (first: {})",
                                   outcome.message.empty() ? "" : "; ", data.rejected,
                                   data.rejected == 1 ? "" : "s", data.first_rejection);
  }
  // One gradient evaluation per major iteration, after the start point's.
  outcome.iterations = std::max(0, problem.gradient_evaluations() - 1);
  return outcome;
}

}  // namespace aerotune::tune_detail
