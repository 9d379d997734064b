// The optimiser on closed-form problems whose optimum is known: every start
// of every backend must find it; the run must be bitwise reproducible on any
// thread count; failures inside evaluations must stop it cleanly.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "aerotune/core/error.hpp"
#include "aerotune/tune/tune.hpp"
#include "tune/analytic_goals.hpp"

namespace aerotune {
namespace {

using testing::AnalyticProblem;
using testing::linear;
using testing::not_finite_beyond;
using testing::padding;
using testing::parameter_architecture;
using testing::quadratic;

struct BackendCase {
  const char* name;
  TuneBackend backend;
  NloptAlgorithm algorithm;
  // On the optimum's coordinates. SLSQP and CCSA stop on the change in the
  // objective t, which is second order in a step along an active
  // constraint: their x is accurate to about sqrt(function_tolerance).
  double x_tol;
  // On a value: second order in x along the constraint, but first order in
  // its violation, which the solvers allow up to feasibility_tolerance.
  double value_tol;
};

std::ostream& operator<<(std::ostream& os, const BackendCase& c) { return os << c.name; }

class TuneAnalytic : public ::testing::TestWithParam<BackendCase> {
 protected:
  TuneOptions options(int starts) const {
    TuneOptions o;
    o.backend = GetParam().backend;
    o.nlopt_algorithm = GetParam().algorithm;
    o.starts = starts;
    o.seed = 7;
    o.threads = 1;
    return o;
  }
};

// Minimise (x - 3)^2 + (y - 3)^2 over two models inside the circle
// x^2 + y^2 <= 4, with x, y in [0.1, 10] (log-scaled). Optimum (sqrt 2,
// sqrt 2), soft (3 - sqrt 2)^2 / 2 on model 0 (model 1 has half the value).
AnalyticProblem circle_problem() {
  AnalyticProblem p;
  p.add("track", false, {0, 1}, {{quadratic(3, 3, 0.25)}, {quadratic(3, 3, 0.125)}});
  // (x^2 + y^2) / 4 <= 1, (x - y) / 5 <= 1 (never active), and a padding piece.
  p.add("circle", true, {0}, {{quadratic(0, 0, 0.25), linear(0.2, -0.2, 0.0), padding()}});
  return p;
}

TEST_P(TuneAnalytic, CircleOptimumFromEveryStart) {
  const Architecture arch = parameter_architecture({{5.0, 0.1, 10.0}, {0.5, 0.1, 10.0}}, 2);
  const AnalyticProblem p = circle_problem();
  const TuneResult r = tune(arch, p.goal_pointers(), p.factory(), options(4));
  const double tol = GetParam().x_tol;
  const double vtol = GetParam().value_tol;
  // The solvers aim at hard <= 1 - feasibility_tolerance: the circle's
  // radius is 2 sqrt(bound), the optimum x = y = sqrt(2 bound).
  const double bound = 1.0 - options(4).feasibility_tolerance;
  const double x_opt = std::sqrt(2.0 * bound);
  const double expected_soft = std::pow(3.0 - x_opt, 2) / 2.0;
  for (const StartSummary& s : r.summary.starts) {
    SCOPED_TRACE(::testing::Message() << "start " << s.index << " " << to_string(s.termination)
                                      << " " << s.message);
    EXPECT_TRUE(s.feasible);
    EXPECT_NEAR(s.best_values[0], x_opt, tol);
    EXPECT_NEAR(s.best_values[1], x_opt, tol);
    EXPECT_NEAR(s.soft, expected_soft, vtol);
  }
  EXPECT_TRUE(r.summary.feasible);
  EXPECT_NEAR(r.summary.soft, expected_soft, vtol);
  EXPECT_NEAR(r.summary.hard, bound, tol);
  EXPECT_LE(r.summary.hard, 1.0);
  EXPECT_EQ(r.tunable_values.size(), 2);
  EXPECT_EQ(r.summary.num_constraints, 2 + 3);
  // Every goal on every model is reported at the best point.
  ASSERT_EQ(r.summary.goals.size(), 3u);
  EXPECT_EQ(r.summary.goals[0].model_name, "m0");
  EXPECT_EQ(r.summary.goals[1].model_name, "m1");
  EXPECT_NEAR(r.summary.goals[1].value, expected_soft / 2.0, vtol);
  EXPECT_EQ(r.summary.worst_hard, 2);
  // The parameter vector is the architecture's, with the tuned values in place.
  Architecture tuned = arch;
  tuned.set_parameter_values(r.parameters);
  EXPECT_EQ(tuned.parameter_values()[tuned.parameter_index("g0.k")], r.tunable_values[0]);
}

// Minimise max((x - 2)^2 + y^2, (x + 2)^2 + y^2) subject to y >= 1: the
// optimum (0, 1) sits on the kink of the max and on the constraint; soft 5.
AnalyticProblem kink_problem() {
  AnalyticProblem p;
  p.add("minimax", false, {0}, {{quadratic(2, 0, 1.0), quadratic(-2, 0, 1.0)}});
  p.add("floor", true, {0}, {{linear(0.0, -1.0, 2.0)}});
  return p;
}

TEST_P(TuneAnalytic, MinimaxKinkOnConstraintFromEveryStart) {
  const Architecture arch = parameter_architecture({{3.0, -5.0, 5.0}, {4.0, -5.0, 5.0}});
  const AnalyticProblem p = kink_problem();
  const TuneResult r = tune(arch, p.goal_pointers(), p.factory(), options(4));
  const double tol = GetParam().x_tol;
  for (const StartSummary& s : r.summary.starts) {
    SCOPED_TRACE(::testing::Message() << "start " << s.index << " " << to_string(s.termination)
                                      << " " << s.message);
    EXPECT_NEAR(s.best_values[0], 0.0, tol);
    EXPECT_NEAR(s.best_values[1], 1.0, tol);
  }
  EXPECT_NEAR(r.summary.soft, 5.0, 10 * tol);
  EXPECT_TRUE(r.summary.feasible);
}

TEST_P(TuneAnalytic, UnboundedParameters) {
  // The same problem with no bounds (the blocks' default +-1e300): scaled
  // by max(|x0|, 1), starts drawn around the start values.
  const Architecture arch = parameter_architecture({{3.0, -1e300, 1e300}, {4.0, -1e300, 1e300}});
  const AnalyticProblem p = kink_problem();
  const TuneResult r = tune(arch, p.goal_pointers(), p.factory(), options(3));
  const double tol = GetParam().x_tol;
  EXPECT_NEAR(r.tunable_values[0], 0.0, tol);
  EXPECT_NEAR(r.tunable_values[1], 1.0, tol);
  for (const StartSummary& s : r.summary.starts) {
    EXPECT_LE(std::abs(s.start_values[0] - 3.0), 3.0 + 1e-12);
    EXPECT_LE(std::abs(s.start_values[1] - 4.0), 4.0 + 1e-12);
  }
}

TEST_P(TuneAnalytic, HardGoalsOnlyMinimisesLargestHardValue) {
  // max(x^2 + y^2, (x - 1)^2 + y^2) is smallest at (1/2, 0): 1/4.
  const Architecture arch = parameter_architecture({{-1.5, -2.0, 2.0}, {1.0, -2.0, 2.0}});
  AnalyticProblem p;
  p.add("near-origin", true, {0}, {{quadratic(0, 0, 1.0)}});
  p.add("near-one", true, {0}, {{quadratic(1, 0, 1.0)}});
  const TuneResult r = tune(arch, p.goal_pointers(), p.factory(), options(3));
  const double tol = GetParam().x_tol;
  EXPECT_NEAR(r.tunable_values[0], 0.5, tol);
  EXPECT_NEAR(r.tunable_values[1], 0.0, tol);
  EXPECT_NEAR(r.summary.hard, 0.25, tol);
  EXPECT_TRUE(std::isnan(r.summary.soft));
  EXPECT_TRUE(r.summary.feasible);
}

// A soft goal that is not finite where the stabilising goal fails badly
// (x > 1.5), like the step response of an unstable loop: soft
// 1 + (x - 1/2)^2 + (y - 1/2)^2, stabilising hard goal x <= 1. From x = 3
// the whole problem cannot even be evaluated; stabilising first reaches
// x <= 1 on the stabilising goal alone, then the optimum (1/2, 1/2).
TEST_P(TuneAnalytic, StabiliseFirstFromAStartWhereSoftGoalsAreNotFinite) {
  const Architecture arch = parameter_architecture({{3.0, -4.0, 4.0}, {2.0, -4.0, 4.0}});
  AnalyticProblem p;
  p.add("tracking", false, {0}, {{not_finite_beyond(quadratic(0.5, 0.5, 1.0, 1.0), 1.5)}});
  p.add("stability", true, {0}, {{linear(1.0, 0.0, 0.0)}}).set_stabilising(true);
  TuneOptions o = options(1);
  const TuneResult r = tune(arch, p.goal_pointers(), p.factory(), o);
  const StartSummary& s = r.summary.starts.at(0);
  EXPECT_TRUE(r.summary.feasible) << s.message;
  EXPECT_NEAR(r.tunable_values[0], 0.5, GetParam().x_tol);
  EXPECT_NEAR(r.tunable_values[1], 0.5, GetParam().x_tol);
  EXPECT_NEAR(r.summary.soft, 1.0, GetParam().value_tol + GetParam().x_tol * GetParam().x_tol);
  EXPECT_EQ(s.message.rfind("stabilised first in ", 0), 0u) << s.message;

  // Without it, the start cannot be evaluated at all.
  o.stabilise_first = false;
  try {
    tune(arch, p.goal_pointers(), p.factory(), o);
    ADD_FAILURE() << "expected the tune to fail";
  } catch (const NumericalError& e) {
    EXPECT_STREQ(e.what(),
                 "tune: no start reached an evaluated point (start 0: numerical_failure: at the "
                 "start point, goal 'tracking' has a non-finite value on model 0 (analytic))");
  }
}

// A non-finite value at a trial point (an unstable loop's overflowing step
// response) is a rejected step, not the end of the run: soft
// 1 + (x - 1/2)^2 + (y - 1/2)^2, not finite for x > 1.5 where no hard goal
// keeps the solver out. From x = -3 the first full steps overshoot into
// that region; each backend backs off and reaches (1/2, 1/2).
TEST_P(TuneAnalytic, NonFiniteTrialPointsAreRejectedNotFatal) {
  const Architecture arch = parameter_architecture({{-3.0, -4.0, 4.0}, {-3.0, -4.0, 4.0}});
  AnalyticProblem p;
  p.add("tracking", false, {0}, {{not_finite_beyond(quadratic(0.5, 0.5, 1.0, 1.0), 1.5)}});
  const TuneResult r = tune(arch, p.goal_pointers(), p.factory(), options(1));
  const StartSummary& s = r.summary.starts.at(0);
  EXPECT_NE(s.termination, TuneTermination::kNumericalFailure) << s.message;
  EXPECT_NEAR(r.tunable_values[0], 0.5, GetParam().x_tol) << s.message;
  EXPECT_NEAR(r.tunable_values[1], 0.5, GetParam().x_tol) << s.message;
  if (GetParam().backend == TuneBackend::kNlopt && GetParam().algorithm == NloptAlgorithm::kSlsqp) {
    // The path went through the region (else this test proves nothing).
    EXPECT_NE(s.message.find("rejected for non-finite values (first: goal 'tracking' has a "
                             "non-finite value on model 0 (analytic))"),
              std::string::npos)
        << s.message;
  }
}

TEST_P(TuneAnalytic, InfeasibleEverywhereNamesTheWorstGoal) {
  // The hard goal's value is (x - 1)^2 + y^2 + 2 >= 2: never met.
  const Architecture arch = parameter_architecture({{-1.0, -3.0, 3.0}, {1.0, -3.0, 3.0}}, 2);
  AnalyticProblem p;
  p.add("small", false, {0, 1}, {{quadratic(0, 0, 1.0)}, {quadratic(0, 0, 1.0)}});
  p.add("impossible", true, {1}, {{quadratic(1, 0, 1.0, 2.0)}});
  p.add("easy", true, {0, 1}, {{quadratic(0, 0, 0.01)}, {quadratic(0, 0, 0.01)}});
  TuneOptions o = options(3);
  o.max_iterations = 100;  // Ipopt's restoration phase may wander until the limit
  const TuneResult r = tune(arch, p.goal_pointers(), p.factory(), o);
  EXPECT_FALSE(r.summary.feasible);
  EXPECT_EQ(r.summary.termination, TuneTermination::kInfeasible);
  ASSERT_GE(r.summary.worst_hard, 0);
  const GoalReport& worst = r.summary.goals[r.summary.worst_hard];
  EXPECT_EQ(worst.name, "impossible");
  EXPECT_EQ(worst.model_name, "m1");
  EXPECT_GE(worst.value, 2.0);
  EXPECT_EQ(worst.value, r.summary.hard);
  EXPECT_NE(r.summary.message.find("goal 'impossible' (analytic) on model 'm1'"), std::string::npos)
      << r.summary.message;
  EXPECT_NE(r.summary.message.find("above its bound of 1"), std::string::npos) << r.summary.message;
  for (const StartSummary& s : r.summary.starts) EXPECT_FALSE(s.feasible);
}

TEST_P(TuneAnalytic, SameResultOnAnyThreadCount) {
  const Architecture arch = parameter_architecture({{5.0, 0.1, 10.0}, {0.5, 0.1, 10.0}}, 2);
  const AnalyticProblem p = circle_problem();
  // Ipopt's fixed cost per iteration is large: fewer starts keep the test quick.
  TuneOptions o = options(GetParam().backend == TuneBackend::kIpopt ? 3 : 6);
  o.threads = 1;
  const TuneResult one = tune(arch, p.goal_pointers(), p.factory(), o);
  o.threads = 2;
  const TuneResult two = tune(arch, p.goal_pointers(), p.factory(), o);
  o.threads = 4;
  const TuneResult four = tune(arch, p.goal_pointers(), p.factory(), o);
  EXPECT_EQ(two.summary.threads, 2);
  for (const TuneResult* other : {&two, &four}) {
    ASSERT_EQ(other->summary.starts.size(), one.summary.starts.size());
    EXPECT_EQ(other->summary.best_start, one.summary.best_start);
    for (int i = 0; i < 2; ++i) EXPECT_EQ(other->tunable_values[i], one.tunable_values[i]);
    for (std::size_t k = 0; k < one.summary.starts.size(); ++k) {
      EXPECT_EQ(other->summary.starts[k].start_values, one.summary.starts[k].start_values);
      EXPECT_EQ(other->summary.starts[k].best_values, one.summary.starts[k].best_values);
      EXPECT_EQ(other->summary.starts[k].evaluations, one.summary.starts[k].evaluations);
    }
    EXPECT_EQ(other->summary.soft, one.summary.soft);
  }
}

TEST_P(TuneAnalytic, ExceptionInEvaluationStopsWithItsMessage) {
  const Architecture arch = parameter_architecture({{5.0, 0.1, 10.0}, {0.5, 0.1, 10.0}}, 2);
  AnalyticProblem p = circle_problem();
  p.hook = [](int count, const Eigen::VectorXd&) {
    if (count == 4) throw NumericalError("singular loop in test goal");
  };
  TuneOptions o = options(3);
  try {
    tune(arch, p.goal_pointers(), p.factory(), o);
    FAIL() << "expected the goal's exception";
  } catch (const NumericalError& e) {
    EXPECT_STREQ(e.what(), "singular loop in test goal");
  }
  // Multi-threaded too: the exception comes back, nothing hangs or leaks.
  o.threads = 2;
  EXPECT_THROW(tune(arch, p.goal_pointers(), p.factory(), o), NumericalError);

  // skip-start: every start fails at its 5th evaluation; with no usable
  // start the exception comes back, when some start is fine it does not.
  o.evaluation_errors = EvaluationErrorPolicy::kSkipStart;
  o.threads = 1;
  AnalyticProblem q = circle_problem();
  q.hook = [](int count, const Eigen::VectorXd& x) {
    if (count == 2 && x[1] > 1.0) throw std::runtime_error("region fault");
  };
  o.starts = 6;
  const TuneResult r = tune(arch, q.goal_pointers(), q.factory(), o);
  int failed = 0;
  for (const StartSummary& s : r.summary.starts) {
    if (s.error == StartError::kEvaluationFailed) {
      ++failed;
      EXPECT_EQ(s.message, "region fault");
      EXPECT_EQ(s.termination, TuneTermination::kStopped);
    }
  }
  EXPECT_GE(failed, 1);
  EXPECT_LT(failed, 6);
  EXPECT_TRUE(r.summary.feasible);
  EXPECT_NE(r.summary.starts[r.summary.best_start].error, StartError::kEvaluationFailed);
}

TEST_P(TuneAnalytic, EvaluationLimitEndsTheStart) {
  const Architecture arch = parameter_architecture({{5.0, 0.1, 10.0}, {0.5, 0.1, 10.0}}, 2);
  const AnalyticProblem p = circle_problem();
  TuneOptions o = options(1);
  o.max_evaluations = 4;
  const TuneResult r = tune(arch, p.goal_pointers(), p.factory(), o);
  const StartSummary& s = r.summary.starts[0];
  // The solver's 4, and at most one more to score the point it ended at.
  EXPECT_GE(s.evaluations, 4);
  EXPECT_LE(s.evaluations, 5);
  // Infeasible starts report kInfeasible only after a converged solve.
  EXPECT_EQ(s.termination, TuneTermination::kMaxEvaluations) << s.message;
  EXPECT_EQ(r.summary.evaluations, s.evaluations + 1);  // plus the final analysis
}

INSTANTIATE_TEST_SUITE_P(
    Backends, TuneAnalytic,
    ::testing::Values(
        BackendCase{"nlopt_slsqp", TuneBackend::kNlopt, NloptAlgorithm::kSlsqp, 3e-4, 2e-6},
        BackendCase{"nlopt_ccsaq", TuneBackend::kNlopt, NloptAlgorithm::kCcsaq, 1e-3, 1e-5},
        BackendCase{"ipopt", TuneBackend::kIpopt, NloptAlgorithm::kSlsqp, 1e-6, 1e-7}),
    [](const ::testing::TestParamInfo<BackendCase>& info) { return std::string(info.param.name); });

TEST(Tune, ProgressCallbackSeesEveryStartAndCanStop) {
  const Architecture arch = parameter_architecture({{5.0, 0.1, 10.0}, {0.5, 0.1, 10.0}}, 2);
  const AnalyticProblem p = circle_problem();
  TuneOptions o;
  o.starts = 4;
  o.threads = 1;
  std::vector<TuneProgress> seen;
  o.progress = [&](const TuneProgress& progress) {
    seen.push_back(progress);
    return true;
  };
  tune(arch, p.goal_pointers(), p.factory(), o);
  ASSERT_EQ(seen.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(seen[k].start, k);
    EXPECT_EQ(seen[k].starts_finished, k + 1);
    EXPECT_EQ(seen[k].starts_total, 4);
    EXPECT_TRUE(seen[k].best_feasible);
  }
  // Best-so-far never gets worse.
  for (int k = 1; k < 4; ++k) EXPECT_LE(seen[k].best_soft, seen[k - 1].best_soft);

  seen.clear();
  o.progress = [&](const TuneProgress& progress) {
    seen.push_back(progress);
    return false;  // stop after the first start
  };
  const TuneResult r = tune(arch, p.goal_pointers(), p.factory(), o);
  EXPECT_EQ(seen.size(), 1u);
  EXPECT_EQ(r.summary.best_start, 0);
  for (int k = 1; k < 4; ++k) EXPECT_EQ(r.summary.starts[k].termination, TuneTermination::kNotRun);
}

TEST(Tune, IllPosedProblemsAreInputErrors) {
  const Architecture arch = parameter_architecture({{5.0, 0.1, 10.0}, {0.5, 0.1, 10.0}}, 2);
  AnalyticProblem none;
  try {
    tune(arch, none.goal_pointers(), none.factory(), TuneOptions());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "tune: nothing to tune for: no goals");
  }
  AnalyticProblem bad_model;
  bad_model.add("far", false, {2}, {{quadratic(0, 0, 1)}});
  try {
    tune(arch, bad_model.goal_pointers(), bad_model.factory(), TuneOptions());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "tune: goal 'far' names model 2, but the architecture has models 0..1");
  }
  TuneOptions o;
  o.starts = 0;
  const AnalyticProblem p = circle_problem();
  try {
    tune(arch, p.goal_pointers(), p.factory(), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "tune options: starts = 0 violates starts >= 1");
  }
}

TEST(Tune, ReportsNameEveryStartAndGoal) {
  const Architecture arch = parameter_architecture({{5.0, 0.1, 10.0}, {0.5, 0.1, 10.0}}, 2);
  const AnalyticProblem p = circle_problem();
  TuneOptions o;
  o.starts = 2;
  o.threads = 1;
  const TuneResult r = tune(arch, p.goal_pointers(), p.factory(), o);
  const std::string brief = r.summary.brief_report();
  EXPECT_NE(brief.find("(feasible)"), std::string::npos) << brief;
  EXPECT_NE(brief.find(fmt::format("soft {:.4g}", r.summary.soft)), std::string::npos) << brief;
  const std::string full = r.summary.full_report();
  EXPECT_NE(full.find("circle"), std::string::npos);
  EXPECT_NE(full.find("m1"), std::string::npos);
  EXPECT_NE(full.find("setup"), std::string::npos);
  EXPECT_NE(full.find("starts:\n    0 "), std::string::npos) << full;
  EXPECT_NE(full.find("\n    1 "), std::string::npos) << full;
  EXPECT_NE(full.find("goals at the best point:"), std::string::npos) << full;
}

}  // namespace
}  // namespace aerotune
