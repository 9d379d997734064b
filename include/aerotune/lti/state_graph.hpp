// The nonzero pattern of a state matrix read as a graph, and what reaches
// what through it: the states an input moves, the states an output reads,
// whether a transfer is structurally zero.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "aerotune/lti/state_space.hpp"

namespace aerotune {

// Edges of A's pattern: into[j] lists the states i with A(j, i) != 0 (the
// update of j reads i), from[i] the states j with A(j, i) != 0.
struct StateGraph {
  std::vector<std::vector<int>> into, from;
  // The graph of `a`'s nonzero entries (square); `nonzero(j, i)` decides an
  // entry for the pattern overload.
  void assign(const Eigen::MatrixXd& a);
  template <typename Nonzero>
  void assign(int n, Nonzero nonzero);
};

// Closes `mark` (the seeds set to 1, one flag per state) under `edges`
// (edges[i]: the states i leads to) and lists the marked states in
// ascending order in `out`. `stack` is scratch; nothing is allocated once
// the vectors have their size.
void close_under(const std::vector<std::vector<int>>& edges, std::vector<char>& mark,
                 std::vector<int>& stack, std::vector<int>& out);

// True when no path leads from input `in` to output `out` through the
// nonzero patterns of B, A, C and D: the transfer is then exactly zero.
bool structurally_zero(const StateSpace& system, int in, int out);

template <typename Nonzero>
void StateGraph::assign(int n, Nonzero nonzero) {
  into.resize(n);
  from.resize(n);
  for (int i = 0; i < n; ++i) {
    into[i].clear();
    from[i].clear();
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (nonzero(j, i)) {
        into[j].push_back(i);
        from[i].push_back(j);
      }
    }
  }
}

}  // namespace aerotune
