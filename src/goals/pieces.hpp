// Filling a goal's smooth pieces (goal.hpp): the helpers every goal kind
// shares.
#pragma once

#include <vector>

#include "aerotune/goals/goal.hpp"

namespace aerotune::goals_detail {

// Sets a piece inactive: value 0, zero gradient of size n.
void set_inactive(GoalPiece& piece, int n);

// Sets a piece whose response is not finite (the closed loop diverges):
// +inf, active, zero gradient of size n. The goal cannot be met there; the
// tuner rejects such a point, and a report shows the value as infinite.
void set_not_finite(GoalPiece& piece, int n);
// The `count` pieces of one diverging response: the first not finite, the
// rest inactive, so that the response counts once.
void set_diverged(GoalPiece* pieces, int count, int n);

// Fills value.value (max over active pieces, 0 when none), for reports.
void finish_value(GoalValue& value);

// pieces[0..k) from `count` candidates sorted largest first: piece i takes
// candidate i's value(i) with a zeroed gradient of size n, which
// gradient_of(i, piece.gradient) fills when `gradient`; the pieces past the
// last candidate are inactive. Returns the number of active pieces.
template <typename Value, typename Gradient>
int fill_top_pieces(int k, int n, int count, bool gradient, GoalPiece* pieces, Value value,
                    Gradient gradient_of) {
  for (int i = 0; i < k; ++i) {
    GoalPiece& piece = pieces[i];
    if (i >= count) {
      set_inactive(piece, n);
      continue;
    }
    piece.value = value(i);
    piece.active = true;
    piece.gradient.setZero(n);
    if (gradient) gradient_of(i, piece.gradient);
  }
  return count < k ? count : k;
}

}  // namespace aerotune::goals_detail
