#include "aerotune/ident/excitation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/core/text.hpp"
#include "ident/excitation_spectrum.hpp"
#include "ident/multisine.hpp"

namespace aerotune {

namespace {

struct KindName {
  ExcitationKind kind;
  const char* name;
};
constexpr KindName kKinds[] = {
    {ExcitationKind::kStep, "step"},   {ExcitationKind::kDoublet, "doublet"},
    {ExcitationKind::k3211, "3211"},   {ExcitationKind::k2311, "2311"},
    {ExcitationKind::kSweep, "sweep"}, {ExcitationKind::kGbn, "gbn"},
    {ExcitationKind::kMultisine, "multisine"}};

bool is_multistep(ExcitationKind k) {
  return k == ExcitationKind::kStep || k == ExcitationKind::kDoublet ||
         k == ExcitationKind::k3211 || k == ExcitationKind::k2311;
}

// Pulse widths (in dt) with alternating sign, first positive.
std::vector<int> pulse_widths(ExcitationKind k) {
  switch (k) {
    case ExcitationKind::kStep: return {1};
    case ExcitationKind::kDoublet: return {1, 1};
    case ExcitationKind::k3211: return {3, 2, 1, 1};
    case ExcitationKind::k2311: return {2, 3, 1, 1};
    default: return {};
  }
}

// Sweep (Tischler): w(t) = w0 + C2 (w1 - w0) (exp(C1 t / T) - 1); its phase.
constexpr double kSweepC1 = 4.0;
constexpr double kSweepC2 = 0.0187;

double sweep_phase(double t, double w0, double w1, double T) {
  const double dw = kSweepC2 * (w1 - w0);
  return w0 * t + dw * ((T / kSweepC1) * std::expm1(kSweepC1 * t / T) - t);
}

// Raised-cosine taper: 0 at x = 0, 1 at x = 1.
double taper(double x) { return x <= 0.0 ? 0.0 : x >= 1.0 ? 1.0 : 0.5 * (1.0 - std::cos(kPi * x)); }

// The sweep's active part (samples at k / rate, k = 0.. until the end on a
// zero crossing); `end_s` receives that end.
Eigen::VectorXd sweep_samples(const ExcitationOptions& o, double amplitude, double* end_s) {
  const double w0 = kTwoPi * o.from_hz, w1 = kTwoPi * o.to_hz, T = o.duration_s;
  // The last zero crossing of sin(phase) at or before T: phase = k pi.
  const double target = std::floor(sweep_phase(T, w0, w1, T) / kPi) * kPi;
  double lo = 0.0, hi = T;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * T; ++i) {
    const double mid = 0.5 * (lo + hi);
    (sweep_phase(mid, w0, w1, T) < target ? lo : hi) = mid;
  }
  const double t_end = hi;
  *end_s = t_end;
  const double fade_in = o.fade_in_s > 0.0 ? o.fade_in_s : 1.0 / o.from_hz;
  const double fade_out = o.fade_out_s > 0.0 ? o.fade_out_s : 2.0 / o.to_hz;
  const Eigen::Index n = static_cast<Eigen::Index>(std::floor(t_end * o.rate_hz + 1e-9)) + 1;
  Eigen::VectorXd x(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / o.rate_hz;
    const double env = taper(t / fade_in) * taper((t_end - t) / fade_out);
    x(k) = amplitude * env * std::sin(sweep_phase(t, w0, w1, T));
  }
  return x;
}

Eigen::VectorXd multistep_samples(const ExcitationOptions& o, double amplitude) {
  const long per_pulse = std::lround(o.pulse_width_s * o.rate_hz);
  std::vector<double> x;
  double sign = 1.0;
  for (const int w : pulse_widths(o.kind)) {
    for (long k = 0; k < w * per_pulse; ++k) x.push_back(sign * amplitude);
    sign = -sign;
  }
  x.push_back(0.0);  // the return to zero is part of the manoeuvre
  return Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
}

Eigen::VectorXd gbn_samples(const ExcitationOptions& o, double amplitude, double p, int index) {
  const Eigen::Index n = std::max<Eigen::Index>(1, std::llround(o.duration_s * o.rate_hz));
  // One engine per signal, seeds far apart: the streams are independent.
  std::mt19937_64 engine(o.seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(index + 1));
  constexpr double kScale = 1.0 / 9007199254740992.0;  // 2^-53
  const auto uniform = [&] { return static_cast<double>(engine() >> 11) * kScale; };
  Eigen::VectorXd x(n);
  double level = uniform() < 0.5 ? amplitude : -amplitude;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (k > 0 && uniform() < p) level = -level;
    x(k) = level;
  }
  return x;
}

double amplitude_of(const ExcitationOptions& o, std::size_t i) {
  return o.amplitude.size() == 1 ? o.amplitude[0] : o.amplitude[i];
}

void check_range(const Excitation& e, const ExcitationOptions& o) {
  for (Eigen::Index c = 0; c < e.signals.cols(); ++c) {
    Eigen::Index k = 0;
    const double hi = e.signals.col(c).maxCoeff(&k);
    if (hi > o.upper) {
      throw InputError(fmt::format(
          "excitation '{}': {} at t = {} s is above the actuator range's upper end {}; lower "
          "the amplitude (a signal is never clipped)",
          e.names[c], short_number(hi), short_number(e.t(k)), short_number(o.upper)));
    }
    const double lo = e.signals.col(c).minCoeff(&k);
    if (lo < o.lower) {
      throw InputError(fmt::format(
          "excitation '{}': {} at t = {} s is below the actuator range's lower end {}; lower "
          "the amplitude (a signal is never clipped)",
          e.names[c], short_number(lo), short_number(e.t(k)), short_number(o.lower)));
    }
  }
}

void summarise(Excitation& e, const ExcitationOptions& o) {
  const double ts = 1.0 / o.rate_hz;
  e.summary.clear();
  for (Eigen::Index c = 0; c < e.signals.cols(); ++c) {
    ExcitationSignalSummary s;
    s.name = e.names[c];
    s.amplitude = amplitude_of(o, static_cast<std::size_t>(c));
    const Eigen::VectorXd x = e.signals.col(c);
    Eigen::Index first = 0, last = x.size() - 1;
    while (first < x.size() && x(first) == 0.0) ++first;
    while (last >= first && x(last) == 0.0) --last;
    if (first <= last) {
      const Eigen::VectorXd active = x.segment(first, last - first + 1);
      s.peak = active.cwiseAbs().maxCoeff();
      s.rms = std::sqrt(active.squaredNorm() / static_cast<double>(active.size()));
      s.crest_factor = crest_factor(active);
      s.active_from_s = e.t(first);
      s.active_to_s = e.t(last);
      const ident_detail::ExcitedBand band = ident_detail::excited_band(x, ts);
      s.excited_from_hz = band.from_hz;
      s.excited_to_hz = band.to_hz;
    }
    e.summary.push_back(s);
  }
}

// Places `active` (samples) at sample `offset` of a zero signal of `rows` rows.
void place(Eigen::MatrixXd& m, Eigen::Index col, Eigen::Index offset, const Eigen::VectorXd& active) {
  m.col(col).segment(offset, active.size()) = active;
}

// The active samples of every signal of a single (not scheduled) excitation.
std::vector<Eigen::VectorXd> active_signals(const std::vector<std::string>& names,
                                            const ExcitationOptions& o, bool interleave,
                                            Excitation& e) {
  std::vector<Eigen::VectorXd> out;
  const double ts = 1.0 / o.rate_hz;
  switch (o.kind) {
    case ExcitationKind::kSweep: {
      e.recommended_min_duration_s = 5.0 / o.from_hz;
      if (o.duration_s < e.recommended_min_duration_s) {
        e.notes.push_back(fmt::format(
            "the sweep lasts {} s, less than the recommended {} s (five periods of the lowest "
            "frequency, {} Hz): the lowest frequencies will be poorly identified",
            short_number(o.duration_s), short_number(e.recommended_min_duration_s),
            short_number(o.from_hz)));
      }
      for (std::size_t i = 0; i < names.size(); ++i)
        out.push_back(sweep_samples(o, amplitude_of(o, i), &e.sweep_end_s));
      break;
    }
    case ExcitationKind::kGbn: {
      e.switching_probability = gbn_switching_probability(o.to_hz, ts);
      e.mean_hold_s = ts / e.switching_probability;
      e.recommended_min_duration_s = 5.0 / o.from_hz;
      if (o.duration_s < e.recommended_min_duration_s) {
        e.notes.push_back(fmt::format(
            "the GBN lasts {} s, less than the recommended {} s (five periods of the lowest "
            "frequency, {} Hz)",
            short_number(o.duration_s), short_number(e.recommended_min_duration_s),
            short_number(o.from_hz)));
      }
      for (std::size_t i = 0; i < names.size(); ++i)
        out.push_back(gbn_samples(o, amplitude_of(o, i), e.switching_probability,
                                  static_cast<int>(i)));
      break;
    }
    case ExcitationKind::kMultisine: {
      std::vector<double> amplitudes;
      for (std::size_t i = 0; i < names.size(); ++i) amplitudes.push_back(amplitude_of(o, i));
      const ident_detail::Multisines m =
          ident_detail::make_multisines(o, interleave ? static_cast<int>(names.size()) : 1,
                                        amplitudes);
      e.period_s = m.period_s;
      for (std::size_t i = 0; i < names.size(); ++i) {
        const std::size_t j = interleave ? i : 0;
        // Not interleaved (a schedule): every signal takes every harmonic.
        Eigen::VectorXd x = m.signals[j] * (interleave ? 1.0 : amplitudes[i] / amplitudes[0]);
        out.push_back(x);
        e.summary.push_back({});
        e.summary.back().harmonics = m.harmonics[j];
      }
      break;
    }
    default:
      for (std::size_t i = 0; i < names.size(); ++i)
        out.push_back(multistep_samples(o, amplitude_of(o, i)));
      break;
  }
  return out;
}

Excitation assemble(const std::vector<std::string>& names, const ExcitationOptions& o,
                    const std::vector<Eigen::VectorXd>& active,
                    const std::vector<Eigen::Index>& offsets, Eigen::Index rows, Excitation e) {
  std::vector<std::vector<int>> harmonics;
  for (const auto& s : e.summary) harmonics.push_back(s.harmonics);
  e.kind = o.kind;
  e.names = names;
  e.t = Eigen::VectorXd::LinSpaced(rows, 0.0, static_cast<double>(rows - 1) / o.rate_hz);
  e.signals = Eigen::MatrixXd::Zero(rows, static_cast<Eigen::Index>(names.size()));
  for (std::size_t i = 0; i < names.size(); ++i)
    place(e.signals, static_cast<Eigen::Index>(i), offsets[i], active[i]);
  check_range(e, o);
  summarise(e, o);
  for (std::size_t i = 0; i < harmonics.size() && i < e.summary.size(); ++i)
    e.summary[i].harmonics = harmonics[i];
  return e;
}

}  // namespace

const char* to_string(ExcitationKind kind) {
  for (const auto& k : kKinds)
    if (k.kind == kind) return k.name;
  return "?";
}

std::vector<std::string> excitation_kind_names() {
  std::vector<std::string> names;
  for (const auto& k : kKinds) names.push_back(k.name);
  return names;
}

ExcitationKind parse_excitation_kind(const std::string& name) {
  for (const auto& k : kKinds)
    if (name == k.name) return k.kind;
  const std::vector<std::string> names = excitation_kind_names();
  throw InputError(fmt::format("excitation kind '{}' unknown{} (one of: {})", name,
                               did_you_mean(name, names), join(names)));
}

void ExcitationOptions::validate(int signals) const {
  if (signals < 1) throw InputError("excitation: give at least one signal name");
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw InputError(fmt::format("rate: {} Hz must be finite and > 0", rate_hz));
  if (amplitude.size() != 1 && static_cast<int>(amplitude.size()) != signals) {
    throw InputError(fmt::format("amplitude: {} values for {} signals; give one, or one per signal",
                                 amplitude.size(), signals));
  }
  for (const double a : amplitude) {
    if (!(a > 0.0) || !std::isfinite(a))
      throw InputError(fmt::format("amplitude: {} must be finite and > 0", a));
  }
  if (!(start_s >= 0.0) || !std::isfinite(start_s))
    throw InputError(fmt::format("start: {} s must be finite and >= 0", start_s));
  if (!(end_s >= 0.0) || !std::isfinite(end_s))
    throw InputError(fmt::format("end: {} s must be finite and >= 0", end_s));
  if (!(lower < upper)) throw InputError("range: the lower end must be below the upper end");
  if (!(lower <= 0.0 && upper >= 0.0))
    throw InputError("range: must contain 0 (the excitation is added to the trim command)");
  const double ts = 1.0 / rate_hz;
  if (is_multistep(kind)) {
    if (!(pulse_width_s > 0.0) || !std::isfinite(pulse_width_s))
      throw InputError(fmt::format("dt: {} s must be finite and > 0", pulse_width_s));
    const double samples = pulse_width_s * rate_hz;
    if (samples < 1.0 - 1e-9 || std::abs(samples - std::round(samples)) > 1e-6) {
      throw InputError(fmt::format("dt: {} s is not a whole number of samples at {} Hz",
                                   short_number(pulse_width_s), short_number(rate_hz)));
    }
    return;
  }
  const double nyquist = 0.5 * rate_hz;
  if (!(from_hz > 0.0) || !std::isfinite(from_hz))
    throw InputError(fmt::format("from-hz: {} must be finite and > 0", from_hz));
  if (!(to_hz > from_hz) || !(to_hz < nyquist)) {
    throw InputError(fmt::format("to-hz: {} Hz must lie above from-hz ({} Hz) and below Nyquist "
                                 "({} Hz at {} Hz)",
                                 short_number(to_hz), short_number(from_hz),
                                 short_number(nyquist), short_number(rate_hz)));
  }
  if (!(duration_s > 0.0) || !std::isfinite(duration_s))
    throw InputError(fmt::format("duration: {} s must be finite and > 0", duration_s));
  if (duration_s < 2.0 * ts) throw InputError("duration: shorter than two samples");
  if (kind == ExcitationKind::kSweep) {
    if (duration_s < 1.0 / from_hz) {
      throw InputError(fmt::format(
          "duration: a {} s sweep cannot hold one period of from-hz ({} Hz = {} s); recommended "
          "at least {} s",
          short_number(duration_s), short_number(from_hz), short_number(1.0 / from_hz),
          short_number(5.0 / from_hz)));
    }
    const double fin = fade_in_s > 0.0 ? fade_in_s : 1.0 / from_hz;
    const double fout = fade_out_s > 0.0 ? fade_out_s : 2.0 / to_hz;
    if (!(fade_in_s >= 0.0) || !(fade_out_s >= 0.0) || fin + fout >= duration_s) {
      throw InputError(fmt::format("fade: fade-in {} s and fade-out {} s must be >= 0 and leave "
                                   "part of the {} s sweep at full amplitude",
                                   short_number(fin), short_number(fout),
                                   short_number(duration_s)));
    }
  }
  if (kind == ExcitationKind::kMultisine) {
    if (periods < 1) throw InputError(fmt::format("periods: {} must be >= 1", periods));
    if (crest_iterations < 0)
      throw InputError(fmt::format("crest iterations: {} must be >= 0", crest_iterations));
  }
}

Excitation make_excitation(const std::vector<std::string>& names, const ExcitationOptions& o) {
  o.validate(static_cast<int>(names.size()));
  Excitation e;
  const std::vector<Eigen::VectorXd> active = active_signals(names, o, true, e);
  const Eigen::Index start = std::llround(o.start_s * o.rate_hz);
  Eigen::Index longest = 0;
  for (const auto& a : active) longest = std::max(longest, a.size());
  const Eigen::Index rows = start + longest + std::llround(o.end_s * o.rate_hz);
  return assemble(names, o, active, std::vector<Eigen::Index>(names.size(), start), rows,
                  std::move(e));
}

Excitation make_excitation_schedule(const std::vector<std::string>& names,
                                    const ExcitationOptions& o, double gap_s) {
  o.validate(static_cast<int>(names.size()));
  if (!(gap_s >= 0.0) || !std::isfinite(gap_s))
    throw InputError(fmt::format("gap: {} s must be finite and >= 0", gap_s));
  Excitation e;
  // Each axis alone in its slot, so no interleaving of multisine harmonics.
  const std::vector<Eigen::VectorXd> active = active_signals(names, o, false, e);
  const Eigen::Index gap = std::llround(gap_s * o.rate_hz);
  std::vector<Eigen::Index> offsets;
  Eigen::Index at = std::llround(o.start_s * o.rate_hz);
  for (std::size_t i = 0; i < active.size(); ++i) {
    if (i > 0) at += gap;
    offsets.push_back(at);
    at += active[i].size();
  }
  const Eigen::Index rows = at + std::llround(o.end_s * o.rate_hz);
  return assemble(names, o, active, offsets, rows, std::move(e));
}

double crest_factor(const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (x.size() == 0) return 0.0;
  const double rms = std::sqrt(x.squaredNorm() / static_cast<double>(x.size()));
  return rms > 0.0 ? x.cwiseAbs().maxCoeff() / rms : 0.0;
}

double gbn_spectrum(double amplitude, double p, double ts, double w) {
  const double q = 1.0 - 2.0 * p;
  return amplitude * amplitude * ts * (1.0 - q * q) / (1.0 - 2.0 * q * std::cos(w * ts) + q * q);
}

double gbn_switching_probability(double to_hz, double ts) {
  // Half power at w_c: (1 - q)^2 2 = 1 - 2 q c + q^2, c = cos(w_c T), so
  // q^2 - (4 - 2 c) q + 1 = 0; the root in (0, 1).
  const double c = std::cos(kTwoPi * to_hz * ts);
  const double b = 2.0 - c;
  if (b * b - 1.0 <= 0.0) return 0.5;
  const double q = b - std::sqrt(b * b - 1.0);
  return std::clamp(0.5 * (1.0 - q), 1e-6, 0.5);
}

}  // namespace aerotune
