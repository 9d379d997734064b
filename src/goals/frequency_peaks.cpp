#include "goals/frequency_peaks.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/peak_search.hpp"

namespace aerotune::goals_detail {

namespace {

struct Candidate {
  double value;  // grid value, then refined value
  double w;      // rad/s
  int segment;
  int index;     // index into the segment's sub-grid
};

// Descending by value, the lower frequency first on a tie (deterministic).
bool larger(const Candidate& a, const Candidate& b) {
  return a.value > b.value || (a.value == b.value && a.w < b.w);
}

// A peak at an end of a sub-grid is refined only when the parabola through
// the three end points (in log frequency) is concave with its vertex inside
// the end cell: otherwise the function is monotone across the cell as far
// as the grid can tell, and Brent would only crawl to the end point.
bool end_cell_may_peak(const std::vector<double>& ws, const std::vector<double>& vs, int index) {
  const int n = static_cast<int>(ws.size());
  const int a = index == 0 ? 0 : n - 1, b = index == 0 ? 1 : n - 2, c = index == 0 ? 2 : n - 3;
  const double x0 = std::log(ws[a]), x1 = std::log(ws[b]), x2 = std::log(ws[c]);
  const double f0 = vs[a], f1 = vs[b], f2 = vs[c];
  // Second divided difference: < 0 means concave.
  const double d01 = (f1 - f0) / (x1 - x0), d12 = (f2 - f1) / (x2 - x1);
  const double curvature = (d12 - d01) / (x2 - x0);
  if (!(curvature < 0.0)) return false;
  // Vertex of f0 + d01 (x - x0) + curvature (x - x0)(x - x1).
  const double vertex = 0.5 * (x0 + x1) - d01 / (2.0 * curvature);
  return (vertex - x0) * (vertex - x1) < 0.0;
}

// Per-thread scratch reused across calls: no allocation once sized.
struct PeakScratch {
  std::vector<std::vector<double>> sub_w, sub_v;  // per bound segment
  std::vector<Candidate> candidates;
  std::vector<double> window_w, window_v;
};

PeakScratch& scratch() {
  thread_local PeakScratch s;
  return s;
}

}  // namespace

ChannelPeaks channel_peak_pieces(GoalContext& context, const ChannelMeasure& measure, int model,
                                 int k, bool gradient, GoalPiece* pieces) {
  const std::vector<double>& grid = context.grid_rad_s();
  const int np = context.num_tunables();
  const int num_segments = measure.profile ? measure.profile->num_segments() : 1;
  const double to_hz = 1.0 / kTwoPi;

  // Inverse bound of segment s at w (linear): f = |h - offset| * inverse_bound.
  const auto inverse_bound = [&](int s, double w) {
    if (measure.profile == nullptr) return measure.scale;
    return std::pow(10.0, -measure.profile->segment_gain_db(s, w * to_hz) / 20.0);
  };
  // |x| as sqrt(norm): hypot's overflow care is not needed for a closed-loop
  // response and costs several times more.
  const auto mag = [](std::complex<double> x) { return std::sqrt(std::norm(x)); };
  const bool subtract = measure.subtract_channel >= 0;
  const auto response_at = [&](double w) {
    std::complex<double> h = context.value_at(measure.channel, model, w);
    if (subtract) h -= context.value_at(measure.subtract_channel, model, w);
    return h;
  };
  const auto value_at = [&](int s, double w) {
    return mag(response_at(w) - measure.offset) * inverse_bound(s, w);
  };
  const std::vector<double>* grid_bound =
      measure.profile ? &context.inverse_bound_on_grid(*measure.profile) : nullptr;
  PeakScratch& scratch_space = scratch();
  const std::complex<double>* grid_h = context.grid_column(measure.channel, model);
  const std::complex<double>* grid_sub =
      subtract ? context.grid_column(measure.subtract_channel, model) : nullptr;

  // Each bound segment's sub-grid: the grid points inside it and its
  // breakpoints where they fall inside the grid's range.
  auto& sub_w = scratch_space.sub_w;
  auto& sub_v = scratch_space.sub_v;
  if (static_cast<int>(sub_w.size()) < num_segments) {
    sub_w.resize(num_segments);
    sub_v.resize(num_segments);
  }
  for (int s = 0; s < num_segments; ++s) {
    sub_w[s].clear();
    sub_v[s].clear();
  }
  std::vector<Candidate>& candidates = scratch_space.candidates;
  candidates.clear();
  for (int s = 0; s < num_segments; ++s) {
    double lo = 0.0, hi = std::numeric_limits<double>::infinity();
    if (measure.profile) {
      const auto& bp = measure.profile->breakpoints_hz();
      if (s > 0) lo = kTwoPi * bp[s - 1];
      if (s < static_cast<int>(bp.size())) hi = kTwoPi * bp[s];
    }
    lo = std::max(lo, measure.min_rad_s);
    hi = std::min(hi, measure.max_rad_s);
    if (!(lo < hi)) continue;  // the segment lies outside the band
    auto& ws = sub_w[s];
    auto& vs = sub_v[s];
    if (lo > grid.front() && lo < grid.back()) {
      ws.push_back(lo);
      vs.push_back(value_at(s, lo));
    }
    // The grid points in [lo, hi): their frequencies at once, their values
    // in one plain loop (a bound or the scale).
    const auto g0 = static_cast<std::size_t>(std::upper_bound(grid.begin(), grid.end(), lo) -
                                             grid.begin());
    const auto g1 = static_cast<std::size_t>(std::lower_bound(grid.begin() + g0, grid.end(), hi) -
                                             grid.begin());
    const std::size_t at = ws.size();
    ws.insert(ws.end(), grid.begin() + g0, grid.begin() + g1);
    vs.resize(at + (g1 - g0));
    double* v = vs.data() + at;
    const std::complex<double> offset = measure.offset;
    if (subtract) {
      for (std::size_t g = g0; g < g1; ++g) {
        v[g - g0] = mag(grid_h[g] - grid_sub[g] - offset) *
                    (grid_bound != nullptr ? (*grid_bound)[g] : measure.scale);
      }
    } else if (grid_bound != nullptr) {
      const double* bound = grid_bound->data();
      for (std::size_t g = g0; g < g1; ++g) v[g - g0] = mag(grid_h[g] - offset) * bound[g];
    } else {
      for (std::size_t g = g0; g < g1; ++g) v[g - g0] = mag(grid_h[g] - offset) * measure.scale;
    }
    if (hi > grid.front() && hi < grid.back()) {
      ws.push_back(hi);
      vs.push_back(value_at(s, hi));
    }
    for (std::size_t i = 0; i < vs.size(); ++i) {
      if (std::isnan(vs[i])) {  // a singular closed loop: the goal cannot be met here
        for (int p = 0; p < k; ++p) {
          if (p == 0) {
            set_not_finite(pieces[p], np);
          } else {
            set_inactive(pieces[p], np);
          }
        }
        ChannelPeaks singular;
        singular.peak_rad_s = ws[i];
        singular.peak_value = std::numeric_limits<double>::infinity();
        return singular;
      }
    }
    // Local peaks, with the rule of find_peaks: above the left neighbour and
    // not below the right one; the ends count with their single neighbour.
    const int n = static_cast<int>(ws.size());
    for (int i = 0; i < n; ++i) {
      const bool left_ok = (i == 0) || vs[i] > vs[i - 1];
      const bool right_ok = (i == n - 1) || vs[i] >= vs[i + 1];
      if (left_ok && right_ok) candidates.push_back({vs[i], ws[i], s, i});
    }
  }

  std::sort(candidates.begin(), candidates.end(), larger);
  const GoalContextOptions& opt = context.options();
  const std::size_t refine =
      opt.refine_all_peaks ? candidates.size()
                           : std::min(candidates.size(), static_cast<std::size_t>(k + opt.refine_extra));
  candidates.resize(refine);

  // Refine each candidate on its window of the sub-grid.
  std::vector<double>& window_w = scratch_space.window_w;
  std::vector<double>& window_v = scratch_space.window_v;
  const double threshold =
      (candidates.empty() || opt.refine_all_peaks) ? 0.0 : opt.refine_fraction * candidates[0].value;
  for (Candidate& c : candidates) {
    if (c.value < threshold) continue;  // far below the channel's largest peak
    const auto& ws = sub_w[c.segment];
    const auto& vs = sub_v[c.segment];
    const int n = static_cast<int>(ws.size());
    if (n < 2) continue;  // a lone point: nothing to refine
    if ((c.index == 0 || c.index == n - 1) && n >= 3 && !end_cell_may_peak(ws, vs, c.index)) {
      continue;  // the maximum over the end cell is the end point itself
    }
    const int i0 = std::max(0, c.index - 1), i1 = std::min(n - 1, c.index + 1);
    window_w.assign(ws.begin() + i0, ws.begin() + i1 + 1);
    window_v.assign(vs.begin() + i0, vs.begin() + i1 + 1);
    const int s = c.segment;
    const auto peaks = find_peaks([&](double w) { return value_at(s, w); }, window_w, window_v,
                                  opt.peak_search);
    const FrequencyPeak best = largest_peak(peaks);
    if (std::isfinite(best.value) && best.value >= c.value) {
      c.value = best.value;
      c.w = best.frequency_rad_s;
    }
  }
  std::sort(candidates.begin(), candidates.end(), larger);

  ChannelPeaks result;
  if (!candidates.empty() && k > 0) {
    result.peak_rad_s = candidates[0].w;
    result.peak_value = candidates[0].value;
  }
  Eigen::VectorXcd dh, dh_sub;
  fill_top_pieces(
      k, np, static_cast<int>(candidates.size()), gradient, pieces,
      [&](int i) { return candidates[i].value; },
      [&](int i, Eigen::VectorXd& g) {
        const Candidate& c = candidates[i];
        std::complex<double> h;
        context.derivatives_at(measure.channel, model, c.w, h, dh);
        if (subtract) {
          std::complex<double> h_sub;
          context.derivatives_at(measure.subtract_channel, model, c.w, h_sub, dh_sub);
          h -= h_sub;
          dh -= dh_sub;
        }
        const std::complex<double> e = h - measure.offset;
        const double mag = std::abs(e);
        if (!(mag > 0.0)) return;  // |h - offset| = 0: not differentiable, zero gradient
        const double factor = inverse_bound(c.segment, c.w) / mag;
        g = factor * (e.real() * dh.real().array() + e.imag() * dh.imag().array()).matrix();
      });
  return result;
}

}  // namespace aerotune::goals_detail
