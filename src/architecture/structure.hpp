// Structural (sparsity-pattern) questions about blocks, used to order the
// diagram. An entry counts as structurally nonzero when its value or its
// derivative with respect to any parameter is nonzero, so the order does not
// change when a tunable gain passes through zero during a tune.
#pragma once

#include <functional>
#include <vector>

#include "aerotune/blocks/block.hpp"

namespace aerotune {

using DependencePattern = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>;

// (outputs x inputs): does output j depend on input i at the same instant
// (structural D, or the block's nonlinear map)?
DependencePattern feedthrough_pattern(const Block& block);
// (outputs x inputs): does output j depend on input i at all (D, or a path
// B -> A* -> C through the states)?
DependencePattern dependence_pattern(const Block& block);

// A cycle among `nodes` in the graph given by `next` (successors), as the
// list of nodes along it; empty when there is none.
std::vector<int> find_cycle(const std::vector<int>& nodes,
                            const std::function<std::vector<int>(int)>& next);

// Strongly connected components of the graph on nodes 0..n-1 with successor
// lists `succ`: the component index of every node, components numbered in
// order of their lowest node. Iterative (Kosaraju), so a long chain cannot
// exhaust the stack.
std::vector<int> strongly_connected_components(const std::vector<std::vector<int>>& succ);

}  // namespace aerotune
