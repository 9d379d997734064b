// The closed loop of each model between the time-domain union signals, with
// its exact parameter derivatives, at the current parameter point; the
// nonzero pattern of its A as a graph; and a sparse index of its
// derivatives, which the step adjoints and the eigenvalue derivatives read.
#pragma once

#include <memory>
#include <vector>

#include "aerotune/goals/goal_context.hpp"
#include "aerotune/lti/state_graph.hpp"
#include "goals/time_requests.hpp"

namespace aerotune::goals_detail {

// The derivatives' dA are sparse (a gain enters a few entries): the union
// of their nonzero rows and columns, and each tunable's entries. Gradients
// then need sum_k lambda x^T only on that sub-block, and each <dA, .> is a
// short sum.
struct DerivativeIndex {
  struct Entry {
    int row, col;          // state indices
    int sub_row, sub_col;  // positions in rows, cols
    double value;
  };
  std::vector<int> rows, cols;
  std::vector<std::vector<Entry>> entries;  // per tunable
  // Any tunable's dC nonzero at (output r, state i): [r * n + i]; dB's at
  // (state i, input q): [q * n + i].
  std::vector<char> dc_nonzero, db_nonzero;
  void build(const ClosedLoopModel& loop);
};

class ClosedLoopRealizations {
 public:
  ClosedLoopRealizations(const Architecture& architecture, const std::vector<int>& tunables,
                         const TimeRequests& requests, const long long& version,
                         GoalContextStats& stats);

  // Forgets every loop (the union changed).
  void reset();
  // Model `model`'s loop at the current version (with derivatives when asked).
  const ClosedLoopModel& get(int model, bool derivatives);
  // Its derivative index (after get(model, true) at this version).
  const DerivativeIndex& index(int model) const { return models_[model].index; }
  // A's pattern at this version (after get(model, .)).
  const StateGraph& graph(int model);

 private:
  struct PerModel {
    ClosedLoopModel loop;
    long long version = -1;
    bool has_derivatives = false;
    DerivativeIndex index;
    StateGraph graph;
    long long graph_version = -1;
  };
  const Architecture& architecture_;
  const std::vector<int>& tunables_;
  const TimeRequests& requests_;
  const long long& version_;
  GoalContextStats& stats_;
  std::vector<PerModel> models_;
};

}  // namespace aerotune::goals_detail
