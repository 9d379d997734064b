#include "architecture/structure.hpp"

#include <algorithm>
#include <utility>

#include "aerotune/lti/state_graph.hpp"

namespace aerotune {

namespace {

using Pattern = DependencePattern;

Pattern pattern(const Eigen::MatrixXd& value, const Block& block,
                const Eigen::MatrixXd RealizationDerivative::*member) {
  Pattern p = (value.array() != 0.0);
  for (std::size_t k = 0; k < block.parameters().size(); ++k) {
    const Eigen::MatrixXd& d = block.realization_derivative(static_cast<int>(k)).*member;
    if (d.size() == p.size()) p = p.array() || (d.array() != 0.0);
  }
  return p;
}

}  // namespace

DependencePattern feedthrough_pattern(const Block& block) {
  // Ask the block: its nonlinear (simulation) map may feed through where the
  // linear D does not (a saturation's excess output).
  const StateSpace& r = block.realization();
  DependencePattern p(r.num_outputs(), r.num_inputs());
  for (int j = 0; j < r.num_outputs(); ++j) {
    for (int i = 0; i < r.num_inputs(); ++i) p(j, i) = block.has_feedthrough(i, j);
  }
  return p;
}

DependencePattern dependence_pattern(const Block& block) {
  const StateSpace& r = block.realization();
  const int n = r.num_states();
  const Pattern a = pattern(r.a(), block, &RealizationDerivative::da);
  const Pattern b = pattern(r.b(), block, &RealizationDerivative::db);
  const Pattern c = pattern(r.c(), block, &RealizationDerivative::dc);
  const Pattern d = pattern(r.d(), block, &RealizationDerivative::dd);
  Pattern out = d;
  // For each input, the states it reaches through B then A; output j
  // depends on it when C(j, .) sees one of them.
  StateGraph graph;
  graph.assign(n, [&a](int t, int s) { return a(t, s); });
  std::vector<char> mark(n);
  std::vector<int> stack, reached;
  for (int i = 0; i < r.num_inputs(); ++i) {
    for (int s = 0; s < n; ++s) mark[s] = b(s, i) ? 1 : 0;
    close_under(graph.from, mark, stack, reached);
    for (int j = 0; j < r.num_outputs(); ++j) {
      for (int s : reached) out(j, i) = out(j, i) || c(j, s);
    }
  }
  return out;
}

std::vector<int> find_cycle(const std::vector<int>& nodes,
                            const std::function<std::vector<int>(int)>& next) {
  // Iterative DFS with colours; returns the first back-edge cycle found.
  std::vector<int> colour_of;  // parallel to nodes: 0 white, 1 grey, 2 black
  colour_of.assign(nodes.size(), 0);
  const auto pos = [&](int q) {
    return static_cast<int>(std::find(nodes.begin(), nodes.end(), q) - nodes.begin());
  };
  for (std::size_t start = 0; start < nodes.size(); ++start) {
    if (colour_of[start] != 0) continue;
    std::vector<std::pair<int, std::vector<int>>> stack;
    std::vector<int> path;
    stack.push_back({nodes[start], next(nodes[start])});
    path.push_back(nodes[start]);
    colour_of[start] = 1;
    while (!stack.empty()) {
      auto& [q, succ] = stack.back();
      if (succ.empty()) {
        colour_of[pos(q)] = 2;
        stack.pop_back();
        path.pop_back();
        continue;
      }
      const int r = succ.back();
      succ.pop_back();
      const int pr = pos(r);
      if (pr >= static_cast<int>(nodes.size())) continue;
      if (colour_of[pr] == 1) {
        auto it = std::find(path.begin(), path.end(), r);
        return std::vector<int>(it, path.end());
      }
      if (colour_of[pr] == 0) {
        colour_of[pr] = 1;
        path.push_back(r);
        stack.push_back({r, next(r)});
      }
    }
  }
  return {};
}

std::vector<int> strongly_connected_components(const std::vector<std::vector<int>>& succ) {
  const int n = static_cast<int>(succ.size());
  // Pass 1: nodes in order of DFS completion.
  std::vector<int> finished;
  std::vector<char> seen(n, 0);
  for (int start = 0; start < n; ++start) {
    if (seen[start]) continue;
    std::vector<std::pair<int, std::size_t>> stack{{start, 0}};
    seen[start] = 1;
    while (!stack.empty()) {
      auto& [q, next] = stack.back();
      if (next < succ[q].size()) {
        const int r = succ[q][next++];
        if (!seen[r]) {
          seen[r] = 1;
          stack.push_back({r, 0});
        }
      } else {
        finished.push_back(q);
        stack.pop_back();
      }
    }
  }
  // Pass 2: on the reversed graph, in reverse completion order.
  std::vector<std::vector<int>> pred(n);
  for (int q = 0; q < n; ++q) {
    for (int r : succ[q]) pred[r].push_back(q);
  }
  std::vector<int> raw(n, -1);
  int count = 0;
  for (auto it = finished.rbegin(); it != finished.rend(); ++it) {
    if (raw[*it] >= 0) continue;
    std::vector<int> stack{*it};
    raw[*it] = count;
    while (!stack.empty()) {
      const int q = stack.back();
      stack.pop_back();
      for (int r : pred[q]) {
        if (raw[r] < 0) {
          raw[r] = count;
          stack.push_back(r);
        }
      }
    }
    ++count;
  }
  // Renumber by lowest node, so the numbering depends on the graph only.
  std::vector<int> renumber(count, -1), component(n);
  int next_id = 0;
  for (int q = 0; q < n; ++q) {
    if (renumber[raw[q]] < 0) renumber[raw[q]] = next_id++;
    component[q] = renumber[raw[q]];
  }
  return component;
}

}  // namespace aerotune
