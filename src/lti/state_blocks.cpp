#include "aerotune/lti/state_blocks.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <numeric>

#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

// Lists each label's states, the labels numbered by their first state.
StateBlocks group_by_label(const std::vector<int>& label) {
  const int n = static_cast<int>(label.size());
  std::vector<int> block_of_label(n, -1);
  StateBlocks blocks;
  for (int i = 0; i < n; ++i) {
    int& b = block_of_label[label[i]];
    if (b < 0) {
      b = static_cast<int>(blocks.size());
      blocks.emplace_back();
    }
    blocks[b].push_back(i);
  }
  return blocks;
}

}  // namespace

StateBlocks decoupled_blocks(const Eigen::MatrixXd& a) {
  const int n = static_cast<int>(a.rows());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (i == j || a(i, j) == 0.0) continue;
      const int ri = find_root(parent, i), rj = find_root(parent, j);
      if (ri != rj) parent[std::max(ri, rj)] = std::min(ri, rj);
    }
  }
  std::vector<int> label(n);
  for (int i = 0; i < n; ++i) label[i] = find_root(parent, i);
  return group_by_label(label);
}

StateBlocks strongly_connected_blocks(const Eigen::MatrixXd& a) {
  const int n = static_cast<int>(a.rows());
  // Edges i -> j where x_j's update reads x_i (A(j, i) != 0), as lists.
  std::vector<std::vector<int>> next(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (j != i && a(j, i) != 0.0) next[i].push_back(j);
    }
  }
  // Tarjan's algorithm, iteratively (a chain of 2000 states would overflow
  // a recursive one's stack).
  std::vector<int> index(n, -1), low(n, 0), label(n, -1), stack, edge(n, 0);
  std::vector<char> on_stack(n, 0);
  std::vector<int> call;
  int counter = 0;
  for (int root = 0; root < n; ++root) {
    if (index[root] >= 0) continue;
    call.push_back(root);
    while (!call.empty()) {
      const int v = call.back();
      if (index[v] < 0) {
        index[v] = low[v] = counter++;
        stack.push_back(v);
        on_stack[v] = 1;
      }
      if (edge[v] < static_cast<int>(next[v].size())) {
        const int w = next[v][edge[v]++];
        if (index[w] < 0) {
          call.push_back(w);
        } else if (on_stack[w]) {
          low[v] = std::min(low[v], index[w]);
        }
        continue;
      }
      call.pop_back();
      if (!call.empty()) low[call.back()] = std::min(low[call.back()], low[v]);
      if (low[v] == index[v]) {
        int w = -1;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[w] = 0;
          label[w] = v;
        } while (w != v);
      }
    }
  }
  return group_by_label(label);
}

Eigen::VectorXcd eigenvalues_by_blocks(const Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  Eigen::VectorXcd values(n);
  Eigen::Index next = 0;
  Eigen::EigenSolver<Eigen::MatrixXd> solver;
  for (const std::vector<int>& block : strongly_connected_blocks(a)) {
    const Eigen::Index k = static_cast<Eigen::Index>(block.size());
    if (k == 1) {
      values(next++) = a(block[0], block[0]);
      continue;
    }
    solver.compute(a(block, block), /*computeEigenvectors=*/false);
    if (solver.info() != Eigen::Success) {
      throw NumericalError(fmt::format(
          "eigenvalues of a {}x{} block of the {}x{} state matrix: the QR iteration did not "
          "converge",
          k, k, n, n));
    }
    values.segment(next, k) = solver.eigenvalues();
    next += k;
  }
  return values;
}

}  // namespace aerotune
