// Relay experiment: switching logic, schedule, noise, and the describing-
// function prediction against the observed limit cycle.
#include "aerotune/core/constants.hpp"
#include "aerotune/ident/relay.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/ident/describing_function.hpp"
#include "aerotune/ident/noise.hpp"
#include "aerotune/lti/discretize.hpp"
#include "ident/test_systems.hpp"

namespace aerotune {
namespace {


// k / (s/5 + 1)^3: a low-pass plant, where the describing function is
// accurate; w180 = 5 sqrt(3) rad/s, w90 = 5 tan(30 deg) rad/s.
StateSpace third_order_lag_continuous(double k) {
  Eigen::MatrixXd a(3, 3), b(3, 1), c(1, 3), d(1, 1);
  a << -5, 0, 0, 5, -5, 0, 0, 5, -5;
  b << 5 * k, 0, 0;
  c << 0, 0, 1;
  d << 0;
  return StateSpace(a, b, c, d);
}

StateSpace third_order_lag(double dt, double k) {
  return discretize(third_order_lag_continuous(k), dt);
}

TEST(DescribingFunction, MatchesTheClosedForm) {
  // |N| = 4d/(pi a) and arg N = -asin(eps/a).
  for (double a : {0.1, 0.3, 1.0, 5.0}) {
    const std::complex<double> n = relay_describing_function(0.3, 0.1, a);
    EXPECT_NEAR(std::abs(n), 4 * 0.3 / (kPi * a), 1e-15);
    EXPECT_NEAR(std::arg(n), -std::asin(0.1 / a), 1e-15);
  }
  EXPECT_NEAR(relay_describing_function(1.0, 0.0, 2.0).imag(), 0.0, 0.0);
  EXPECT_THROW(relay_describing_function(1.0, 0.5, 0.4), InputError);
}

TEST(RelayExperiment, DescribingFunctionPredictsTheOscillation) {
  // Plain relay: w where the loop phase (with the 1-sample decision delay)
  // meets -1/N(a); integrator path: near the -90 deg frequency of the plant.
  const StateSpace plant = third_order_lag(0.01, 2.0);
  RelayOptions o;
  o.amplitude = 1.0;
  o.hysteresis = 0.05;
  o.integrator_hysteresis = 0.0;
  o.schedule = {{RelayPath::kRelay, 20.0}, {RelayPath::kIntegratorRelay, 30.0}};
  o.duration_s = 50.0;
  const RelayExperiment e = run_relay_experiment(plant, {}, o);
  ASSERT_EQ(e.segments.size(), 2u);
  for (const RelayOscillation& s : e.segments) {
    ASSERT_TRUE(s.observed) << s.note;
    ASSERT_TRUE(s.predicted.exists) << s.predicted.note;
    const std::string figures =
        fmt::format("{}: observed w {:.4f} rad/s a {:.4f}, predicted w {:.4f} a {:.4f}",
                    to_string(s.path), s.frequency_rad_s, s.amplitude,
                    s.predicted.frequency_rad_s, s.predicted.output_amplitude);
    // Tolerances of the first-harmonic approximation on a 3rd-order lag.
    EXPECT_NEAR(s.frequency_rad_s / s.predicted.frequency_rad_s, 1.0, 0.03) << figures;
    EXPECT_NEAR(s.amplitude / s.predicted.output_amplitude, 1.0, 0.08) << figures;
    std::printf("%s\n", figures.c_str());
  }
  // Ideal relay, no delay, continuous plant: the classic w180 = 5 sqrt(3)
  // rad/s and a = 4 d |G(j w180)| / pi = 4 * 2 / 8 / pi.
  RelayOptions ideal = o;
  ideal.hysteresis = 0.0;
  ideal.decision_delay_samples = 0;
  const StateSpace continuous_plant = third_order_lag_continuous(2.0);
  const RelayPrediction p =
      predict_relay_oscillation(continuous_plant, 0, 0, RelayPath::kRelay, ideal);
  ASSERT_TRUE(p.exists);
  EXPECT_NEAR(p.frequency_rad_s, 5.0 * std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(p.output_amplitude, 4.0 * 2.0 / 8.0 / kPi, 1e-9);
}

TEST(RelayExperiment, FollowsTheScheduleAndTheHysteresis) {
  const StateSpace loop = testing::second_order(0.01, 5.0, 0.4);
  RelayOptions o;
  o.noise_std = 0.02;
  o.schedule = {{RelayPath::kRelay, 3.0}, {RelayPath::kIntegratorRelay, 4.5}};
  o.duration_s = 20.0;
  const RelayExperiment e = run_relay_experiment(loop, {}, o);
  ASSERT_EQ(e.t.size(), 2000);
  ASSERT_EQ(e.segments.size(), 6u);  // 0-3, 3-7.5, 7.5-10.5, 10.5-15, 15-18, 18-20 (cut)
  EXPECT_EQ(e.segments[0].path, RelayPath::kRelay);
  EXPECT_EQ(e.segments[1].path, RelayPath::kIntegratorRelay);
  EXPECT_NEAR(e.segments[1].start_s, 3.0, 1e-12);
  EXPECT_NEAR(e.segments[2].start_s, 7.5, 1e-12);
  EXPECT_NEAR(e.segments.back().end_s, 20.0, 1e-12);
  EXPECT_EQ(e.u(0), 0.3);
  for (Eigen::Index k = 0; k < e.u.size(); ++k) ASSERT_EQ(std::abs(e.u(k)), 0.3);
  // In relay segments a switch at k means the measurement at k-1 (decision
  // delay 1) was beyond the hysteresis on the far side.
  int switches = 0;
  for (const RelayOscillation& s : e.segments) {
    if (s.path != RelayPath::kRelay) continue;
    for (Eigen::Index k = static_cast<Eigen::Index>(std::llround(s.start_s / 0.01)) + 1;
         k < static_cast<Eigen::Index>(std::llround(s.end_s / 0.01)); ++k) {
      if (e.u(k) == e.u(k - 1)) continue;
      ++switches;
      const double err = -e.y(k - 1);
      if (e.u(k) < 0) EXPECT_LT(err, -o.hysteresis) << "k = " << k;
      else EXPECT_GT(err, o.hysteresis) << "k = " << k;
    }
  }
  EXPECT_GT(switches, 20);
  // Measurement noise only: y - y_clean is the noise, with the given std.
  const Eigen::VectorXd n = e.y - e.y_clean;
  EXPECT_NEAR(std::sqrt(n.squaredNorm() / n.size()), 0.02, 0.002);
}

TEST(RelayExperiment, SameSeedSameRecordToTheLastBit) {
  const StateSpace loop = testing::r50_roll_loop(0.01);
  RelayOptions o;
  o.noise_std = 0.01;
  o.disturbance_std = 0.02;
  o.seed = 42;
  const RelayExperiment a = run_relay_experiment(loop, {}, o);
  const RelayExperiment b = run_relay_experiment(loop, {}, o);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.u, b.u);
  o.seed = 43;
  const RelayExperiment c = run_relay_experiment(loop, {}, o);
  EXPECT_NE(a.y, c.y);
  // The two streams are independent: switching one off leaves the other as
  // it was. a: y - y_clean = v + n; noise only: n; disturbance only: v.
  o.seed = 42;
  RelayOptions noise_only = o, dist_only = o;
  noise_only.disturbance_std = 0.0;
  dist_only.noise_std = 0.0;
  const RelayExperiment n = run_relay_experiment(loop, {}, noise_only);
  const RelayExperiment v = run_relay_experiment(loop, {}, dist_only);
  const Eigen::VectorXd both = a.y - a.y_clean;
  const Eigen::VectorXd sum = (n.y - n.y_clean) + (v.y - v.y_clean);
  EXPECT_LT((both - sum).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Noise, GaussianAndAr1Statistics) {
  GaussianNoise g(1);
  const int m = 200000;
  double s = 0, s2 = 0, s4 = 0;
  for (int k = 0; k < m; ++k) {
    const double x = g.next();
    s += x;
    s2 += x * x;
    s4 += x * x * x * x;
  }
  EXPECT_NEAR(s / m, 0.0, 0.01);
  EXPECT_NEAR(s2 / m, 1.0, 0.01);
  EXPECT_NEAR(s4 / m, 3.0, 0.05);  // normal kurtosis
  Ar1Disturbance v(0.5, 0.9, 3);
  Eigen::VectorXd x(m);
  for (int k = 0; k < m; ++k) x(k) = v.next();
  const double var = x.squaredNorm() / m;
  const double lag1 = x.head(m - 1).dot(x.tail(m - 1)) / (m - 1) / var;
  EXPECT_NEAR(std::sqrt(var), 0.5, 0.02);
  EXPECT_NEAR(lag1, 0.9, 0.01);
}

TEST(RelayExperiment, DisturbanceThroughAnInput) {
  // Loop with a second input d entering like the set point: y = G (r + d).
  const StateSpace g = testing::second_order(0.01, 5.0, 0.4);
  Eigen::MatrixXd b(2, 2);
  b << g.b(), g.b();
  const StateSpace loop(g.a(), b, g.c(), Eigen::MatrixXd::Zero(1, 2), 0.01, {},
                        {{"r", ""}, {"d", ""}}, {{"y", ""}});
  RelayOptions o;
  o.disturbance_std = 0.05;
  RelayChannels ch;
  ch.disturbance_input = 1;
  const RelayExperiment e = run_relay_experiment(loop, ch, o);
  EXPECT_EQ(e.y, e.y_clean);  // nothing added at the output
  o.disturbance_std = 0.0;
  const RelayExperiment quiet = run_relay_experiment(loop, ch, o);
  EXPECT_GT((e.y - quiet.y).cwiseAbs().maxCoeff(), 0.01);
  ch.disturbance_input = 0;
  EXPECT_THROW(run_relay_experiment(loop, ch, o), InputError);
}

TEST(RelayExperiment, BadOptionsAndLoopsAreInputErrors) {
  const StateSpace loop = testing::first_order(0.01, 0.5);
  RelayOptions o;
  o.disturbance_pole = 1.0;
  try {
    run_relay_experiment(loop, {}, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("|a| < 1"), std::string::npos) << e.what();
  }
  o = RelayOptions{};
  o.schedule.clear();
  EXPECT_THROW(o.validate(), InputError);
  o = RelayOptions{};
  o.amplitude = 0.0;
  EXPECT_THROW(o.validate(), InputError);
  RelayChannels ch;
  ch.output = 3;
  EXPECT_THROW(run_relay_experiment(loop, ch, RelayOptions{}), InputError);
  EXPECT_THROW(run_relay_experiment(testing::r50_roll_loop_continuous(), {}, RelayOptions{}),
               InputError);
  // A first-order loop has no describing-function limit cycle for the plain
  // relay (its Nyquist curve never reaches -1/N): reported, not invented.
  const RelayPrediction p =
      predict_relay_oscillation(loop, 0, 0, RelayPath::kRelay, RelayOptions{});
  EXPECT_FALSE(p.exists);
  EXPECT_FALSE(p.note.empty());
}

}  // namespace
}  // namespace aerotune
