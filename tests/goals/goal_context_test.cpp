// The goal context: grid options, the grid sweep and single-channel paths
// against the state-space path, the time-domain caches against lti
// simulation, and the adjoint gradients against finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "aerotune/lti/analysis.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "aerotune/lti/simulate.hpp"
#include "goals/goal_test_helpers.hpp"

namespace aerotune {
namespace {

using cd = std::complex<double>;

std::string option_error(const GoalContextOptions& o) {
  Architecture arch = testing::small_loop();
  try {
    GoalContext c(arch, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(GoalContext, DefaultGridRunsFromTenMilliHertzToJustBelowNyquist) {
  Architecture arch = testing::small_loop();
  GoalContext c(arch);
  ASSERT_EQ(c.grid_rad_s().size(), 400u);
  EXPECT_NEAR(c.grid_rad_s().front(), 2 * M_PI * 0.01, 1e-15);
  EXPECT_NEAR(c.grid_rad_s().back(), 2 * M_PI * 0.999 * 50.0, 1e-9);
  const double ratio = c.grid_rad_s()[1] / c.grid_rad_s()[0];
  EXPECT_NEAR(c.grid_rad_s()[200] / c.grid_rad_s()[199], ratio, 1e-12);  // log-spaced
  GoalContextOptions o;
  o.grid.from_hz = 0.1;
  o.grid.to_hz = 10.0;
  o.grid.points = 3;
  GoalContext d(arch, o);
  EXPECT_NEAR(d.grid_rad_s()[1], 2 * M_PI * 1.0, 1e-12);
}

TEST(GoalContext, BadOptionsAreNamed) {
  GoalContextOptions o;
  o.grid.from_hz = -1;
  EXPECT_EQ(option_error(o),
            "goal context: grid.from_hz must be a finite frequency > 0 Hz (got -1)");
  o = {};
  o.grid.to_hz = 50.0;
  EXPECT_EQ(option_error(o),
            "goal context: grid.to_hz must be below Nyquist, 50 Hz (got 50); 0 means just below it");
  o = {};
  o.grid.points = 1;
  EXPECT_EQ(option_error(o), "goal context: grid.points must be >= 2 (got 1)");
  o = {};
  o.grid.to_hz = 0.005;
  EXPECT_EQ(option_error(o),
            "goal context: the grid must end above grid.from_hz = 0.01 Hz (it ends at 0.005 Hz)");
  o = {};
  o.refine_extra = -1;
  EXPECT_EQ(option_error(o), "goal context: refine_extra must be >= 0 (got -1)");
}

// The grid sweep (all models, union request) and the single-channel path
// (one-plant copy) against a dense solve on the closed-loop state space.
TEST(GoalContext, FrequencyPathsAgreeWithStateSpace) {
  Architecture arch = testing::reference_architecture();
  testing::set_reference_point(arch, 3);
  GoalContext c(arch);
  const int s_dlon = c.frequency_channel("dlon", "dlon");
  const int ff = c.frequency_channel("yaw.rate_ref", "yaw.u_ff");
  const int cross = c.frequency_channel("dlat", "theta");
  EXPECT_EQ(c.frequency_channel("dlon", "dlon"), s_dlon);  // registered once
  c.prepare();
  for (int m = 0; m < arch.num_models(); ++m) {
    const StateSpace cl = arch.closed_loop(m, {"dlon", "yaw.rate_ref", "dlat"},
                                           {"dlon", "yaw.u_ff", "theta"});
    for (int k : {0, 123, 399}) {
      const double w = c.grid_rad_s()[k];
      const Eigen::MatrixXcd h = frequency_response_dense(cl, w);
      EXPECT_LT(std::abs(c.grid_value(s_dlon, m, k) - h(0, 0)), 1e-10 * std::max(1.0, std::abs(h(0, 0))));
      EXPECT_LT(std::abs(c.grid_value(ff, m, k) - h(1, 1)), 1e-10 * std::max(1.0, std::abs(h(1, 1))));
      EXPECT_LT(std::abs(c.grid_value(cross, m, k) - h(2, 2)), 1e-10 * std::max(1.0, std::abs(h(2, 2))));
      EXPECT_EQ(c.value_at(s_dlon, m, w), c.grid_value(s_dlon, m, k));  // a grid point reads the grid
    }
    for (double w : {0.37, 5.1, 250.0}) {
      const Eigen::MatrixXcd h = frequency_response_dense(cl, w);
      EXPECT_LT(std::abs(c.value_at(s_dlon, m, w) - h(0, 0)), 1e-10 * std::max(1.0, std::abs(h(0, 0))));
      EXPECT_LT(std::abs(c.value_at(cross, m, w) - h(2, 2)), 1e-10 * std::max(1.0, std::abs(h(2, 2))));
    }
  }
}

TEST(GoalContext, ChannelDerivativesMatchFiniteDifferences) {
  Architecture arch = testing::reference_architecture();
  testing::set_reference_point(arch, 4);
  GoalContext c(arch);
  const int ch = c.frequency_channel("dlat", "dlat");
  const double w = 7.3;
  c.prepare();
  cd value;
  Eigen::VectorXcd grad;
  c.derivatives_at(ch, 2, w, value, grad);
  EXPECT_EQ(value, c.value_at(ch, 2, w));
  for (int j = 0; j < c.num_tunables(); ++j) {
    const int p = c.tunables()[j];
    const double x0 = arch.parameter(p).value, h = 1e-6 * std::max(1.0, std::abs(x0));
    arch.set_parameter(p, x0 + h);
    c.prepare();
    const cd plus = c.value_at(ch, 2, w);
    arch.set_parameter(p, x0 - h);
    c.prepare();
    const cd minus = c.value_at(ch, 2, w);
    arch.set_parameter(p, x0);
    const cd fd = (plus - minus) / (2 * h);
    EXPECT_LT(std::abs(grad(j) - fd), 1e-6 * std::max(1e-6, std::abs(fd))) << j;
  }
}

TEST(GoalContext, PrepareInvalidatesTheCaches) {
  Architecture arch = testing::small_loop();
  GoalContext c(arch);
  const int ch = c.frequency_channel("u", "u");
  c.prepare();
  const cd before = c.grid_value(ch, 0, 10);
  const cd off_before = c.value_at(ch, 0, 3.0);
  arch.set_parameter(arch.parameter_index("c.k"), 5.0);
  EXPECT_EQ(c.grid_value(ch, 0, 10), before);  // stale until prepare()
  EXPECT_EQ(c.value_at(ch, 0, 3.0), off_before);
  c.prepare();
  EXPECT_NE(c.grid_value(ch, 0, 10), before);
  EXPECT_NE(c.value_at(ch, 0, 3.0), off_before);
}

TEST(GoalContext, StepSimulationMatchesLti) {
  Architecture arch = testing::reference_architecture();
  testing::set_reference_point(arch, 5);
  GoalContext c(arch);
  const int h1 = c.time_request({"roll.cmd"}, {"phi", "roll.u_ff"}, 100);
  const int h2 = c.time_request({"heave.cmd", "roll.cmd"}, {"hdot", "phi"}, 150);
  EXPECT_EQ(c.time_inputs(h2)[1], c.time_inputs(h1)[0]);
  EXPECT_EQ(c.time_outputs(h2)[1], c.time_outputs(h1)[0]);
  EXPECT_EQ(c.union_steps(), 150);
  c.prepare();
  const StateSpace cl = arch.closed_loop(1, {"roll.cmd", "heave.cmd"}, {"phi", "roll.u_ff", "hdot"});
  // Requested pairs: roll.cmd with all three outputs (h1 and h2), heave.cmd
  // with hdot and phi (h2): its roll.u_ff row is not simulated (NaN).
  const bool requested[2][3] = {{true, true, true}, {true, false, true}};
  for (int i = 0; i < 2; ++i) {
    const StepSimulation& s = c.step(1, i);
    const SimulationResult r = step_response(cl, i, 151);
    ASSERT_EQ(s.y.cols(), 151);
    ASSERT_EQ(s.y.rows(), 3);
    for (int row = 0; row < 3; ++row) {
      if (!requested[i][row]) {
        EXPECT_TRUE(s.y.row(row).array().isNaN().all()) << "input " << i << " row " << row;
        continue;
      }
      ASSERT_TRUE(s.y.row(row).allFinite()) << "input " << i << " row " << row;
      EXPECT_LT((s.y.row(row).transpose() - r.y.col(row)).cwiseAbs().maxCoeff(),
                1e-12 * std::max(1.0, r.y.col(row).cwiseAbs().maxCoeff()))
          << "input " << i << " row " << row;
    }
  }
  // Only what the requested outputs depend on is simulated: the heave step
  // read at hdot and phi needs neither the roll command filter nor the
  // heave feedforward's own state (which moves only heave.u_ff).
  EXPECT_LT(c.step(1, 1).states.size(), static_cast<std::size_t>(cl.num_states()));
  // Steady state against the DC gain.
  double v = 0.0;
  ASSERT_TRUE(c.step_final_value(1, 1, 2, v, nullptr));
  EXPECT_NEAR(v, dc_gain(cl)(2, 1), 1e-9 * std::max(1.0, std::abs(v)));
}

// max_j |a_j - b_j| <= tol * max_j |b_j|.
void expect_close(const Eigen::VectorXcd& analytic, const Eigen::VectorXcd& numeric,
                  const std::string& what, double tol = 1e-5) {
  const double scale = std::max(numeric.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LE((analytic - numeric).cwiseAbs().maxCoeff(), tol * scale)
      << what << "\n analytic " << analytic.transpose() << "\n numeric  " << numeric.transpose();
}

// Adjoint gradients of a weighted functional, of single samples and of the
// steady state, against central differences.
TEST(GoalContext, TimeDomainGradientsMatchFiniteDifferences) {
  Architecture arch = testing::reference_architecture();
  testing::set_reference_point(arch, 6);
  GoalContext c(arch);
  c.time_request({"pitch.cmd", "heave.cmd"}, {"theta", "pitch.u_ff", "hdot", "heave.u_ff"}, 120);
  const int model = 0, np = static_cast<int>(c.tunables().size());
  std::vector<OutputWeights> terms(2);
  terms[0].row = 0;
  terms[0].weights = Eigen::VectorXd::LinSpaced(121, 1.0, -0.5);
  terms[1].row = 1;
  terms[1].weights = Eigen::VectorXd::Constant(60, 0.3);  // shorter: the rest weigh 0
  const std::vector<int> samples = {0, 1, 17, 120};
  const auto functional = [&]() {
    const StepSimulation& s = c.step(model, 0);
    return s.y.row(0).dot(terms[0].weights.transpose()) +
           s.y.row(1).head(60).dot(terms[1].weights.transpose());
  };
  c.prepare();
  Eigen::VectorXd g_functional(np), g_final;
  c.step_functional_gradient(model, 0, terms, g_functional);
  Eigen::MatrixXd g_samples;
  c.step_sample_gradients(model, 1, 2, samples, g_samples);
  double final_value = 0.0;
  ASSERT_TRUE(c.step_final_value(model, 1, 3, final_value, &g_final));

  Eigen::VectorXd fd_functional(np), fd_final(np);
  Eigen::MatrixXd fd_samples(np, 4);
  for (int j = 0; j < np; ++j) {
    const int p = c.tunables()[j];
    const double x0 = arch.parameter(p).value, h = 1e-6 * std::max(1.0, std::abs(x0));
    double f[2], y[2][4], fin[2];
    for (int side = 0; side < 2; ++side) {
      arch.set_parameter(p, side == 0 ? x0 + h : x0 - h);
      c.prepare();
      f[side] = functional();
      for (int s = 0; s < 4; ++s) y[side][s] = c.step(model, 1).y(2, samples[s]);
      c.step_final_value(model, 1, 3, fin[side], nullptr);
    }
    arch.set_parameter(p, x0);
    fd_functional(j) = (f[0] - f[1]) / (2 * h);
    for (int s = 0; s < 4; ++s) fd_samples(j, s) = (y[0][s] - y[1][s]) / (2 * h);
    fd_final(j) = (fin[0] - fin[1]) / (2 * h);
  }
  expect_close(g_functional.cast<cd>(), fd_functional.cast<cd>(), "functional");
  for (int s = 0; s < 4; ++s) {
    if (samples[s] == 0) {
      EXPECT_EQ(g_samples.col(s).cwiseAbs().maxCoeff(), 0.0);  // y_0 = D u = 0 here
      continue;
    }
    expect_close(g_samples.col(s).cast<cd>(), fd_samples.col(s).cast<cd>(), "sample");
  }
  expect_close(g_final.cast<cd>(), fd_final.cast<cd>(), "final value");
}

// A gain at exactly 0 cuts the path from the command into the plant, so by
// A's pattern the command filter moves no output; the gain's dA still has
// that edge, and its gradient needs the filter's states. The simulation
// widens to them (without, the gains' gradients come out 0).
// Time-domain gradients of step(0, 0) against central differences, for the
// functional with `terms` and for the samples of output row 0.
void expect_time_domain_gradients_match(Architecture& arch, GoalContext& c,
                                        const std::vector<OutputWeights>& terms,
                                        const std::vector<int>& samples) {
  const int np = static_cast<int>(c.tunables().size());
  c.prepare();
  Eigen::VectorXd g_functional(np);
  c.step_functional_gradient(0, 0, terms, g_functional);
  Eigen::MatrixXd g_samples;
  c.step_sample_gradients(0, 0, 0, samples, g_samples);
  Eigen::VectorXd fd_functional(np);
  const int ns = static_cast<int>(samples.size());
  Eigen::MatrixXd fd_samples(np, ns);
  for (int j = 0; j < np; ++j) {
    const int p = c.tunables()[j];
    const double x0 = arch.parameter(p).value, h = 1e-6 * std::max(1.0, std::abs(x0));
    double f[2];
    Eigen::MatrixXd y(2, ns);
    for (int side = 0; side < 2; ++side) {
      arch.set_parameter(p, side == 0 ? x0 + h : x0 - h);
      c.prepare();
      const StepSimulation& s = c.step(0, 0);
      f[side] = s.y.row(terms[0].row).dot(terms[0].weights.transpose());
      for (int k = 0; k < ns; ++k) y(side, k) = s.y(0, samples[k]);
    }
    arch.set_parameter(p, x0);
    fd_functional(j) = (f[0] - f[1]) / (2 * h);
    for (int k = 0; k < ns; ++k) fd_samples(j, k) = (y(0, k) - y(1, k)) / (2 * h);
  }
  c.prepare();
  EXPECT_GT(fd_functional.cwiseAbs().maxCoeff(), 1e-2);
  expect_close(g_functional.cast<cd>(), fd_functional.cast<cd>(), "functional");
  for (int k = 0; k < ns; ++k) {
    expect_close(g_samples.col(k).cast<cd>(), fd_samples.col(k).cast<cd>(),
                 "sample " + std::to_string(samples[k]));
  }
}

// A tuned gain on the command before the filter enters B alone (no dA
// entry): the adjoint must still cover the filter's states, which no loop
// state reaches.
TEST(GoalContext, TimeDomainGradientsOfAGainThatEntersBOnly) {
  testing::SmallLoopOptions o;
  o.pre_gain = true;
  Architecture arch = testing::small_loop(o);
  GoalContext c(arch);
  c.time_request({"cmd"}, {"y"}, 80);
  const std::vector<int>& tunables = c.tunables();
  ASSERT_NE(std::find(tunables.begin(), tunables.end(), arch.parameter_index("pre.k")),
            tunables.end());
  std::vector<OutputWeights> terms(1);
  terms[0].row = 0;
  terms[0].weights = Eigen::VectorXd::LinSpaced(81, 1.0, 0.2);
  expect_time_domain_gradients_match(arch, c, terms, {5, 40, 80});
}

TEST(GoalContext, TimeDomainGradientsAtAGainOfExactlyZero) {
  testing::SmallLoopOptions o;
  o.k = 0.0;
  o.ff_a = 0.0;
  o.ff_c = 0.0;
  Architecture arch = testing::small_loop(o);
  GoalContext c(arch);
  c.time_request({"cmd"}, {"y"}, 80);
  std::vector<OutputWeights> terms(1);
  terms[0].row = 0;
  terms[0].weights = Eigen::VectorXd::LinSpaced(81, 1.0, 0.2);
  c.prepare();
  EXPECT_EQ(c.step(0, 0).y.row(0).cwiseAbs().maxCoeff(), 0.0);  // nothing reaches y
  // ... yet the cut gains do move it (the helper checks the differences are not all zero).
  expect_time_domain_gradients_match(arch, c, terms, {5, 40, 80});
}

// Eigenvalue derivatives of the slowest parameter-dependent poles and of
// the least damped fast pair, against central differences (tracking each
// eigenvalue by nearness).
// The context takes eigenvalues per strongly connected block of A's
// pattern: the same set, to rounding, as a dense solver on the whole closed
// loop, at points where the loop is stable and where it is not.
TEST(GoalContext, EigenvaluesByBlockMatchTheDenseSolver) {
  Architecture arch = testing::reference_architecture();
  int compared = 0;
  for (unsigned seed : {7u, 21u, 22u}) {
    testing::set_reference_point(arch, seed, seed == 22u ? 0.5 : 0.3);
    GoalContext c(arch);
    c.prepare();
    for (int model = 0; model < arch.num_models(); ++model) {
      const Eigen::VectorXcd z = c.eigen(model).values;
      const Eigen::MatrixXd a = c.closed_loop(model, false).system.a();
      const Eigen::VectorXcd dense = Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues();
      ASSERT_EQ(z.size(), dense.size());
      // Match each dense eigenvalue to the nearest block one not yet taken.
      std::vector<bool> taken(static_cast<std::size_t>(z.size()), false);
      for (Eigen::Index i = 0; i < dense.size(); ++i) {
        Eigen::Index best = -1;
        for (Eigen::Index k = 0; k < z.size(); ++k) {
          if (taken[static_cast<std::size_t>(k)]) continue;
          if (best < 0 || std::abs(z(k) - dense(i)) < std::abs(z(best) - dense(i))) best = k;
        }
        taken[static_cast<std::size_t>(best)] = true;
        // Clustered poles near z = 1 move by up to sqrt(eps ||A||) under a
        // backward-stable solver: the two paths differ by ~3e-8 there.
        EXPECT_LT(std::abs(z(best) - dense(i)), 1e-7) << "model " << model << " " << dense(i);
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 3 * 3 * 34);
}

// The eigenvalue of `model` nearest z with parameter p at `value` (the
// context re-prepared): how the finite differences follow one eigenvalue.
cd eigenvalue_near(Architecture& arch, GoalContext& c, int model, int p, double value, cd z) {
  arch.set_parameter(p, value);
  c.prepare();
  const Eigen::VectorXcd zs = c.eigen(model).values;
  Eigen::Index nearest = 0;
  (zs.array() - z).abs().minCoeff(&nearest);
  return zs(nearest);
}

TEST(GoalContext, EigenvalueDerivativesMatchFiniteDifferences) {
  Architecture arch = testing::reference_architecture();
  testing::set_reference_point(arch, 7);
  GoalContext c(arch);
  const int model = 1, np = static_cast<int>(c.tunables().size());
  c.prepare();
  const Eigen::VectorXcd z = c.eigen(model).values;
  std::vector<std::pair<int, Eigen::VectorXcd>> chosen;
  std::vector<int> order(z.size());
  for (int i = 0; i < z.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(z(a)) > std::abs(z(b)); });
  for (int i : order) {
    Eigen::VectorXcd dz;
    if (z(i).imag() < 0.0 || !c.eigenvalue_derivative(model, i, dz)) continue;
    if (dz.cwiseAbs().maxCoeff() < 1e-4) continue;  // a mode the gains barely move
    chosen.emplace_back(i, dz);
    if (chosen.size() == 4) break;
  }
  ASSERT_EQ(chosen.size(), 4u);
  for (const auto& [index, analytic] : chosen) {
    Eigen::VectorXcd numeric(np);
    for (int j = 0; j < np; ++j) {
      const int p = c.tunables()[j];
      const double x0 = arch.parameter(p).value, h = 1e-4 * std::max(1.0, std::abs(x0));
      const cd plus = eigenvalue_near(arch, c, model, p, x0 + h, z(index));
      const cd minus = eigenvalue_near(arch, c, model, p, x0 - h, z(index));
      arch.set_parameter(p, x0);
      numeric(j) = (plus - minus) / (2 * h);
    }
    expect_close(analytic, numeric, "eigenvalue " + std::to_string(index));
  }
}

// Every eigenvalue at least 1e-2 from the others (FD of a clustered pair is
// rounding noise), analytic against central differences. Returns how many
// were checked.
int check_separated_eigenvalue_derivatives(Architecture& arch, GoalContext& c, int model) {
  const int np = static_cast<int>(c.tunables().size());
  c.prepare();
  const Eigen::VectorXcd z = c.eigen(model).values;
  int checked = 0;
  for (int index = 0; index < z.size(); ++index) {
    if (z(index).imag() < 0.0) continue;
    double gap = std::numeric_limits<double>::infinity();
    for (int other = 0; other < z.size(); ++other) {
      if (other != index) gap = std::min(gap, std::abs(z(other) - z(index)));
    }
    if (gap < 1e-2) continue;
    Eigen::VectorXcd analytic;
    c.prepare();
    if (!c.eigenvalue_derivative(model, index, analytic)) continue;
    Eigen::VectorXcd numeric(np);
    for (int j = 0; j < np; ++j) {
      const int p = c.tunables()[j];
      const double x0 = arch.parameter(p).value, h = 1e-4 * std::max(1.0, std::abs(x0));
      cd e[4];  // at x0 + h, x0 - h, x0 + 2h, x0 - 2h
      const double offsets[4] = {h, -h, 2 * h, -2 * h};
      for (int side = 0; side < 4; ++side) {
        e[side] = eigenvalue_near(arch, c, model, p, x0 + offsets[side], z(index));
      }
      arch.set_parameter(p, x0);
      numeric(j) = (8.0 * (e[0] - e[1]) - (e[2] - e[3])) / (12 * h);  // fourth order
    }
    c.prepare();
    // Floor 1e-2 on the scale: derivatives that are exactly zero (a fixed
    // filter's poles) against differences at rounding level.
    const double scale = std::max(numeric.cwiseAbs().maxCoeff(), 1e-2);
    EXPECT_LE((analytic - numeric).cwiseAbs().maxCoeff(), 1e-5 * scale)
        << "eigenvalue " << index << " = " << z(index) << "\n analytic " << analytic.transpose()
        << "\n numeric  " << numeric.transpose();
    ++checked;
  }
  return checked;
}

// The derivatives are taken on each eigenvalue's own block of the block
// triangular A, which needs every dA entry between blocks to lie on an edge
// of A. Both cases: a generic point (blocks: loops, filters, feedforward
// states), and gains at exactly 0 whose dA still has the edges they cut:
// the feedforward gains' from the command filters into the loops, and the
// yaw and heave integrator gains', without which the integrators' poles sit
// outside the loops at z = 1 and kI moves them (whole matrix).
TEST(GoalContext, EigenvalueDerivativesOnBlocksAndOnTheWholeMatrix) {
  for (const bool cut : {false, true}) {
    SCOPED_TRACE(cut ? "gains at 0" : "generic point");
    Architecture arch = testing::reference_architecture();
    testing::set_reference_point(arch, 11);
    if (cut) {
      for (const std::string ax : {"roll", "pitch", "yaw", "heave"}) {
        arch.set_parameter(arch.parameter_index(ax + ".a"), 0.0);
        arch.set_parameter(arch.parameter_index(ax + ".c"), 0.0);
      }
      arch.set_parameter(arch.parameter_index("yaw.kI"), 0.0);
      arch.set_parameter(arch.parameter_index("heave.kI"), 0.0);
    }
    GoalContext c(arch);
    EXPECT_GE(check_separated_eigenvalue_derivatives(arch, c, 2), 8);
  }
}

}  // namespace
}  // namespace aerotune
