#include "goals/pieces.hpp"

#include <algorithm>
#include <limits>

namespace aerotune::goals_detail {

void set_inactive(GoalPiece& piece, int n) {
  piece.value = 0.0;
  piece.active = false;
  piece.gradient.setZero(n);
}

void set_not_finite(GoalPiece& piece, int n) {
  piece.value = std::numeric_limits<double>::infinity();
  piece.active = true;
  piece.gradient.setZero(n);
}

void set_diverged(GoalPiece* pieces, int count, int n) {
  set_not_finite(pieces[0], n);
  for (int i = 1; i < count; ++i) set_inactive(pieces[i], n);
}

void finish_value(GoalValue& value) {
  double best = 0.0;
  bool any = false;
  for (const GoalPiece& p : value.pieces) {
    if (!p.active) continue;
    best = any ? std::max(best, p.value) : p.value;
    any = true;
  }
  value.value = best;
}

}  // namespace aerotune::goals_detail
