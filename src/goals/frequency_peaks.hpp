// The peaks of a bounded transfer entry, shared by the frequency-domain
// goals (disk margin, sensitivity, gain):
//   f(w) = |h(w) - offset| / B(w),   h = one model's response of a
//   GoalContext frequency channel (less a second channel's, for a tracking
//   error against a reference model),
// with B a BoundProfile (dB) or a constant, over the grid or a band of it
// (a loop-gain bound applies only on its side of 0 dB). Its K largest local maxima over
// the context grid, each refined on the exact response within its bound
// segment, are the goal's smooth pieces: a local maximum moves smoothly with
// the parameters, and by the envelope theorem its gradient is the partial
// derivative of f at the peak frequency:
//   df/dp = Re(conj(h - offset) dh/dp) / (|h - offset| B(w)).
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "aerotune/goals/bound_profile.hpp"
#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "aerotune/core/constants.hpp"
#include "goals/pieces.hpp"

namespace aerotune::goals_detail {

struct ChannelMeasure {
  int channel = 0;  // GoalContext frequency channel
  std::complex<double> offset = 0.0;
  const BoundProfile* profile = nullptr;  // the bound B; nullptr: constant 1 / scale
  double scale = 1.0;                     // f = scale |h - offset| when profile == nullptr
  int subtract_channel = -1;              // >= 0: h is channel's response less this one's
  double min_rad_s = 0.0;                 // the band measured (rad/s); the grid's ends inside it
  double max_rad_s = std::numeric_limits<double>::infinity();
};

struct ChannelPeaks {
  // Frequency (rad/s) of the largest piece; NaN when there is none.
  double peak_rad_s = std::numeric_limits<double>::quiet_NaN();
  double peak_value = 0.0;
};

// Writes pieces[0..K) (descending; padding inactive with value 0) for
// `model`, gradients wrt context.tunables() when `gradient` (else zero).
ChannelPeaks channel_peak_pieces(GoalContext& context, const ChannelMeasure& measure, int model,
                                 int k, bool gradient, GoalPiece* pieces);

// A frequency-domain goal's values on each of `models`: channel c's k
// pieces at pieces[c k, c k + k) from peaks(c, model, pieces) (a
// ChannelPeaks), the goal's value the largest piece, its `where` the label
// of the channel with the largest peak and that peak's frequency.
template <typename Peaks, typename Label>
void evaluate_channels(const std::vector<int>& models, int num_channels, int k, Peaks peaks,
                       Label label, std::vector<GoalValue>& out) {
  out.resize(models.size());
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    GoalValue& v = out[mi];
    v.model = models[mi];
    v.pieces.resize(static_cast<std::size_t>(num_channels) * k);
    double best = -1.0, best_w = std::numeric_limits<double>::quiet_NaN();
    int best_channel = -1;
    for (int c = 0; c < num_channels; ++c) {
      const ChannelPeaks p = peaks(c, v.model, v.pieces.data() + static_cast<std::size_t>(c) * k);
      if (p.peak_value > best) {
        best = p.peak_value;
        best_w = p.peak_rad_s;
        best_channel = c;
      }
    }
    finish_value(v);
    v.frequency_hz = best_w / kTwoPi;
    v.where = std::isfinite(best_w)
                  ? fmt::format("{} at {:.4g} Hz", label(best_channel), v.frequency_hz)
                  : std::string();
  }
}

}  // namespace aerotune::goals_detail
