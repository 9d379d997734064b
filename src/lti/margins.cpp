#include "aerotune/core/constants.hpp"
#include "aerotune/lti/margins.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double nyquist_rad_s(double ts) { return kPi / ts; }

void validate(const std::vector<double>& grid, double ts, const char* context) {
  if (!std::isfinite(ts) || ts < 0.0) {
    throw InputError(
        fmt::format("{}: sample time {} s must be finite and >= 0 (0 = continuous)", context, ts));
  }
  if (grid.size() < 2) {
    throw InputError(fmt::format("{}: the frequency grid needs at least 2 points, got {}", context,
                                 grid.size()));
  }
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (!std::isfinite(grid[i]) || grid[i] < 0.0) {
      throw InputError(fmt::format(
          "{}: frequency grid point {} is {} rad/s; frequencies must be finite and >= 0", context,
          i, grid[i]));
    }
    if (i > 0 && !(grid[i] > grid[i - 1])) {
      throw InputError(
          fmt::format("{}: the frequency grid must be strictly ascending (point {} = {} rad/s "
                      "follows {} rad/s)",
                      context, i, grid[i], grid[i - 1]));
    }
  }
  // A discrete response repeats beyond Nyquist, so frequencies there alias.
  if (ts > 0.0 && grid.back() > nyquist_rad_s(ts) * (1.0 + 1e-12)) {
    throw InputError(fmt::format(
        "{}: the frequency grid ends at {} rad/s, above the Nyquist frequency pi/Ts = {} rad/s "
        "of the discrete loop (Ts = {} s)",
        context, grid.back(), nyquist_rad_s(ts), ts));
  }
}

// Counts evaluations and turns NaN into an error naming the frequency.
class CountingLoop {
 public:
  explicit CountingLoop(const LoopTransfer& loop) : loop_(loop) {}
  std::complex<double> operator()(double w) {
    ++evaluations_;
    const std::complex<double> value = loop_(w);
    if (std::isnan(value.real()) || std::isnan(value.imag())) {
      throw NumericalError(fmt::format("loop margins: L is NaN at w = {} rad/s", w));
    }
    return value;
  }
  // For band-edge probes, where a pole (integrator at w = 0) may give
  // inf or NaN legitimately: no error, the caller checks finiteness.
  std::complex<double> probe(double w) {
    ++evaluations_;
    return loop_(w);
  }
  int evaluations() const { return evaluations_; }

 private:
  const LoopTransfer& loop_;
  int evaluations_ = 0;
};

// The grid plus, for discrete loops, Nyquist itself when the grid stops short.
std::vector<double> search_grid(const std::vector<double>& grid, double ts) {
  std::vector<double> extended = grid;
  if (ts > 0.0 && grid.back() < nyquist_rad_s(ts)) extended.push_back(nyquist_rad_s(ts));
  return extended;
}

// |S|, |T| and |S - 1/2| from L, exact at the limits: L = inf gives S = 0,
// 1 + L = 0 gives an infinite peak.
double sensitivity_magnitude(std::complex<double> l) {
  if (!std::isfinite(l.real()) || !std::isfinite(l.imag())) return 0.0;
  const double d = std::abs(1.0 + l);
  return d == 0.0 ? kInf : 1.0 / d;
}
double complementary_magnitude(std::complex<double> l) {
  if (!std::isfinite(l.real()) || !std::isfinite(l.imag())) return 1.0;
  const double d = std::abs(1.0 + l);
  return d == 0.0 ? kInf : std::abs(l) / d;
}
double disk_magnitude(std::complex<double> l) {  // |S - 1/2| = |1 - L| / (2 |1 + L|)
  if (!std::isfinite(l.real()) || !std::isfinite(l.imag())) return 0.5;
  const double d = std::abs(1.0 + l);
  return d == 0.0 ? kInf : std::abs(1.0 - l) / (2.0 * d);
}

// log|L|, bounded so the root finder's interpolation stays finite where L
// is 0 or infinite.
double log_magnitude(std::complex<double> l) {
  return std::clamp(std::log(std::abs(l)), -1e3, 1e3);
}
// angle(-L) in (-pi, pi]: zero where angle L = -180 deg (mod 360).
double phase_from_critical(std::complex<double> l) { return std::arg(-l); }

// Brent's root finder (inverse quadratic interpolation, secant and
// bisection) on [a, b] with f(a), f(b) of opposite signs; absolute
// tolerance xtol in x.
template <typename F>
double brent_root(const F& f, double a, double b, double fa, double fb, double xtol,
                  int max_evaluations) {
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  double c = b, fc = fb, d = b - a, e = d;
  for (int evaluation = 0; evaluation < max_evaluations; ++evaluation) {
    if ((fb > 0.0 && fc > 0.0) || (fb < 0.0 && fc < 0.0)) {
      c = a;
      fc = fa;
      d = b - a;
      e = d;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol1 = 2.0 * kEps * std::abs(b) + 0.5 * xtol;
    const double xm = 0.5 * (c - b);
    if (std::abs(xm) <= tol1 || fb == 0.0) return b;
    if (std::abs(e) >= tol1 && std::abs(fa) > std::abs(fb)) {
      const double s = fb / fa;
      double p, q;
      if (a == c) {
        p = 2.0 * xm * s;
        q = 1.0 - s;
      } else {
        const double qa = fa / fc;
        const double r = fb / fc;
        p = s * (2.0 * xm * qa * (qa - r) - (b - a) * (r - 1.0));
        q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q;
      p = std::abs(p);
      if (2.0 * p < std::min(3.0 * xm * q - std::abs(tol1 * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = xm;
        e = d;
      }
    } else {
      d = xm;
      e = d;
    }
    a = b;
    fa = fb;
    b += (std::abs(d) > tol1) ? d : std::copysign(tol1, xm);
    fb = f(b);
  }
  return b;
}

template <typename Crossover>
void sort_and_merge(std::vector<Crossover>& crossovers) {
  std::sort(crossovers.begin(), crossovers.end(), [](const Crossover& x, const Crossover& y) {
    return x.frequency_rad_s < y.frequency_rad_s;
  });
  std::vector<Crossover> merged;
  for (const Crossover& c : crossovers) {
    if (!merged.empty() && std::abs(c.frequency_rad_s - merged.back().frequency_rad_s) <=
                               1e-9 * std::max(c.frequency_rad_s, 1e-300)) {
      continue;  // the same crossover found from a grid point and a band edge
    }
    merged.push_back(c);
  }
  crossovers.swap(merged);
}

void validate_options(const LoopMarginOptions& options) {
  if (!(options.crossover_rel_tol > 0.0) || options.max_crossover_evaluations < 1 ||
      !(options.band_edge_imag_tol >= 0.0)) {
    throw InputError(
        "loop margins: crossover_rel_tol must be > 0, max_crossover_evaluations >= 1 and "
        "band_edge_imag_tol >= 0");
  }
}

// Classical margins from L on the search grid `w` (the user grid is its
// first `grid_size` points; a Nyquist point may follow).
ClassicalMargins classical_from_values(CountingLoop& loop, const std::vector<double>& w,
                                       const std::vector<std::complex<double>>& l,
                                       std::size_t grid_size, double ts,
                                       const LoopMarginOptions& options) {
  ClassicalMargins result;
  const std::size_t n = w.size();

  // Gain crossovers: sign changes of log|L| on every cell, Nyquist cell included.
  std::vector<double> h(n);
  for (std::size_t i = 0; i < n; ++i) h[i] = log_magnitude(l[i]);
  auto add_gain_crossover = [&result](double frequency, std::complex<double> value) {
    GainCrossover c;
    c.frequency_rad_s = frequency;
    c.loop = value;
    c.phase_margin_deg = phase_from_critical(value) * kRadToDeg;
    result.gain_crossovers.push_back(c);
  };
  auto log_magnitude_at = [&loop](double x) { return log_magnitude(loop(x)); };
  for (std::size_t i = 0; i < n; ++i) {
    if (h[i] == 0.0) add_gain_crossover(w[i], l[i]);
    if (i + 1 < n && h[i] * h[i + 1] < 0.0) {
      const double root =
          brent_root(log_magnitude_at, w[i], w[i + 1], h[i], h[i + 1],
                     options.crossover_rel_tol * w[i + 1], options.max_crossover_evaluations);
      add_gain_crossover(root, loop(root));
    }
  }

  // Phase crossovers: sign changes of angle(-L) through 0 on the user grid.
  // A sign change with a jump near 2 pi is angle(-L) wrapping at +-pi (L
  // crossing the positive real axis), not a crossover.
  auto add_phase_crossover = [&result](double frequency, std::complex<double> value) {
    PhaseCrossover c;
    c.frequency_rad_s = frequency;
    c.loop = value;
    c.gain_margin_db = -20.0 * std::log10(std::abs(value));
    result.phase_crossovers.push_back(c);
  };
  std::vector<double> g(grid_size);
  for (std::size_t i = 0; i < grid_size; ++i) g[i] = phase_from_critical(l[i]);
  auto phase_at = [&loop](double x) { return phase_from_critical(loop(x)); };
  for (std::size_t i = 0; i < grid_size; ++i) {
    if (g[i] == 0.0 && std::abs(l[i]) > 0.0 && l[i].real() < 0.0) add_phase_crossover(w[i], l[i]);
    if (i + 1 < grid_size && g[i] * g[i + 1] < 0.0 && std::abs(g[i] - g[i + 1]) < kPi) {
      const double root =
          brent_root(phase_at, w[i], w[i + 1], g[i], g[i + 1], options.crossover_rel_tol * w[i + 1],
                     options.max_crossover_evaluations);
      const std::complex<double> value = loop(root);
      // Converging onto a jump (L through 0 or infinity) is no crossover.
      if (std::abs(phase_from_critical(value)) <= 1e-6) add_phase_crossover(root, value);
    }
  }
  if (options.check_band_edges) {
    auto real_negative = [&options](std::complex<double> value) {
      return std::isfinite(value.real()) && std::isfinite(value.imag()) && value.real() < 0.0 &&
             std::abs(value.imag()) <= options.band_edge_imag_tol * std::abs(value);
    };
    const std::complex<double> at_zero = (w.front() == 0.0) ? l.front() : loop.probe(0.0);
    if (real_negative(at_zero)) add_phase_crossover(0.0, at_zero);
    if (ts > 0.0 && real_negative(l.back()) &&
        std::abs(w.back() - nyquist_rad_s(ts)) <= 1e-12 * nyquist_rad_s(ts)) {
      add_phase_crossover(w.back(), l.back());
    }
  }

  sort_and_merge(result.gain_crossovers);
  sort_and_merge(result.phase_crossovers);

  for (const PhaseCrossover& c : result.phase_crossovers) {
    if (c.gain_margin_db >= 0.0) {
      if (c.gain_margin_db < result.gain_margin_up_db || std::isnan(result.gain_margin_up_rad_s)) {
        result.gain_margin_up_db = c.gain_margin_db;
        result.gain_margin_up_rad_s = c.frequency_rad_s;
      }
    } else if (c.gain_margin_db > result.gain_margin_down_db) {
      result.gain_margin_down_db = c.gain_margin_db;
      result.gain_margin_down_rad_s = c.frequency_rad_s;
    }
  }
  const bool has_up = !std::isnan(result.gain_margin_up_rad_s);
  const bool has_down = !std::isnan(result.gain_margin_down_rad_s);
  if (has_up && (!has_down || result.gain_margin_up_db <= -result.gain_margin_down_db)) {
    result.gain_margin_db = result.gain_margin_up_db;
    result.gain_margin_rad_s = result.gain_margin_up_rad_s;
  } else if (has_down) {
    result.gain_margin_db = result.gain_margin_down_db;
    result.gain_margin_rad_s = result.gain_margin_down_rad_s;
  }

  for (const GainCrossover& c : result.gain_crossovers) {
    if (std::isnan(result.phase_margin_rad_s) ||
        std::abs(c.phase_margin_deg) < std::abs(result.phase_margin_deg)) {
      result.phase_margin_deg = c.phase_margin_deg;
      result.phase_margin_rad_s = c.frequency_rad_s;
    }
  }
  return result;
}

DiskMargin disk_from_values(CountingLoop& loop, const std::vector<double>& w,
                            const std::vector<std::complex<double>>& l,
                            const PeakSearchOptions& options) {
  std::vector<double> values(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) values[i] = disk_magnitude(l[i]);
  const FrequencyPeak peak = largest_peak(
      find_peaks([&loop](double x) { return disk_magnitude(loop(x)); }, w, values, options));
  DiskMargin disk;
  disk.peak_s_minus_half = peak.value;
  disk.frequency_rad_s = peak.frequency_rad_s;
  disk.alpha = 1.0 / peak.value;  // inf peak (1 + L = 0) gives 0
  disk.gain_margin_db = disk_gain_margin_db(disk.alpha);
  disk.phase_margin_deg = disk_phase_margin_deg(disk.alpha);
  return disk;
}

std::vector<std::complex<double>> evaluate_on(CountingLoop& loop, const std::vector<double>& w) {
  std::vector<std::complex<double>> l(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) l[i] = loop(w[i]);
  return l;
}

}  // namespace

ClassicalMargins compute_classical_margins(const LoopTransfer& loop,
                                           const std::vector<double>& grid_rad_s,
                                           double sample_time_s, const LoopMarginOptions& options) {
  validate(grid_rad_s, sample_time_s, "classical margins");
  validate_options(options);
  CountingLoop counting(loop);
  const std::vector<double> w = search_grid(grid_rad_s, sample_time_s);
  const std::vector<std::complex<double>> l = evaluate_on(counting, w);
  ClassicalMargins result =
      classical_from_values(counting, w, l, grid_rad_s.size(), sample_time_s, options);
  result.loop_evaluations = counting.evaluations();
  return result;
}

DiskMargin compute_disk_margin(const LoopTransfer& loop, const std::vector<double>& grid_rad_s,
                               double sample_time_s, const PeakSearchOptions& options) {
  validate(grid_rad_s, sample_time_s, "disk margin");
  CountingLoop counting(loop);
  const std::vector<double> w = search_grid(grid_rad_s, sample_time_s);
  return disk_from_values(counting, w, evaluate_on(counting, w), options);
}

LoopMargins compute_loop_margins(const LoopTransfer& loop, const std::vector<double>& grid_rad_s,
                                 double sample_time_s, const LoopMarginOptions& options) {
  validate(grid_rad_s, sample_time_s, "loop margins");
  validate_options(options);
  CountingLoop counting(loop);
  const std::vector<double> w = search_grid(grid_rad_s, sample_time_s);
  const std::vector<std::complex<double>> l = evaluate_on(counting, w);

  LoopMargins result;
  result.classical =
      classical_from_values(counting, w, l, grid_rad_s.size(), sample_time_s, options);
  result.classical.loop_evaluations = counting.evaluations();
  result.disk = disk_from_values(counting, w, l, options.peak_search);

  std::vector<double> s(w.size()), t(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    s[i] = sensitivity_magnitude(l[i]);
    t[i] = complementary_magnitude(l[i]);
  }
  const FrequencyPeak s_peak =
      largest_peak(find_peaks([&counting](double x) { return sensitivity_magnitude(counting(x)); },
                              w, s, options.peak_search));
  const FrequencyPeak t_peak = largest_peak(
      find_peaks([&counting](double x) { return complementary_magnitude(counting(x)); }, w, t,
                 options.peak_search));
  result.peak_sensitivity = s_peak.value;
  result.peak_sensitivity_db = 20.0 * std::log10(s_peak.value);
  result.peak_sensitivity_rad_s = s_peak.frequency_rad_s;
  result.peak_complementary = t_peak.value;
  result.peak_complementary_db = 20.0 * std::log10(t_peak.value);
  result.peak_complementary_rad_s = t_peak.frequency_rad_s;
  result.loop_evaluations = counting.evaluations();
  return result;
}

double required_disk_alpha(double gain_margin_db, double phase_margin_deg) {
  if (!std::isfinite(gain_margin_db) || gain_margin_db < 0.0) {
    throw InputError(fmt::format("required disk margin: gain margin {} dB must be finite and >= 0",
                                 gain_margin_db));
  }
  if (!std::isfinite(phase_margin_deg) || phase_margin_deg < 0.0 || phase_margin_deg >= 180.0) {
    throw InputError(fmt::format("required disk margin: phase margin {} deg must be in [0, 180)",
                                 phase_margin_deg));
  }
  const double g = std::pow(10.0, gain_margin_db / 20.0);
  const double from_gain = 2.0 * (g - 1.0) / (g + 1.0);
  const double from_phase = 2.0 * std::tan(0.5 * phase_margin_deg / kRadToDeg);
  return std::max(from_gain, from_phase);
}

double disk_gain_margin_db(double alpha) {
  if (std::isnan(alpha)) return kNaN;
  if (alpha >= 2.0) return kInf;
  return 20.0 * std::log10((1.0 + 0.5 * alpha) / (1.0 - 0.5 * alpha));
}

double disk_phase_margin_deg(double alpha) { return 2.0 * std::atan(0.5 * alpha) * kRadToDeg; }

}  // namespace aerotune
