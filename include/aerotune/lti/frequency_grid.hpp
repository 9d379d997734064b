// The frequency grid every frequency-domain computation of a discrete loop
// is measured on: the goals, their peak search, and analyze's margins use
// this one builder, so that they see the same frequencies to the bit.
#pragma once

#include <string>
#include <vector>

namespace aerotune {

struct FrequencyGridOptions {
  // Lowest grid frequency (Hz), > 0.
  double from_hz = 0.01;
  // Highest grid frequency (Hz), in (from_hz, Nyquist = 0.5/Ts). 0 means
  // "just below Nyquist": nyquist_fraction * 0.5 / Ts.
  double to_hz = 0.0;
  // Where the default grid ends, as a fraction of Nyquist, in (0, 1).
  double nyquist_fraction = 0.999;
  // Number of log-spaced points from from_hz to the end (both included), >= 2.
  int points = 400;
};

// The grid (rad/s) for sample time `sample_time` (s): log-spaced in rad/s
// from 2 pi from_hz to 2 pi to_hz, both ends exact. Throws InputError
// "<context>: grid.<field> ..." for invalid options.
std::vector<double> frequency_grid_rad_s(const FrequencyGridOptions& options, double sample_time,
                                         const std::string& context = "frequency grid");

}  // namespace aerotune
