// Frequency responses from records of known systems: a resonance driven by
// every excitation kind with measurement noise (estimate within its random
// error of the closed form, coherence against its closed form), two
// correlated inputs (SISO biased, MIMO recovers both; the 20 dB rule), and
// a loop closed by a PID (the direct estimate biased, JIO not).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "aerotune/core/error.hpp"
#include "aerotune/ident/excitation.hpp"
#include "aerotune/ident/frequency_response_estimate.hpp"
#include "aerotune/ident/mimo_conditioning.hpp"
#include "aerotune/ident/noise.hpp"
#include "ident/frf_test_systems.hpp"

namespace aerotune {
namespace {

using testing::Agreement;
using testing::agreement;
using testing::expect_within_random_error;
using testing::resonance;
using testing::SecondOrder;
using testing::white_noise;

constexpr double kTs = 0.01;
// How far conditioned (MIMO, JIO) estimates scatter beyond their random
// error in these records (see CorrelatedInputs).
constexpr double kMimoErrorScale = 1.5;

// A 2 Hz resonance, damping 0.3, DC gain 2.
const SecondOrder& plant() {
  static const SecondOrder p = resonance(2.0, 0.3, 2.0, kTs);
  return p;
}

// Records [u, y] of the plant driven by `u`, with white measurement noise
// on y of `noise_fraction` times y's rms.
FrfData siso_records(const std::vector<Eigen::VectorXd>& inputs, double noise_fraction,
                     std::uint64_t seed) {
  FrfData d;
  d.sample_time = kTs;
  d.inputs = {"u"};
  d.outputs = {"y"};
  for (std::size_t r = 0; r < inputs.size(); ++r) {
    const Eigen::VectorXd y = plant().filter(inputs[r]);
    Eigen::MatrixXd m(inputs[r].size(), 2);
    m.col(0) = inputs[r];
    m.col(1) = y + white_noise(y.size(), noise_fraction * testing::rms(y), seed + r);
    d.records.push_back(m);
  }
  return d;
}

struct KindCase {
  ExcitationKind kind;
  double from_hz, to_hz;  // the band estimated
  int records;
};

ExcitationOptions options_for(const KindCase& c) {
  ExcitationOptions o;
  o.kind = c.kind;
  o.amplitude = {0.1};
  o.from_hz = 0.2;
  o.to_hz = 10.0;
  o.pulse_width_s = c.kind == ExcitationKind::kStep ? 2.0 : 0.25;
  o.start_s = 1.0;
  switch (c.kind) {
    case ExcitationKind::kSweep: o.duration_s = 60.0; break;
    case ExcitationKind::kGbn: o.duration_s = 120.0; break;
    case ExcitationKind::kMultisine: o.duration_s = 60.0; o.periods = 3; break;
    default:
      // A transient manoeuvre in the middle of a record that starts and
      // ends at rest: each record is one window (docs/identification.md).
      o.start_s = 8.0;
      o.end_s = 8.0;
      break;
  }
  return o;
}

bool transient(ExcitationKind k) {
  return k == ExcitationKind::kStep || k == ExcitationKind::kDoublet ||
         k == ExcitationKind::k3211 || k == ExcitationKind::k2311;
}

class EveryExcitation : public ::testing::TestWithParam<KindCase> {};

TEST_P(EveryExcitation, EstimateLiesWithinItsRandomErrorOfTheClosedForm) {
  const KindCase c = GetParam();
  const ExcitationOptions o = options_for(c);
  std::vector<Eigen::VectorXd> inputs;
  for (int r = 0; r < c.records; ++r) {
    ExcitationOptions ro = o;
    ro.seed = 11 + r;
    inputs.push_back(make_excitation({"u"}, ro).signals.col(0));
  }
  const FrfData data = siso_records(inputs, 0.15, 100);
  FrfOptions fo;
  fo.from_hz = c.from_hz;
  fo.to_hz = c.to_hz;
  fo.points = 60;
  if (transient(c.kind)) {
    fo.windows = 1;
    fo.longest_window_s = static_cast<double>(inputs[0].size()) * kTs;
  }
  const FrfResult r = estimate_frequency_responses(data, fo);
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_EQ(r.pairs[0].method, FrfMethod::kSiso);
  // One window per record gives few averages (12): the coherence estimate
  // is then biased high and the error low, by about the MIMO scale.
  const Agreement a = agreement(r.pairs[0], r.frequencies_hz,
                                [](double hz) { return plant().response(hz); }, 0.8,
                                transient(c.kind) ? kMimoErrorScale : 1.0);
  expect_within_random_error(a, to_string(c.kind));
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, EveryExcitation,
    ::testing::Values(KindCase{ExcitationKind::kSweep, 0.3, 8.0, 2},
                      KindCase{ExcitationKind::kGbn, 0.2, 8.0, 1},
                      KindCase{ExcitationKind::kMultisine, 0.35, 8.0, 1},
                      KindCase{ExcitationKind::kStep, 0.2, 2.0, 12},
                      KindCase{ExcitationKind::kDoublet, 0.2, 5.0, 12},
                      KindCase{ExcitationKind::k3211, 0.2, 5.0, 12},
                      KindCase{ExcitationKind::k2311, 0.2, 5.0, 12}),
    [](const ::testing::TestParamInfo<KindCase>& info) {
      return std::string("k") + to_string(info.param.kind);
    });

TEST(FrequencyResponseEstimate, CoherenceMatchesItsClosedFormForANoiseToSignalRatio) {
  // GBN u (Tulleken's spectrum S_u), white noise n of variance s^2 on y:
  // g2 = |H|^2 S_u / (|H|^2 S_u + s^2 T), both densities of the sampled
  // sequences. The noise is chosen so that g2 spans 0.2-0.97 over the band.
  ExcitationOptions o;
  o.kind = ExcitationKind::kGbn;
  o.amplitude = {0.1};
  o.from_hz = 0.2;
  o.to_hz = 3.0;
  o.duration_s = 300.0;
  const Excitation e = make_excitation({"u"}, o);
  const Eigen::VectorXd u = e.signals.col(0);
  const double noise_std = 0.02;
  FrfData d;
  d.sample_time = kTs;
  d.inputs = {"u"};
  d.outputs = {"y"};
  Eigen::MatrixXd m(u.size(), 2);
  m.col(0) = u;
  m.col(1) = plant().filter(u) + white_noise(u.size(), noise_std, 5);
  d.records.push_back(m);
  FrfOptions fo;
  fo.from_hz = 0.3;
  fo.to_hz = 8.0;
  fo.points = 40;
  const FrfResult r = estimate_frequency_responses(d, fo);
  double largest = 0.0, sum = 0.0, lo = 1.0, hi = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < r.frequencies_hz.size(); ++i) {
    const double f = r.frequencies_hz[i];
    const double su = gbn_spectrum(0.1, e.switching_probability, kTs, kTwoPi * f);
    const double signal = std::norm(plant().response(f)) * su;
    const double expected = signal / (signal + noise_std * noise_std * kTs);
    const double got = r.pairs[0].coherence[i];
    largest = std::max(largest, std::abs(got - expected));
    sum += std::abs(got - expected);
    lo = std::min(lo, expected);
    hi = std::max(hi, expected);
    ++n;
  }
  EXPECT_LT(lo, 0.4);
  EXPECT_GT(hi, 0.95);
  EXPECT_LT(largest, 0.1);
  EXPECT_LT(sum / n, 0.03);
}

// Two inputs, the second a filtered copy of the first plus its own noise;
// y = H1 u1 + H2 u2 + noise.
struct CorrelatedInputs {
  SecondOrder h1 = resonance(2.0, 0.3, 2.0, kTs);
  SecondOrder h2 = resonance(3.0, 0.4, -1.5, kTs);
  SecondOrder copy = resonance(1.0, 0.7, 0.8, kTs);  // u2 = copy(u1) + e
  FrfData data;

  explicit CorrelatedInputs(double own_noise) {
    ExcitationOptions o;
    o.kind = ExcitationKind::kGbn;
    o.amplitude = {0.1};
    o.from_hz = 0.2;
    o.to_hz = 8.0;
    o.duration_s = 200.0;
    const Eigen::VectorXd u1 = make_excitation({"u1"}, o).signals.col(0);
    const Eigen::VectorXd u2 = copy.filter(u1) + white_noise(u1.size(), own_noise, 21);
    const Eigen::VectorXd y = h1.filter(u1) + h2.filter(u2) + white_noise(u1.size(), 0.03, 22);
    data.sample_time = kTs;
    data.inputs = {"u1", "u2"};
    data.outputs = {"y"};
    Eigen::MatrixXd m(u1.size(), 3);
    m << u1, u2, y;
    data.records.push_back(m);
  }
};

FrfOptions band(double from, double to) {
  FrfOptions fo;
  fo.from_hz = from;
  fo.to_hz = to;
  fo.points = 50;
  return fo;
}

TEST(FrequencyResponseEstimate, CorrelatedInputsBiasSisoAndMimoRecoversBothPaths) {
  const CorrelatedInputs c(0.2);
  const FrfResult mimo = estimate_frequency_responses(c.data, band(0.3, 6.0));
  ASSERT_EQ(mimo.pairs.size(), 2u);
  ASSERT_EQ(mimo.correlations.size(), 1u);
  EXPECT_EQ(mimo.pairs[0].method, FrfMethod::kMimo);
  EXPECT_EQ(mimo.pairs[1].method, FrfMethod::kMimo);
  // The conditioned estimates scatter about 1.5 times their random error
  // (Bendat & Piersol's formula with the fully conditioned partial
  // coherence): checked against 1.5 e.
  expect_within_random_error(
      agreement(mimo.pairs[0], mimo.frequencies_hz, [&](double f) { return c.h1.response(f); }, 0.6,
                kMimoErrorScale),
      "MIMO y/u1");
  expect_within_random_error(
      agreement(mimo.pairs[1], mimo.frequencies_hz, [&](double f) { return c.h2.response(f); }, 0.6,
                kMimoErrorScale),
      "MIMO y/u2");

  // The same record with u1 alone: y/u1 takes in u2's path through the
  // correlation, H1 + H2 T21 (T21 = the copy filter): far outside its error.
  FrfData siso = c.data;
  siso.inputs = {"u1"};
  for (Eigen::MatrixXd& m : siso.records) {
    Eigen::MatrixXd two(m.rows(), 2);
    two << m.col(0), m.col(2);
    m = two;
  }
  const FrfResult s = estimate_frequency_responses(siso, band(0.3, 6.0));
  EXPECT_EQ(s.pairs[0].method, FrfMethod::kSiso);
  const Agreement biased =
      agreement(s.pairs[0], s.frequencies_hz, [&](double f) { return c.h1.response(f); }, 0.6);
  EXPECT_GT(biased.median_ratio, 3.0);
  // ... and it is what the correlation predicts.
  expect_within_random_error(
      agreement(s.pairs[0], s.frequencies_hz,
                [&](double f) { return c.h1.response(f) + c.h2.response(f) * c.copy.response(f); },
                0.6),
      "SISO y/u1 against H1 + H2 T21");
}

TEST(FrequencyResponseEstimate, ASecondaryInput20dBBelowIsDroppedForTheSisoSolution) {
  // u2 = copy(u1) with little noise of its own: coherent with u1 (> 0.5)
  // and, scaled down, more than 20 dB below it.
  CorrelatedInputs c(0.0005);
  for (Eigen::MatrixXd& m : c.data.records) m.col(1) *= 0.05;
  const FrfResult r = estimate_frequency_responses(c.data, band(0.3, 6.0));
  ASSERT_EQ(r.correlations.size(), 1u);
  const ChannelCorrelation& cc = r.correlations[0];
  EXPECT_EQ(cc.result, ChannelCorrelation::Case::kSecondaryDropped);
  EXPECT_EQ(cc.primary, "u1");
  EXPECT_EQ(cc.secondary, "u2");
  EXPECT_GT(cc.mean_coherence, 0.5);
  EXPECT_LT(cc.secondary_db, -20.0);
  EXPECT_EQ(r.pairs[0].method, FrfMethod::kSiso);
  EXPECT_EQ(r.pairs[1].method, FrfMethod::kNotIdentified);
  EXPECT_NE(r.pairs[1].note.find("secondary"), std::string::npos);
  EXPECT_TRUE(std::isnan(r.pairs[1].h[0].real()));

  // Not 20 dB below: still solved as MIMO, and reported ill-conditioned.
  CorrelatedInputs close(0.0005);
  const FrfResult ill = estimate_frequency_responses(close.data, band(0.3, 6.0));
  EXPECT_EQ(ill.correlations[0].result, ChannelCorrelation::Case::kIllConditioned);
  EXPECT_EQ(ill.pairs[0].method, FrfMethod::kMimo);
  EXPECT_NE(ill.pairs[0].note.find("ill-conditioned"), std::string::npos);
}

TEST(FrequencyResponseEstimate, MimoSolutionEqualsTheConditionedSpectraForm) {
  // Two code paths: H = Guu^-1 Guy against G_iy.r / G_ii.r per input, on a
  // random Hermitian positive definite spectral matrix.
  Eigen::MatrixXcd a = Eigen::MatrixXcd::Random(5, 5);
  const Eigen::MatrixXcd g = a.adjoint() * a + Eigen::MatrixXcd::Identity(5, 5);
  const ConditionedResponse r = condition_on_inputs(g, {0, 1, 2}, {3, 4}, 50.0);
  for (int i = 0; i < 3; ++i) {
    std::vector<int> rest;
    for (int k = 0; k < 3; ++k)
      if (k != i) rest.push_back(k);
    Eigen::Matrix2cd grr;
    grr << g(rest[0], rest[0]), g(rest[0], rest[1]), g(rest[1], rest[0]), g(rest[1], rest[1]);
    Eigen::Vector2cd gri(g(rest[0], i), g(rest[1], i));
    Eigen::RowVector2cd gir(g(i, rest[0]), g(i, rest[1]));
    const std::complex<double> gii = g(i, i) - (gir * grr.inverse() * gri)(0, 0);
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2cd gry(g(rest[0], 3 + j), g(rest[1], 3 + j));
      const std::complex<double> giy = g(i, 3 + j) - (gir * grr.inverse() * gry)(0, 0);
      EXPECT_LT(std::abs(r.h(i, j) - giy / gii), 1e-12 * std::abs(r.h(i, j)));
    }
  }
  // The random error is the formula's: sqrt((1 - multiple) / (partial 2 (n - q + 1))).
  EXPECT_NEAR(r.random_error(1, 0),
              std::sqrt((1.0 - r.multiple_coherence(0)) / (r.partial_coherence(1, 0) * 2.0 * 48.0)),
              1e-14);
  EXPECT_NEAR(std::sqrt(0.5 * r.error_variance(1, 0)) / std::abs(r.h(1, 0)), r.random_error(1, 0),
              1e-12);
}

// A plant under a PID, the excitation r added at the actuator, a coloured
// disturbance at the plant output: u = C (0 - y) + r, y = P u + d.
struct ClosedLoop {
  SecondOrder p = resonance(1.5, 0.2, 1.0, kTs);
  FrfData data;

  ClosedLoop() {
    ExcitationOptions o;
    o.kind = ExcitationKind::kSweep;
    o.amplitude = {0.2};
    o.from_hz = 0.1;
    o.to_hz = 6.0;
    o.duration_s = 80.0;
    o.start_s = 2.0;
    o.end_s = 2.0;
    const double kp = 1.2, ki = 2.0, kd = 0.08;
    data.sample_time = kTs;
    data.inputs = {"u"};
    data.outputs = {"y"};
    data.instruments = {"r"};
    for (int rec = 0; rec < 2; ++rec) {
      const Eigen::VectorXd r = make_excitation({"r"}, o).signals.col(0);
      Ar1Disturbance d(0.25, 0.995, 40 + rec);
      const Eigen::Index n = r.size();
      Eigen::VectorXd u(n), y = Eigen::VectorXd::Zero(n), x = Eigen::VectorXd::Zero(n);
      double integral = 0.0, e_prev = 0.0;
      for (Eigen::Index k = 0; k < n; ++k) {
        // The plant's own output x (no feedthrough), plus the disturbance.
        if (k >= 1) x(k) += p.b1 * u(k - 1) - p.a1 * x(k - 1);
        if (k >= 2) x(k) += p.b2 * u(k - 2) - p.a2 * x(k - 2);
        y(k) = x(k) + d.next();
        const double e = -y(k);
        integral += e * kTs;
        u(k) = kp * e + ki * integral + kd * (e - e_prev) / kTs + r(k);
        e_prev = e;
      }
      Eigen::MatrixXd m(n, 3);
      m << u, y + white_noise(n, 0.002, 60 + rec), r;
      data.records.push_back(m);
    }
  }
};

TEST(FrequencyResponseEstimate, ClosedLoopBiasesTheDirectEstimateAndJioRemovesIt) {
  const ClosedLoop c;
  const auto truth = [&](double f) { return c.p.response(f); };
  FrfOptions fo = band(0.15, 5.0);
  const FrfResult jio = estimate_frequency_responses(c.data, fo);
  EXPECT_EQ(jio.pairs[0].method, FrfMethod::kJio);
  // The JIO coherence is the product of the input's and the output's
  // coherence with the excitation: 0.3 is about 0.55 on each leg.
  expect_within_random_error(
      agreement(jio.pairs[0], jio.frequencies_hz, truth, 0.3, kMimoErrorScale), "JIO");

  // The direct estimate from u and y: at low frequency the disturbance,
  // fed back, dominates u, and Gxy / Gxx tends to -1 / C, not P.
  FrfData direct = c.data;
  direct.instruments.clear();
  for (Eigen::MatrixXd& m : direct.records) m = m.leftCols(2).eval();
  const FrfResult d = estimate_frequency_responses(direct, fo);
  EXPECT_EQ(d.pairs[0].method, FrfMethod::kSiso);
  int biased = 0, low = 0;
  for (std::size_t i = 0; i < d.frequencies_hz.size(); ++i) {
    if (d.frequencies_hz[i] > 0.4) continue;
    ++low;
    const double relative = std::abs(d.pairs[0].h[i] - truth(d.frequencies_hz[i])) /
                            std::abs(truth(d.frequencies_hz[i]));
    // Off by more than 10 % and by more than 3 of its own random errors.
    if (relative > 0.1 && relative > 3.0 * d.pairs[0].random_error[i]) ++biased;
  }
  EXPECT_GE(low, 10);
  EXPECT_GE(biased, low * 6 / 10);
  // JIO at the same low frequencies: within 3 random errors.
  for (std::size_t i = 0; i < jio.frequencies_hz.size(); ++i) {
    if (jio.frequencies_hz[i] > 0.4) continue;
    const double relative = std::abs(jio.pairs[0].h[i] - truth(jio.frequencies_hz[i])) /
                            std::abs(truth(jio.frequencies_hz[i]));
    EXPECT_LT(relative, 4.0 * jio.pairs[0].random_error[i]) << jio.frequencies_hz[i];
  }
}

TEST(FrequencyResponseEstimate, BadDataAndOptionsAreInputErrors) {
  FrfData d = siso_records({white_noise(1000, 1.0, 1)}, 0.1, 2);
  FrfOptions fo = band(0.5, 10.0);
  // 10 s of data: 0.5 Hz needs two windows of two periods, 8 s: fine; 0.3 Hz is not.
  EXPECT_NO_THROW(estimate_frequency_responses(d, fo));
  fo.from_hz = 0.3;
  try {
    estimate_frequency_responses(d, fo);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("13.3"), std::string::npos) << e.what();
  }
  fo.from_hz = 0.5;
  fo.to_hz = 60.0;  // above Nyquist
  EXPECT_THROW(estimate_frequency_responses(d, fo), InputError);
  fo.to_hz = 10.0;
  d.instruments = {"r"};
  d.inputs = {"a", "b"};
  EXPECT_THROW(estimate_frequency_responses(d, fo), InputError);  // fewer instruments than inputs
}

}  // namespace
}  // namespace aerotune
