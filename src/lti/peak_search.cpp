#include "aerotune/lti/peak_search.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

void validate_grid(const std::vector<double>& grid) {
  if (grid.empty()) throw InputError("find_peaks: the frequency grid is empty");
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (!std::isfinite(grid[i]) || grid[i] < 0.0) {
      throw InputError(fmt::format(
          "find_peaks: frequency grid point {} is {} rad/s; frequencies must be finite and >= 0", i,
          grid[i]));
    }
    if (i > 0 && !(grid[i] > grid[i - 1])) {
      throw InputError(fmt::format(
          "find_peaks: the frequency grid must be strictly ascending (point {} = {} rad/s follows "
          "{} rad/s)",
          i, grid[i], grid[i - 1]));
    }
  }
}

constexpr double kGolden = 0.3819660112501051;  // (3 - sqrt(5)) / 2

// Brent's minimisation (parabolic interpolation safeguarded by golden
// section) of f on [a, b], starting from the interior or end point x with
// known value fx. Absolute tolerance `xtol` in x. Returns the best point.
struct Minimum {
  double x;
  double fx;
  int evaluations;
};

template <typename F>
Minimum brent_minimize(const F& f, double a, double b, double x, double fx, double xtol,
                       int max_evaluations) {
  double w = x, v = x, fw = fx, fv = fx;
  double d = 0.0, e = 0.0;
  int evaluations = 0;
  while (evaluations < max_evaluations) {
    const double xm = 0.5 * (a + b);
    const double tol1 = xtol;
    const double tol2 = 2.0 * tol1;
    if (std::abs(x - xm) <= tol2 - 0.5 * (b - a)) break;
    bool golden = true;
    if (std::abs(e) > tol1) {
      // Parabola through (v, fv), (w, fw), (x, fx).
      const double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      const double e_previous = e;
      e = d;
      if (!(std::abs(p) >= std::abs(0.5 * q * e_previous) || p <= q * (a - x) ||
            p >= q * (b - x))) {
        d = p / q;
        const double u = x + d;
        if (u - a < tol2 || b - u < tol2) d = std::copysign(tol1, xm - x);
        golden = false;
      }
    }
    if (golden) {
      e = (x >= xm) ? a - x : b - x;
      d = kGolden * e;
    }
    const double u = (std::abs(d) >= tol1) ? x + d : x + std::copysign(tol1, d);
    const double fu = f(u);
    ++evaluations;
    if (fu <= fx) {
      if (u >= x) {
        a = x;
      } else {
        b = x;
      }
      v = w;
      fv = fw;
      w = x;
      fw = fx;
      x = u;
      fx = fu;
    } else {
      if (u < x) {
        a = u;
      } else {
        b = u;
      }
      if (fu <= fw || w == x) {
        v = w;
        fv = fw;
        w = u;
        fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u;
        fv = fu;
      }
    }
  }
  return {x, fx, evaluations};
}

// Successive parabolic interpolation for the maximum of f bracketed by
// x1 < x2 < x3 with f2 >= f1, f2 >= f3 (three grid points: no evaluation
// to start). Each step evaluates the vertex of the parabola through the
// bracket and keeps the best point with a lower one on each side; it stops
// once a step moves the best point by less than `xtol`, as the error after a
// step of size d is o(d) (superlinear convergence on a smooth peak). A
// vertex outside the bracket, at a bracket point or from a parabola that is
// not concave falls back to a golden-section step into the larger side.
// About 4-6 evaluations to 1e-7 from a 2 % grid, where Brent's method
// (which must also shrink the bracket) needs 8-12; max_evaluations bounds
// the rest.
Minimum parabolic_maximize(const std::function<double(double)>& f, double x1, double f1,
                           double x2, double f2, double x3, double f3, double xtol,
                           int max_evaluations) {
  int evaluations = 0;
  while (evaluations < max_evaluations && x3 - x1 > 2.0 * xtol) {
    const double d21 = x2 - x1, d23 = x2 - x3;
    const double p = d21 * d21 * (f2 - f3) - d23 * d23 * (f2 - f1);
    const double q = d21 * (f2 - f3) - d23 * (f2 - f1);
    // Vertex x2 - p / (2 q); the parabola is concave (a maximum) when q > 0
    // for a bracket with f2 above both ends.
    double u = q > 0.0 ? x2 - 0.5 * p / q : std::numeric_limits<double>::quiet_NaN();
    if (!(u > x1 + 0.5 * xtol && u < x3 - 0.5 * xtol)) {
      u = (x3 - x2 > x2 - x1) ? x2 + kGolden * (x3 - x2) : x2 - kGolden * (x2 - x1);
    } else if (std::abs(u - x2) < 0.5 * xtol) {
      // Converged to the best point itself: probe just beside it, on the
      // side the parabola leans to, to confirm.
      u = x2 + (u >= x2 ? 0.5 * xtol : -0.5 * xtol);
    }
    const double fu = f(u);
    ++evaluations;
    const double step = std::abs(u - x2);
    if (fu >= f2) {
      if (u > x2) {
        x1 = x2;
        f1 = f2;
      } else {
        x3 = x2;
        f3 = f2;
      }
      x2 = u;
      f2 = fu;
    } else if (u > x2) {
      x3 = u;
      f3 = fu;
    } else {
      x1 = u;
      f1 = fu;
    }
    if (step <= xtol) break;
  }
  return {x2, f2, evaluations};
}

FrequencyPeak refine_peak(const FrequencyValueFunction& value, const std::vector<double>& grid,
                          const std::vector<double>& values, int i,
                          const PeakSearchOptions& options) {
  FrequencyPeak peak;
  peak.frequency_rad_s = grid[i];
  peak.value = values[i];
  peak.grid_index = i;
  const int n = static_cast<int>(grid.size());
  if (n < 2 || std::isinf(values[i])) return peak;
  const double lo = grid[std::max(i - 1, 0)];
  const double hi = grid[std::min(i + 1, n - 1)];
  // Minimise -value; NaN during refinement counts as "not better".
  auto negated = [&value](double w) {
    const double v = value(w);
    return std::isnan(v) ? std::numeric_limits<double>::infinity() : -v;
  };
  Minimum best{};
  if (lo > 0.0 && i > 0 && i + 1 < n && values[i - 1] <= values[i] && values[i + 1] <= values[i] &&
      std::isfinite(values[i - 1]) && std::isfinite(values[i + 1])) {
    // An interior grid peak: its neighbours bracket it already.
    const std::function<double(double)> in_log = [&value](double x) {
      const double v = value(std::exp(x));
      return std::isnan(v) ? -std::numeric_limits<double>::infinity() : v;
    };
    best = parabolic_maximize(in_log, std::log(lo), values[i - 1], std::log(grid[i]), values[i],
                              std::log(hi), values[i + 1], options.frequency_rel_tol,
                              options.max_evaluations_per_peak);
    best.x = std::exp(best.x);
    best.fx = -best.fx;  // as Brent's minimum of -value below
  } else if (lo > 0.0) {
    // Log-frequency: the grids are log-spaced and resonances are symmetric in log w.
    auto in_log = [&negated](double x) { return negated(std::exp(x)); };
    best = brent_minimize(in_log, std::log(lo), std::log(hi), std::log(grid[i]), -values[i],
                          options.frequency_rel_tol, options.max_evaluations_per_peak);
    best.x = std::exp(best.x);
  } else {
    best = brent_minimize(negated, lo, hi, grid[i], -values[i], options.frequency_rel_tol * hi,
                          options.max_evaluations_per_peak);
  }
  peak.evaluations = best.evaluations;
  if (-best.fx > peak.value) {
    peak.value = -best.fx;
    peak.frequency_rad_s = best.x;
  }
  return peak;
}

}  // namespace

std::vector<FrequencyPeak> find_peaks(const FrequencyValueFunction& value,
                                      const std::vector<double>& grid_rad_s,
                                      const std::vector<double>& grid_values,
                                      const PeakSearchOptions& options) {
  validate_grid(grid_rad_s);
  if (grid_values.size() != grid_rad_s.size()) {
    throw InputError(fmt::format("find_peaks: {} grid values for {} grid frequencies",
                                 grid_values.size(), grid_rad_s.size()));
  }
  if (!(options.frequency_rel_tol > 0.0) || options.max_evaluations_per_peak < 1) {
    throw InputError("find_peaks: frequency_rel_tol must be > 0 and max_evaluations_per_peak >= 1");
  }
  const int n = static_cast<int>(grid_rad_s.size());
  for (int i = 0; i < n; ++i) {
    if (std::isnan(grid_values[i])) {
      throw NumericalError(
          fmt::format("find_peaks: the function is NaN at w = {} rad/s", grid_rad_s[i]));
    }
  }
  std::vector<FrequencyPeak> peaks;
  for (int i = 0; i < n; ++i) {
    const bool above_left = (i == 0) || grid_values[i] > grid_values[i - 1];
    const bool not_below_right = (i == n - 1) || grid_values[i] >= grid_values[i + 1];
    if (above_left && not_below_right) {
      peaks.push_back(refine_peak(value, grid_rad_s, grid_values, i, options));
    }
  }
  return peaks;
}

std::vector<FrequencyPeak> find_peaks(const FrequencyValueFunction& value,
                                      const std::vector<double>& grid_rad_s,
                                      const PeakSearchOptions& options) {
  validate_grid(grid_rad_s);
  std::vector<double> values(grid_rad_s.size());
  for (std::size_t i = 0; i < grid_rad_s.size(); ++i) values[i] = value(grid_rad_s[i]);
  return find_peaks(value, grid_rad_s, values, options);
}

FrequencyPeak largest_peak(const std::vector<FrequencyPeak>& peaks) {
  FrequencyPeak best;
  for (const FrequencyPeak& peak : peaks) {
    if (best.grid_index < 0 || peak.value > best.value) best = peak;
  }
  return best;
}

FrequencyPeak find_max_magnitude(const FrequencyResponseFunction& response,
                                 const std::vector<double>& grid_rad_s,
                                 const PeakSearchOptions& options) {
  auto magnitude = [&response](double w) { return std::abs(response(w)); };
  return largest_peak(find_peaks(magnitude, grid_rad_s, options));
}

}  // namespace aerotune
