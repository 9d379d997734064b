// Excitation signals for flight-test identification (docs/identification.md,
// sec. 1): what a flight computer adds to an actuator command, sampled at
// its rate, in the actuator's units. Every signal is zero outside its
// active span; a signal that would leave the actuator range is an error,
// never a clipped signal.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

namespace aerotune {

enum class ExcitationKind {
  kStep,       // +A for dt, then 0
  kDoublet,    // +A for dt, -A for dt
  k3211,       // +A 3 dt, -A 2 dt, +A dt, -A dt
  k2311,       // +A 2 dt, -A 3 dt, +A dt, -A dt
  kSweep,      // log frequency sweep with fade-in and fade-out (Tischler)
  kGbn,        // generalised binary noise (Tulleken)
  kMultisine,  // Schroeder-phased multisine, minimised crest factor (Morelli)
};
const char* to_string(ExcitationKind kind);  // "step", "doublet", "3211", "2311", ...
// The kind named `name`; InputError with did-you-mean otherwise.
ExcitationKind parse_excitation_kind(const std::string& name);
std::vector<std::string> excitation_kind_names();

struct ExcitationOptions {
  ExcitationKind kind = ExcitationKind::kSweep;
  // Sample rate of the flight computer (Hz), > 0.
  double rate_hz = 100.0;
  // A: pulse height (multisteps), sweep amplitude, GBN level, multisine peak
  // (actuator units), > 0. One value for every signal, or one per signal.
  std::vector<double> amplitude = {0.1};
  // Multisteps: the pulse width dt (s), > 0.
  double pulse_width_s = 1.0;
  // Band to excite (Hz), 0 < from_hz < to_hz < Nyquist: sweep, GBN, multisine.
  double from_hz = 0.1;
  double to_hz = 10.0;
  // Active length of the signal (s): the sweep's T, the GBN's length, the
  // multisine's length (an integer number of its periods). 0 for the
  // multisteps: their length is fixed by dt.
  double duration_s = 0.0;
  // Sweep: raised-cosine fade-in (s) at the start, 0 = one period of
  // from_hz; fade-out (s) at the end, 0 = two periods of to_hz.
  double fade_in_s = 0.0;
  double fade_out_s = 0.0;
  // Multisine: periods in duration_s (>= 1); the components are the
  // harmonics of periods / duration_s inside [from_hz, to_hz].
  int periods = 1;
  // Multisine: iterations of the crest-factor reduction (>= 0; 0 keeps
  // Schroeder's phases).
  int crest_iterations = 200;
  // Quiet time before the signal starts (s), >= 0.
  double start_s = 0.0;
  // Quiet time after it ends (s), >= 0.
  double end_s = 0.0;
  // Seed of the GBN switching (each signal its own stream).
  std::uint64_t seed = 1;
  // The actuator range the signal must stay inside (lower < upper); the
  // default is no limit.
  double lower = -1e300;
  double upper = 1e300;

  // Throws InputError naming the first bad field.
  void validate(int signals) const;
};

struct ExcitationSignalSummary {
  std::string name;
  double amplitude = 0.0;     // A as given
  double peak = 0.0;          // max |x| (actuator units)
  double rms = 0.0;           // over the active span
  double crest_factor = 0.0;  // peak / rms
  // The band actually excited: where the one-sided power spectrum,
  // averaged over bands of 1/12 decade, is within 20 dB of its largest band
  // (Hz), between 1/record length and Nyquist.
  double excited_from_hz = 0.0;
  double excited_to_hz = 0.0;
  double active_from_s = 0.0;  // first and last instant of the active span
  double active_to_s = 0.0;
  // Multisine: the harmonics (multiples of 1/period) this signal carries.
  std::vector<int> harmonics;
};

struct Excitation {
  ExcitationKind kind = ExcitationKind::kSweep;
  Eigen::VectorXd t;                // k / rate (s)
  Eigen::MatrixXd signals;          // samples x signals
  std::vector<std::string> names;   // one per column
  std::vector<ExcitationSignalSummary> summary;  // one per column
  // Sweep: the recommended minimum duration, five periods of the lowest
  // frequency (docs/identification.md); the sweep's exact end, on a zero
  // crossing (s, from the start of the sweep).
  double recommended_min_duration_s = 0.0;
  double sweep_end_s = 0.0;
  // GBN: the switching probability per sample and the mean hold (s).
  double switching_probability = 0.0;
  double mean_hold_s = 0.0;
  // Multisine: the period (s).
  double period_s = 0.0;
  std::vector<std::string> notes;  // e.g. a duration below the recommended one
};

// One signal per name. Every signal is independent: GBN streams are seeded
// apart, multisines take interleaved harmonics (mutually orthogonal over a
// period), multisteps and sweeps are the same on every signal (use a
// schedule to fly them one axis at a time). Throws InputError for bad
// options and for a signal that leaves [lower, upper].
Excitation make_excitation(const std::vector<std::string>& names, const ExcitationOptions& options);

// A multi-axis test: the signal of `options` on each name in turn, `gap_s`
// of quiet between them (and options.start_s / end_s around the whole),
// every other signal zero meanwhile. The summary's active spans say which
// axis is excited when.
Excitation make_excitation_schedule(const std::vector<std::string>& names,
                                    const ExcitationOptions& options, double gap_s);

// Peak / rms of x over its whole length (0 for a zero signal).
double crest_factor(const Eigen::Ref<const Eigen::VectorXd>& x);

// Spectrum of the GBN flip process (Tulleken): level +-a, switching
// probability p per sample of length T: a^2 T (1 - q^2) / (1 - 2 q cos(w T)
// + q^2), q = 1 - 2 p (two-sided, per rad/s * 2 pi: the density of the
// sampled sequence). For tests and for choosing p.
double gbn_spectrum(double amplitude, double switching_probability, double sample_time,
                    double w_rad_s);

// The switching probability whose GBN spectrum is down 3 dB at `to_hz`
// (the band's upper edge), at most 0.5 (white).
double gbn_switching_probability(double to_hz, double sample_time);

}  // namespace aerotune
