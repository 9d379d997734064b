// Excitation signals against their definitions: pulse sequences, the sweep's
// frequency law and zero-crossing end, the GBN's switching rate and
// spectrum (Tulleken's closed form), multisine orthogonality and crest
// factor, schedules, and the range check.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/ident/excitation.hpp"

namespace aerotune {
namespace {

ExcitationOptions multistep(ExcitationKind kind) {
  ExcitationOptions o;
  o.kind = kind;
  o.amplitude = {0.2};
  o.pulse_width_s = 0.5;
  o.start_s = 1.0;
  o.end_s = 2.0;
  return o;
}

TEST(Excitation, MultistepsFollowTheirPulseWidths) {
  const std::vector<std::pair<ExcitationKind, std::vector<int>>> cases = {
      {ExcitationKind::kStep, {1}},
      {ExcitationKind::kDoublet, {1, 1}},
      {ExcitationKind::k3211, {3, 2, 1, 1}},
      {ExcitationKind::k2311, {2, 3, 1, 1}}};
  for (const auto& [kind, widths] : cases) {
    const Excitation e = make_excitation({"dlat_sid"}, multistep(kind));
    int total = 0;
    for (const int w : widths) total += w;
    // 1 s quiet, the pulses (50 samples per dt), the return to zero, 2 s quiet.
    ASSERT_EQ(e.t.size(), 100 + 50 * total + 1 + 200) << to_string(kind);
    Eigen::Index k = 100;
    double sign = 1.0;
    for (const int w : widths) {
      for (int s = 0; s < 50 * w; ++s, ++k) ASSERT_EQ(e.signals(k, 0), sign * 0.2) << k;
      sign = -sign;
    }
    EXPECT_EQ(e.signals.col(0).head(100).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(e.signals.col(0).tail(e.t.size() - k).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_DOUBLE_EQ(e.summary[0].crest_factor, 1.0);  // +-A throughout its active span
    EXPECT_DOUBLE_EQ(e.summary[0].active_from_s, 1.0);
    EXPECT_DOUBLE_EQ(e.t(1) - e.t(0), 0.01);
  }
}

TEST(Excitation, DoubletExcitesTheBandAroundItsPeak) {
  // A doublet's energy peaks near w = 2.3 / dt (dt = 0.5 s: 0.73 Hz); the
  // band reported must contain it and lie within a decade of it either way.
  const Excitation e = make_excitation({"u"}, multistep(ExcitationKind::kDoublet));
  const double peak_hz = 2.3 / 0.5 / kTwoPi;
  EXPECT_LT(e.summary[0].excited_from_hz, peak_hz);
  EXPECT_GT(e.summary[0].excited_to_hz, peak_hz);
  EXPECT_GT(e.summary[0].excited_from_hz, peak_hz / 10.0);
  EXPECT_LT(e.summary[0].excited_to_hz, peak_hz * 10.0);
}

TEST(Excitation, SweepFollowsTheLogLawAndEndsOnAZeroCrossing) {
  ExcitationOptions o;
  o.kind = ExcitationKind::kSweep;
  o.from_hz = 0.2;
  o.to_hz = 8.0;
  o.duration_s = 60.0;
  o.amplitude = {0.1};
  const Excitation e = make_excitation({"dlon_sid"}, o);
  // w(t) = w0 + C2 (w1 - w0)(exp(4 t / T) - 1): its phase at the end is a
  // multiple of pi, within one period of T.
  const double w0 = kTwoPi * 0.2, w1 = kTwoPi * 8.0, T = 60.0, C2 = 0.0187;
  const auto phase = [&](double t) {
    return w0 * t + C2 * (w1 - w0) * ((T / 4.0) * std::expm1(4.0 * t / T) - t);
  };
  const double end = e.sweep_end_s;
  EXPECT_LE(end, T);
  EXPECT_GT(end, T - 1.0 / 8.0);
  const double cycles = phase(end) / kPi;
  EXPECT_NEAR(cycles, std::round(cycles), 1e-6);
  // Past the fade-in (5 s) the samples are A sin(phase) exactly.
  for (int k = 600; k < 5000; k += 37) {
    const double t = k * 0.01;
    ASSERT_NEAR(e.signals(k, 0), 0.1 * std::sin(phase(t)), 1e-12) << t;
  }
  EXPECT_EQ(e.signals(0, 0), 0.0);  // faded in from zero
  EXPECT_NEAR(e.summary[0].peak, 0.1, 1e-3);
  // A sine's crest factor is sqrt(2); the fades raise it a little.
  EXPECT_GT(e.summary[0].crest_factor, std::sqrt(2.0));
  EXPECT_LT(e.summary[0].crest_factor, 1.6);
  EXPECT_DOUBLE_EQ(e.recommended_min_duration_s, 25.0);  // five periods of 0.2 Hz
  EXPECT_TRUE(e.notes.empty());
  // The band excited is the band swept; the fade-in spreads some energy
  // below from-hz (within 20 dB of the peak down to about half of it).
  EXPECT_LE(e.summary[0].excited_from_hz, 0.2);
  EXPECT_GE(e.summary[0].excited_from_hz, 0.1);
  EXPECT_NEAR(std::log10(e.summary[0].excited_to_hz), std::log10(8.0), 0.1);

  o.duration_s = 10.0;  // shorter than recommended: a note, not an error
  EXPECT_FALSE(make_excitation({"dlon_sid"}, o).notes.empty());
  o.duration_s = 4.0;  // less than one period of 0.2 Hz: an error
  EXPECT_THROW(make_excitation({"dlon_sid"}, o), InputError);
}

TEST(Excitation, GbnSwitchesAtItsProbabilityAndMatchesTullekensSpectrum) {
  const double ts = 0.01;
  const double p = gbn_switching_probability(5.0, ts);
  // The spectrum is down 3 dB at the band edge.
  EXPECT_NEAR(gbn_spectrum(1.0, p, ts, kTwoPi * 5.0) / gbn_spectrum(1.0, p, ts, 0.0), 0.5, 1e-12);
  // A band reaching Nyquist needs (nearly) white noise, never more than p = 0.5.
  EXPECT_GT(gbn_switching_probability(49.0, ts), 0.4);
  EXPECT_LE(gbn_switching_probability(49.0, ts), 0.5);
  EXPECT_LT(gbn_switching_probability(0.5, ts), gbn_switching_probability(5.0, ts));

  ExcitationOptions o;
  o.kind = ExcitationKind::kGbn;
  o.from_hz = 0.1;
  o.to_hz = 5.0;
  o.duration_s = 600.0;
  o.amplitude = {0.05};
  o.seed = 7;
  const Excitation e = make_excitation({"a", "b"}, o);
  EXPECT_DOUBLE_EQ(e.switching_probability, p);
  EXPECT_DOUBLE_EQ(e.mean_hold_s, ts / p);
  const Eigen::Index n = e.signals.rows();
  ASSERT_EQ(n, 60000);
  for (Eigen::Index c = 0; c < 2; ++c) {
    EXPECT_EQ(e.signals.col(c).cwiseAbs().minCoeff(), 0.05);
    EXPECT_EQ(e.signals.col(c).cwiseAbs().maxCoeff(), 0.05);
    int flips = 0;
    for (Eigen::Index k = 1; k < n; ++k) flips += e.signals(k, c) != e.signals(k - 1, c);
    // Binomial(n - 1, p): within 4 standard deviations.
    const double mean = (n - 1) * p, sd = std::sqrt((n - 1) * p * (1.0 - p));
    EXPECT_NEAR(flips, mean, 4.0 * sd);
    // Autocorrelation at lag m is a^2 q^m (q = 1 - 2p).
    const double q = 1.0 - 2.0 * p;
    for (const int lag : {1, 5, 20}) {
      const double r = e.signals.col(c).head(n - lag).dot(e.signals.col(c).tail(n - lag)) /
                       static_cast<double>(n - lag);
      EXPECT_NEAR(r / (0.05 * 0.05), std::pow(q, lag), 0.05) << lag;
    }
  }
  // Independent streams: the cross-correlation is at the noise level.
  const double cross = e.signals.col(0).dot(e.signals.col(1)) / (n * 0.05 * 0.05);
  EXPECT_LT(std::abs(cross), 0.05);
}

TEST(Excitation, MultisinesAreOrthogonalWithALowCrestFactor) {
  ExcitationOptions o;
  o.kind = ExcitationKind::kMultisine;
  o.from_hz = 0.2;
  o.to_hz = 4.0;
  o.duration_s = 40.0;
  o.periods = 2;
  o.amplitude = {0.1, 0.05, 0.08};
  const Excitation e = make_excitation({"dlat_sid", "dlon_sid", "dped_sid"}, o);
  ASSERT_DOUBLE_EQ(e.period_s, 20.0);
  const Eigen::Index n = e.signals.rows();
  ASSERT_EQ(n, 4000);
  // Interleaved harmonics of 1/20 Hz from 0.2 Hz (k = 4) to 4 Hz (k = 80).
  std::vector<int> all;
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(e.summary[c].peak, o.amplitude[c], 1e-12);
    for (const int k : e.summary[c].harmonics) all.push_back(k);
    EXPECT_EQ(e.summary[c].harmonics.front(), 4 + c);
    // Equal-amplitude components: the crest factor of Schroeder's phases
    // (about 1.7 for tens of components) or better, far below a sum of
    // in-phase cosines (sqrt(2 K)).
    EXPECT_LT(e.summary[c].crest_factor, 1.75) << c;
    // The spectrum: power at the signal's own harmonics only.
    double own = 0.0, other = 0.0;
    for (int k = 1; k < 200; ++k) {
      std::complex<double> x = 0.0;
      for (Eigen::Index s = 0; s < 2000; ++s)
        x += e.signals(s, c) * std::polar(1.0, -kTwoPi * k * s / 2000.0);
      const bool mine = std::find(e.summary[c].harmonics.begin(), e.summary[c].harmonics.end(), k) !=
                        e.summary[c].harmonics.end();
      (mine ? own : other) += std::norm(x);
    }
    EXPECT_LT(other, 1e-20 * own) << c;
  }
  std::sort(all.begin(), all.end());
  ASSERT_EQ(all.size(), 77u);
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i], static_cast<int>(4 + i));
  // Mutually orthogonal over a period.
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b)
      EXPECT_LT(std::abs(e.signals.col(a).head(2000).dot(e.signals.col(b).head(2000))),
                1e-10 * e.signals.col(a).head(2000).norm() * e.signals.col(b).head(2000).norm());
  // The crest-factor passes improve on Schroeder's phases alone.
  o.crest_iterations = 0;
  const Excitation schroeder = make_excitation({"dlat_sid", "dlon_sid", "dped_sid"}, o);
  EXPECT_LT(e.summary[0].crest_factor, schroeder.summary[0].crest_factor);
}

TEST(Excitation, ScheduleExcitesOneAxisAtATime) {
  ExcitationOptions o = multistep(ExcitationKind::k3211);
  o.amplitude = {0.1, 0.2};
  const Excitation e = make_excitation_schedule({"dlat_sid", "dlon_sid"}, o, 3.0);
  // Slot of each: 7 dt + the return sample = 351 samples; 3 s gap.
  ASSERT_EQ(e.t.size(), 100 + 351 + 300 + 351 + 200);
  EXPECT_DOUBLE_EQ(e.summary[0].active_from_s, 1.0);
  EXPECT_DOUBLE_EQ(e.summary[1].active_from_s, 1.0 + 3.51 + 3.0);
  for (Eigen::Index k = 0; k < e.t.size(); ++k)
    ASSERT_FALSE(e.signals(k, 0) != 0.0 && e.signals(k, 1) != 0.0) << "both at " << e.t(k);
  EXPECT_EQ(e.signals.col(1).cwiseAbs().maxCoeff(), 0.2);
}

TEST(Excitation, ASignalOutsideTheRangeIsAnError) {
  ExcitationOptions o = multistep(ExcitationKind::kDoublet);
  o.lower = -0.15;
  o.upper = 0.15;
  try {
    make_excitation({"dlat_sid"}, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dlat_sid"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.15"), std::string::npos) << e.what();
  }
  o.upper = 0.25;
  o.lower = -0.25;
  EXPECT_NO_THROW(make_excitation({"dlat_sid"}, o));
  EXPECT_THROW(parse_excitation_kind("swep"), InputError);
}

}  // namespace
}  // namespace aerotune
