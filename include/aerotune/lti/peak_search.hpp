// Maxima of a function of frequency: every local peak on a grid, refined.
//
// Frequency-domain goals and margins are maxima over frequency (max |S|,
// max |S - 1/2|, max |H|/B, ...). A grid alone rounds a sharp resonance
// down; refining each local grid peak on the exact function makes a
// reported maximum as good as the function evaluation, not the grid.
#pragma once

#include <complex>
#include <functional>
#include <limits>
#include <vector>

namespace aerotune {

// A real value of frequency w (rad/s), e.g. |S(jw)| or |S(jw)| / B(w).
using FrequencyValueFunction = std::function<double(double w_rad_s)>;
// A complex response of frequency w (rad/s), e.g. L(jw) or L(e^{jw Ts}).
using FrequencyResponseFunction = std::function<std::complex<double>(double w_rad_s)>;

struct PeakSearchOptions {
  // Refinement of a peak stops when it has located the peak to within
  // frequency_rel_tol * w (dimensionless, relative in frequency). The value
  // error is second order in it: 1e-7 puts even a zeta = 0.001 resonance's
  // peak within 1e-8 relative (0.01 dB is 1.2e-3 relative); a gradient's
  // error is first order, ~frequency_rel_tol / zeta relative. Much below
  // 1e-7 the search is down to rounding: near the peak f changes by
  // ~f (dw/w)^2 / zeta^2, which the parabola resolves only while dw/w is
  // above about sqrt(machine epsilon) = 1.5e-8.
  double frequency_rel_tol = 1e-7;
  // Most function evaluations spent refining one peak (about 4-6 for an
  // interior peak at the default tolerance, 10-40 for Brent's method at a
  // grid end).
  int max_evaluations_per_peak = 100;
};

struct FrequencyPeak {
  double frequency_rad_s = std::numeric_limits<double>::quiet_NaN();  // argmax, rad/s
  double value = std::numeric_limits<double>::quiet_NaN();            // f at frequency_rad_s
  int grid_index = -1;  // the grid point whose local peak this is
  int evaluations = 0;  // function evaluations spent refining this peak
};

// Every local maximum of `value` on the ascending grid (rad/s), refined on
// the exact function. A grid point is a local peak when it exceeds its left
// neighbour and is not below its right one (the grid ends count, with their
// single neighbour). Each peak is refined on [w_{i-1}, w_{i+1}]
// (log-frequency when w > 0): an interior one by successive parabolic
// interpolation starting from its two neighbours' values (golden-section
// safeguarded; 4-6 evaluations), an end one by Brent's parabolic /
// golden-section search; the result is never below the grid value. Peaks
// are sorted by frequency.
// A grid value of +inf is a peak at that point, reported without refinement.
// Throws InputError for a grid that is empty, not finite, negative or not
// strictly ascending, NumericalError if `value` is NaN on the grid.
// Assumes each grid cell holds at most one local peak (the grid is fine
// enough to separate peaks); a finer grid finds closer pairs.
std::vector<FrequencyPeak> find_peaks(const FrequencyValueFunction& value,
                                      const std::vector<double>& grid_rad_s,
                                      const PeakSearchOptions& options = {});

// The same with the grid values already computed by the caller
// (grid_values[i] == value(grid_rad_s[i])), e.g. by a fast batched path.
std::vector<FrequencyPeak> find_peaks(const FrequencyValueFunction& value,
                                      const std::vector<double>& grid_rad_s,
                                      const std::vector<double>& grid_values,
                                      const PeakSearchOptions& options = {});

// The largest of `peaks` (the lowest frequency on a tie); a default
// FrequencyPeak (NaN fields) when `peaks` is empty.
FrequencyPeak largest_peak(const std::vector<FrequencyPeak>& peaks);

// max_w |response(w)| over the grid, refined: largest_peak(find_peaks(|response|)).
FrequencyPeak find_max_magnitude(const FrequencyResponseFunction& response,
                                 const std::vector<double>& grid_rad_s,
                                 const PeakSearchOptions& options = {});

}  // namespace aerotune
