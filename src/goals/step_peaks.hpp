// Local maxima of a sampled step response, shared by the time-domain goals
// that bound a peak (feedforward_authority, actuator_use, overshoot).
// Private to src/goals.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "aerotune/goals/goal_context.hpp"
#include "goals/pieces.hpp"

namespace aerotune::goals_detail {

// The samples k of the `count` largest local maxima of f(y_k) (f = |.| when
// `absolute`, else the identity), largest first, into `samples`: above the
// left neighbour, not below the right one (the ends with their single
// neighbour). A local maximum moves smoothly with the parameters while it
// stays one. `y` is any row or vector expression (a row of the step
// simulation, uncopied); `samples` keeps its capacity across calls.
template <typename Derived>
void peak_samples(const Eigen::DenseBase<Derived>& y, int count, bool absolute,
                  std::vector<int>& samples) {
  const auto f = [&](Eigen::Index k) { return absolute ? std::abs(y(k)) : y(k); };
  const Eigen::Index last = y.size() - 1;
  samples.clear();
  for (Eigen::Index k = 0; k <= last; ++k) {
    const bool left_ok = k == 0 || f(k) > f(k - 1);
    const bool right_ok = k == last || f(k) >= f(k + 1);
    if (left_ok && right_ok) samples.push_back(static_cast<int>(k));
  }
  std::stable_sort(samples.begin(), samples.end(), [&](int a, int b) { return f(a) > f(b); });
  if (static_cast<int>(samples.size()) > count) samples.resize(count);
}

template <typename Derived>
std::vector<int> peak_samples(const Eigen::DenseBase<Derived>& y, int count, bool absolute) {
  std::vector<int> samples;
  peak_samples(y, count, absolute, samples);
  return samples;
}

// The `count` largest peaks of |y_k| * scale into pieces[0..count), largest
// first (goal pieces bounding an absolute excursion). Each gradient is the
// step's sample gradient times scale with the sign of y_k (zero where y_k is
// zero, where |.| has no derivative). `y` is row `row` of the step on
// `input` of `model`; `samples` receives the peaks' samples, and
// `sample_gradients` is scratch kept across calls.
template <typename Derived>
void fill_absolute_peak_pieces(GoalContext& context, int model, int input, int row,
                               const Eigen::DenseBase<Derived>& y, int count, double scale,
                               bool gradient, GoalPiece* pieces, std::vector<int>& samples,
                               Eigen::MatrixXd& sample_gradients) {
  peak_samples(y, count, true, samples);
  if (gradient && !samples.empty()) {
    context.step_sample_gradients(model, input, row, samples, sample_gradients);
  }
  fill_top_pieces(
      count, context.num_tunables(), static_cast<int>(samples.size()), gradient, pieces,
      [&](int i) { return std::abs(y(samples[i])) * scale; },
      [&](int i, Eigen::VectorXd& g) {
        const double yk = y(samples[i]);
        if (yk != 0.0) g = sample_gradients.col(i) * (yk > 0 ? scale : -scale);
      });
}

}  // namespace aerotune::goals_detail
