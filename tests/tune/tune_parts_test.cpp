// The optimiser's parts: parameter scaling (maps, bounds, chain rule), the
// seeded start streams, options validation messages, and the epigraph
// problem's constraints and Jacobian against finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "aerotune/tune/tune_options.hpp"
#include "tune/analytic_goals.hpp"
#include "tune/epigraph_problem.hpp"
#include "tune/parameter_scaling.hpp"
#include "tune/random_starts.hpp"

namespace aerotune {
namespace {

using tune_detail::EpigraphProblem;
using tune_detail::PointScore;
using tune_detail::prefer_final_point;
using tune_detail::ProblemLayout;
using tune_detail::RunLimits;
using tune_detail::ScaleKind;
using tune_detail::VariableScaling;

constexpr double kInf = std::numeric_limits<double>::infinity();

VariableScaling scaling_of(std::vector<double> start, std::vector<double> lower,
                           std::vector<double> upper,
                           ParameterScaling mode = ParameterScaling::kAuto) {
  const auto v = [](const std::vector<double>& x) {
    return Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size())).eval();
  };
  return VariableScaling(v(start), v(lower), v(upper), mode);
}

TEST(ParameterScaling, KindsAndBoundsFollowTheRules) {
  // positive gain; [0, U] gain; signed; unbounded; half-bounded positive.
  const VariableScaling s = scaling_of({1.0, 2.0, 0.5, 3.0, 4.0}, {0.01, 0.0, -0.99, -1e300, 2.0},
                                       {100.0, 10.0, 0.99, 1e300, 1e300});
  EXPECT_EQ(s.scale(0).kind, ScaleKind::kLog);
  EXPECT_EQ(s.scale(1).kind, ScaleKind::kLog);  // with a floor
  EXPECT_EQ(s.scale(2).kind, ScaleKind::kLinear);
  EXPECT_EQ(s.scale(3).kind, ScaleKind::kLinear);
  EXPECT_EQ(s.scale(4).kind, ScaleKind::kLog);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(s.scale(i).y_lower, 0.0);
    EXPECT_EQ(s.scale(i).y_upper, 1.0);
  }
  // Log: the geometric midpoint of [0.01, 100] is y = 1/2.
  EXPECT_NEAR(s.to_scaled(0, 1.0), 0.5, 1e-15);
  EXPECT_NEAR(s.to_physical(0, 0.25), 0.1, 1e-15);
  // [0, 10]: log with the floor f = 1e-3 * 10: y = ln((x + f) / f) / ln((10 + f) / f).
  EXPECT_NEAR(s.to_scaled(1, 2.0), std::log(2.01 / 0.01) / std::log(10.01 / 0.01), 1e-15);
  EXPECT_NEAR(s.to_scaled(1, 0.0), 0.0, 1e-15);
  EXPECT_NEAR(s.to_physical(1, 1.0), 10.0, 1e-13);
  // Signed: linear on [-0.99, 0.99].
  EXPECT_DOUBLE_EQ(s.to_scaled(2, 0.0), 0.5);
  // Unbounded: y = (x - x0) / max(|x0|, 1), no bounds.
  EXPECT_DOUBLE_EQ(s.to_scaled(3, 6.0), 1.0);
  EXPECT_EQ(s.scale(3).y_lower, -kInf);
  EXPECT_EQ(s.scale(3).y_upper, kInf);
  // Half-bounded positive: y = ln(x / x0), y >= ln(2 / 4).
  EXPECT_NEAR(s.scale(4).y_lower, std::log(0.5), 1e-15);
  EXPECT_EQ(s.scale(4).y_upper, kInf);
  EXPECT_NEAR(s.to_physical(4, 1.0), 4.0 * std::exp(1.0), 1e-13);
  // kLinear mode never logs.
  const VariableScaling linear =
      scaling_of({1.0, 2.0}, {0.01, 0.0}, {100.0, 10.0}, ParameterScaling::kLinear);
  EXPECT_EQ(linear.scale(0).kind, ScaleKind::kLinear);
  EXPECT_EQ(linear.scale(1).kind, ScaleKind::kLinear);
  EXPECT_DOUBLE_EQ(linear.to_scaled(1, 2.0), 0.2);
}

TEST(ParameterScaling, RoundTripDerivativeAndClamp) {
  const VariableScaling s = scaling_of({1.0, 2.0, 3.0}, {0.01, 0.0, -1e300}, {100.0, 10.0, 1e300});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    for (int i = 0; i < 3; ++i) {
      const double y = i == 2 ? 4.0 * (u(rng) - 0.5) : u(rng);
      const double x = s.to_physical(i, y);
      EXPECT_NEAR(s.to_scaled(i, x), y, 1e-13);
      // dx/dy against a central difference (inside the bounds).
      const double h = 1e-6;
      if (y > h && (i == 2 || y < 1.0 - h)) {
        const double fd = (s.to_physical(i, y + h) - s.to_physical(i, y - h)) / (2 * h);
        EXPECT_NEAR(s.derivative(i, y), fd, 1e-6 * std::max(1.0, std::abs(fd)));
      }
    }
  }
  // A solver stepping a hair outside [0, 1] gets the bound.
  EXPECT_EQ(s.to_physical(0, 1.0 + 1e-9), 100.0);
  EXPECT_EQ(s.to_physical(1, -1e-9), 0.0);
}

TEST(RandomStarts, SplitMixMatchesTheReferenceSequence) {
  // SplitMix64 (Vigna's splitmix64.c) from state 0: the first outputs.
  EXPECT_EQ(tune_detail::splitmix64(0), 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(tune_detail::splitmix64(0x9E3779B97F4A7C15ULL), 0x6E789E6AA1B965F4ULL);
  // mt19937_64's output is fixed by the standard: the 10000th draw.
  std::mt19937_64 mt;
  mt.discard(9999);
  EXPECT_EQ(mt(), 9981545732273789042ULL);
}

TEST(RandomStarts, StreamDependsOnlyOnSeedAndIndex) {
  const VariableScaling s = scaling_of({1.0, 2.0, 3.0}, {0.01, 0.0, -1e300}, {100.0, 10.0, 1e300});
  Eigen::VectorXd y0(3);
  s.to_scaled(Eigen::Vector3d(1.0, 2.0, 3.0), y0.data());
  EXPECT_EQ(tune_detail::start_point(s, y0, 5, 0, 1.0), y0);  // start 0: the start values
  const Eigen::VectorXd a = tune_detail::start_point(s, y0, 5, 3, 1.0);
  const Eigen::VectorXd b = tune_detail::start_point(s, y0, 5, 3, 1.0);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, tune_detail::start_point(s, y0, 5, 4, 1.0));
  EXPECT_NE(a, tune_detail::start_point(s, y0, 6, 3, 1.0));
  // Inside the box; the unbounded one within y0 +- half width.
  double mean = 0.0;
  for (int k = 1; k <= 400; ++k) {
    const Eigen::VectorXd y = tune_detail::start_point(s, y0, 9, k, 1.0);
    EXPECT_GE(y[0], 0.0);
    EXPECT_LT(y[0], 1.0);
    EXPECT_GE(y[1], 0.0);
    EXPECT_LT(y[1], 1.0);
    EXPECT_LE(std::abs(y[2] - y0[2]), 1.0);
    mean += y[1] / 400.0;
  }
  EXPECT_NEAR(mean, 0.5, 0.05);  // 400 uniforms: sd of the mean 0.0144
  // start_spread s shrinks the box towards y0: [y0 - s (y0 - lo), y0 + s (hi - y0)].
  for (int k = 1; k <= 100; ++k) {
    const Eigen::VectorXd y = tune_detail::start_point(s, y0, 9, k, 1.0, 0.25);
    EXPECT_GE(y[0], y0[0] - 0.25 * y0[0] - 1e-15);
    EXPECT_LE(y[0], y0[0] + 0.25 * (1.0 - y0[0]) + 1e-15);
    EXPECT_LE(std::abs(y[2] - y0[2]), 1.0);  // unbounded: the half width, not the spread
  }
  // The uniform's resolution: 53 bits from the top of the draw.
  std::mt19937_64 g1 = tune_detail::start_generator(1, 1);
  std::mt19937_64 g2 = tune_detail::start_generator(1, 1);
  EXPECT_EQ(tune_detail::uniform01(g1), static_cast<double>(g2() >> 11) * 0x1.0p-53);
}

TEST(TuneOptions, DefaultsAreValid) {
  std::string message = "unchanged";
  EXPECT_TRUE(validate(TuneOptions(), &message));
  EXPECT_EQ(message, "");
}

TEST(TuneOptions, EachViolationIsNamed) {
  const auto message_for = [](auto change) {
    TuneOptions o;
    change(o);
    std::string message;
    EXPECT_FALSE(validate(o, &message));
    return message;
  };
  EXPECT_EQ(message_for([](TuneOptions& o) { o.starts = 0; }),
            "tune options: starts = 0 violates starts >= 1");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.threads = -2; }),
            "tune options: threads = -2 violates threads >= 0 (0: all cores)");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.max_iterations = 0; }),
            "tune options: max_iterations = 0 violates max_iterations >= 1");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.max_evaluations = 1; }),
            "tune options: max_evaluations = 1 violates max_evaluations >= 2 (the start point "
            "and one step)");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.max_time_in_seconds = -1; }),
            "tune options: max_time_in_seconds = -1 violates 0 <= max_time_in_seconds < inf (0: "
            "no limit)");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.function_tolerance = 0; }),
            "tune options: function_tolerance = 0 violates 0 < function_tolerance < inf");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.parameter_tolerance = kInf; }),
            "tune options: parameter_tolerance = inf violates 0 < parameter_tolerance < inf");
  EXPECT_EQ(message_for([](TuneOptions& o) {
              o.optimality_tolerance = std::numeric_limits<double>::quiet_NaN();
            }),
            "tune options: optimality_tolerance = nan violates 0 < optimality_tolerance < inf");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.soft_tolerance = -1e-3; }),
            "tune options: soft_tolerance = -0.001 violates 0 <= soft_tolerance < inf (0: off)");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.soft_tolerance_window = 0; }),
            "tune options: soft_tolerance_window = 0 violates soft_tolerance_window >= 1");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.feasibility_tolerance = 1.5; }),
            "tune options: feasibility_tolerance = 1.5 violates 0 <= feasibility_tolerance < 1");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.unbounded_sample_half_width = 0; }),
            "tune options: unbounded_sample_half_width = 0 violates 0 < "
            "unbounded_sample_half_width < inf");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.ipopt_epigraph_lower_bound = kInf; }),
            "tune options: ipopt_epigraph_lower_bound = inf violates -inf <= "
            "ipopt_epigraph_lower_bound < inf");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.start_spread = 0; }),
            "tune options: start_spread = 0 violates 0 < start_spread <= 1");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.log_floor_fraction = 1; }),
            "tune options: log_floor_fraction = 1 violates 0 < log_floor_fraction < 1");
  EXPECT_EQ(message_for([](TuneOptions& o) { o.backend = static_cast<TuneBackend>(7); }),
            "tune options: backend is not one of nlopt, ipopt");
  // The first violation is reported.
  EXPECT_EQ(message_for([](TuneOptions& o) {
              o.starts = 0;
              o.max_iterations = 0;
            }),
            "tune options: starts = 0 violates starts >= 1");
}

TEST(TuneOptions, NamesRoundTrip) {
  for (const std::string& name : tune_backend_names()) {
    TuneBackend b;
    ASSERT_TRUE(parse_tune_backend(name, &b));
    EXPECT_EQ(name, to_string(b));
  }
  for (const std::string& name : nlopt_algorithm_names()) {
    NloptAlgorithm a;
    ASSERT_TRUE(parse_nlopt_algorithm(name, &a));
    EXPECT_EQ(name, to_string(a));
  }
  TuneBackend b = TuneBackend::kNlopt;
  EXPECT_FALSE(parse_tune_backend("ipop", &b));
  EXPECT_EQ(b, TuneBackend::kNlopt);
  EvaluationErrorPolicy p;
  EXPECT_TRUE(parse_evaluation_error_policy("skip-start", &p));
  EXPECT_EQ(p, EvaluationErrorPolicy::kSkipStart);
  ParameterScaling s;
  EXPECT_TRUE(parse_parameter_scaling("linear", &s));
  EXPECT_EQ(s, ParameterScaling::kLinear);
}

// The epigraph problem on the circle problem with log-scaled parameters:
// constraint values follow the row rules and the Jacobian (chain rule
// through the scaling) matches central differences.
TEST(EpigraphProblem, ConstraintsAndJacobianMatchFiniteDifferences) {
  testing::AnalyticProblem p;
  p.add("track", false, {0, 1}, {{testing::quadratic(3, 3, 0.25)}, {testing::quadratic(3, 2, 0.5)}});
  p.add("circle", true, {0},
        {{testing::quadratic(0, 0, 0.25), testing::linear(0.2, -0.2, 0.0), testing::padding()}});
  const std::vector<const Goal*> goals = p.goal_pointers();
  const ProblemLayout layout(goals, 2, 1e-6, -kInf);
  ASSERT_EQ(layout.num_rows, 5);
  EXPECT_TRUE(layout.has_soft);
  EXPECT_TRUE(layout.has_hard);
  const VariableScaling scaling = scaling_of({1.0, 2.0}, {0.1, 0.1}, {10.0, 10.0});
  auto evaluator = p.factory()();
  EpigraphProblem problem(layout, scaling, *evaluator, RunLimits());
  ASSERT_EQ(problem.num_variables(), 3);

  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  for (int trial = 0; trial < 10; ++trial) {
    double z[3] = {u(rng), u(rng), 2.0 * u(rng)};
    ASSERT_EQ(problem.evaluate(z, true), EpigraphProblem::Status::kOk);
    double c[5], jac[15];
    problem.constraints(z, c);
    problem.jacobian(jac);
    const double x0 = scaling.to_physical(0, z[0]), x1 = scaling.to_physical(1, z[1]);
    // Row rules: soft v - t, hard v - (1 - feasibility tolerance), padding -1.
    EXPECT_NEAR(c[0], 0.25 * ((x0 - 3) * (x0 - 3) + (x1 - 3) * (x1 - 3)) - z[2], 1e-14);
    EXPECT_NEAR(c[2], 0.25 * (x0 * x0 + x1 * x1) - (1.0 - 1e-6), 1e-14);
    EXPECT_EQ(c[4], -1.0);
    for (int col = 0; col < 3; ++col) EXPECT_EQ(jac[4 * 3 + col], 0.0);
    for (int col = 0; col < 3; ++col) {
      const double h = 1e-6;
      double zp[3] = {z[0], z[1], z[2]}, zm[3] = {z[0], z[1], z[2]};
      zp[col] += h;
      zm[col] -= h;
      double cp[5], cm[5];
      ASSERT_EQ(problem.evaluate(zp, false), EpigraphProblem::Status::kOk);
      problem.constraints(zp, cp);
      ASSERT_EQ(problem.evaluate(zm, false), EpigraphProblem::Status::kOk);
      problem.constraints(zm, cm);
      for (int r = 0; r < 5; ++r) {
        const double fd = (cp[r] - cm[r]) / (2 * h);
        EXPECT_NEAR(jac[r * 3 + col], fd, 1e-6 * std::max(1.0, std::abs(fd)))
            << "row " << r << " col " << col;
      }
    }
  }
  // Repeated points are not re-evaluated; a gradient request at a point
  // evaluated without one is.
  const int before = problem.evaluations();
  double z[3] = {0.5, 0.5, 1.0};
  problem.evaluate(z, false);
  problem.evaluate(z, false);
  EXPECT_EQ(problem.evaluations(), before + 1);
  z[2] = 7.0;  // t alone does not need the goals
  problem.evaluate(z, false);
  EXPECT_EQ(problem.evaluations(), before + 1);
  problem.evaluate(z, true);
  EXPECT_EQ(problem.evaluations(), before + 2);
  EXPECT_EQ(problem.gradient_evaluations(), 10 + 1);
}

// The soft-tolerance stop (systune's SoftTol): soft value x0 = 1 + 2^-k at
// gradient evaluation k, so the drop over the last w = 10 iterations,
// 2^-(k-10) - 2^-k, first falls to <= 1e-3 * soft at k = 20
// (2^-10 (1 - 2^-10) = 9.756e-4 <= 1e-3 (1 + 2^-20); at k = 19 it is 1.95e-3).
// soft = x0, hard = x1 (<= 1 met), both linear in [-4, 4], for the stall
// tests: an epigraph problem with the given soft tolerance, window 10.
struct StallProblem {
  explicit StallProblem(double tolerance)
      : goals(make_goals()),
        layout(goals, 2, 1e-6, -kInf),
        scaling(scaling_of({1.0, 0.5}, {-4.0, -4.0}, {4.0, 4.0}, ParameterScaling::kLinear)),
        evaluator(p.factory()()),
        problem(layout, scaling, *evaluator, limits_for(tolerance)) {}
  std::vector<const Goal*> make_goals() {
    p.add("soft", false, {0}, {{testing::linear(1.0, 0.0, 0.0)}});
    p.add("hard", true, {0}, {{testing::linear(0.0, 1.0, 0.0)}});
    return p.goal_pointers();
  }
  static RunLimits limits_for(double tolerance) {
    RunLimits limits;
    limits.soft_tolerance = tolerance;
    limits.soft_tolerance_window = 10;
    return limits;
  }
  // Evaluates (soft, hard) with gradient: false when the problem stops.
  bool step(double soft, double hard) {
    double z[3] = {scaling.to_scaled(0, soft), scaling.to_scaled(1, hard), 0.0};
    return problem.evaluate(z, true) != EpigraphProblem::Status::kStop;
  }
  testing::AnalyticProblem p;
  std::vector<const Goal*> goals;
  ProblemLayout layout;
  VariableScaling scaling;
  std::unique_ptr<GoalEvaluator> evaluator;
  EpigraphProblem problem;
};

// Only consecutive feasible iterations count: an infeasible point (x1 > 1)
// restarts the window.
TEST(EpigraphProblem, SoftToleranceStopsWhenTheBestSoftValueStalls) {
  const auto run = [](double tolerance, int infeasible_at) {
    StallProblem stall(tolerance);
    for (int k = 0; k <= 40; ++k) {
      if (!stall.step(1.0 + std::ldexp(1.0, -k), k == infeasible_at ? 2.0 : 0.5)) {
        EXPECT_EQ(stall.problem.stop_reason(), tune_detail::StopReason::kSoftTolerance);
        return k;  // evaluation k was refused: the stop came after evaluation k - 1
      }
    }
    return -1;
  };
  EXPECT_EQ(run(1e-3, -1), 21);
  EXPECT_EQ(run(0.0, -1), -1);  // off
  // An infeasible point at k = 12: the window restarts at k = 13 and is full
  // at k = 23, where the drop 2^-13 - 2^-23 is well below 1e-3.
  EXPECT_EQ(run(1e-3, 12), 24);
  // One late enough not to matter: k = 25 comes after the stop.
  EXPECT_EQ(run(1e-3, 25), 21);
}

// Once a feasible point is known, an excursion into infeasible points that
// does not come back ends the start after 5 windows of iterations without
// progress, feasible or not; one that comes back with progress does not.
TEST(EpigraphProblem, SoftToleranceEndsAnExcursionThatDoesNotComeBack) {
  const auto run = [](int back_at) {
    StallProblem stall(1e-3);
    for (int k = 0; k <= 200; ++k) {
      // Feasible and improving for k < 3 (soft 2, 1.5, 1.25), then
      // infeasible (x1 = 2 + k / 100, a new point each time) with a lower
      // soft value, until k = back_at, from where feasible again and
      // improving by 1 % per iteration.
      const bool back = back_at >= 0 && k >= back_at;
      const double soft = k < 3 ? 1.0 + std::ldexp(1.0, -k) : back ? 1.2 * std::pow(0.99, k) : 0.5;
      if (!stall.step(soft, (k < 3 || back) ? 0.5 : 2.0 + 0.01 * k)) {
        EXPECT_EQ(stall.problem.stop_reason(), tune_detail::StopReason::kSoftTolerance);
        EXPECT_NE(stall.problem.stop_message().find("feasible or not"), std::string::npos)
            << stall.problem.stop_message();
        return k;
      }
    }
    return -1;
  };
  // Best 1.25 from k = 2; k = 3 .. 52 are the 50 iterations without
  // progress; the stop refuses k = 53.
  EXPECT_EQ(run(-1), 53);
  // Back at k = 40 with progress: no stop (the ordinary window never
  // fills while every feasible iteration improves by 1 %).
  EXPECT_EQ(run(40), -1);
}

// Which point a start reports: its solver's last, unless the best point it
// evaluated is ahead by more than the soft tolerance or the last one fails
// the hard goals.
TEST(EpigraphProblem, StartResultIsTheFinalPointUnlessTheBestIsClearlyAhead) {
  const auto score = [](double soft, double hard, bool feasible) {
    PointScore s;
    s.soft = soft;
    s.hard = hard;
    s.feasible = feasible;
    return s;
  };
  const PointScore best = score(0.270, 1.0000005, true);  // within the feasibility tolerance
  // A stalled Ipopt start that ended on a trial point: the best is the answer.
  EXPECT_FALSE(prefer_final_point(score(0.300, 0.99, true), &best, true, 1e-3));
  // Within the soft tolerance: the solver's own point, meeting every bound.
  EXPECT_TRUE(prefer_final_point(score(0.27025, 0.999999, true), &best, true, 1e-3));
  EXPECT_FALSE(prefer_final_point(score(0.27028, 0.999999, true), &best, true, 1e-3));
  EXPECT_FALSE(prefer_final_point(score(0.27025, 0.999999, true), &best, true, 0.0));
  // The final point as good or better, or nothing better seen.
  EXPECT_TRUE(prefer_final_point(score(0.269, 0.99, true), &best, true, 0.0));
  EXPECT_TRUE(prefer_final_point(score(0.270, 0.99, true), &best, true, 0.0));
  EXPECT_TRUE(prefer_final_point(score(0.5, 2.0, false), nullptr, true, 1e-3));
  // An infeasible end loses to a feasible best, however close its soft value.
  EXPECT_FALSE(prefer_final_point(score(0.2, 1.1, false), &best, true, 1e-3));
  // Two infeasible points: the lower hard value.
  const PointScore infeasible_best = score(0.3, 1.2, false);
  EXPECT_TRUE(prefer_final_point(score(0.3, 1.1, false), &infeasible_best, true, 1e-3));
  EXPECT_FALSE(prefer_final_point(score(0.3, 1.3, false), &infeasible_best, true, 1e-3));
  // Without soft goals a feasible end is kept (hard values then rank only
  // infeasible points' distance from met).
  const double no_soft = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(prefer_final_point(score(no_soft, 0.9, true), &best, false, 1e-3));
}

TEST(EpigraphProblem, WithoutSoftGoalsHardRowsUseT) {
  testing::AnalyticProblem p;
  p.add("a", true, {0}, {{testing::quadratic(0, 0, 1.0)}});
  const std::vector<const Goal*> goals = p.goal_pointers();
  const ProblemLayout layout(goals, 2, 1e-6, -kInf);
  EXPECT_FALSE(layout.has_soft);
  const VariableScaling scaling = scaling_of({1.0, 1.0}, {-2.0, -2.0}, {2.0, 2.0});
  auto evaluator = p.factory()();
  EpigraphProblem problem(layout, scaling, *evaluator, RunLimits());
  double z[3] = {0.75, 0.5, 0.3};  // x = (1, 0)
  ASSERT_EQ(problem.evaluate(z, true), EpigraphProblem::Status::kOk);
  double c[1], jac[3];
  problem.constraints(z, c);
  problem.jacobian(jac);
  EXPECT_NEAR(c[0], 1.0 - 0.3, 1e-15);
  EXPECT_EQ(jac[2], -1.0);
  EXPECT_NEAR(problem.epigraph_start(), 1.0, 1e-15);
}

TEST(EpigraphProblem, NonFiniteValuesAndGoalContractBreaches) {
  testing::AnalyticProblem p;
  p.add("nan", false, {0},
        {{testing::Piece{[](const Eigen::VectorXd& x) { return x[0] > 0 ? std::nan("") : 1.0; },
                         [](const Eigen::VectorXd& x) { return Eigen::VectorXd::Zero(x.size()).eval(); }}}});
  const std::vector<const Goal*> goals = p.goal_pointers();
  const ProblemLayout layout(goals, 2, 1e-6, -kInf);
  const VariableScaling scaling = scaling_of({0.0, 0.0}, {-1.0, -1.0}, {1.0, 1.0});
  auto evaluator = p.factory()();
  EpigraphProblem problem(layout, scaling, *evaluator, RunLimits());
  double bad[3] = {0.9, 0.5, 0.0};
  EXPECT_EQ(problem.evaluate(bad, false), EpigraphProblem::Status::kNonFinite);
  EXPECT_EQ(problem.non_finite_message(), "goal 'nan' has a non-finite value on model 0 (analytic)");
  EXPECT_FALSE(problem.has_best());  // a non-finite point is never the best
  double good[3] = {0.1, 0.5, 0.0};
  EXPECT_EQ(problem.evaluate(good, false), EpigraphProblem::Status::kOk);
  EXPECT_EQ(problem.non_finite_message(), "");
  EXPECT_TRUE(problem.has_best());

  // A goal returning the wrong number of pieces is an internal error with its name.
  struct Liar : GoalEvaluator {
    void evaluate(const Eigen::VectorXd&, bool, std::vector<std::vector<GoalValue>>& out) override {
      out.assign(1, std::vector<GoalValue>(1));
      out[0][0].value = 0.5;  // no pieces
    }
  } liar;
  EpigraphProblem broken(layout, scaling, liar, RunLimits());
  EXPECT_EQ(broken.evaluate(good, false), EpigraphProblem::Status::kStop);
  EXPECT_EQ(broken.stop_reason(), tune_detail::StopReason::kEvaluationError);
  EXPECT_EQ(broken.stop_message(), "tune: goal 'nan' returned 0 pieces on model 0, expected 1");
  EXPECT_TRUE(broken.exception() != nullptr);
}

}  // namespace
}  // namespace aerotune
