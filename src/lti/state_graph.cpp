#include "aerotune/lti/state_graph.hpp"

namespace aerotune {

void StateGraph::assign(const Eigen::MatrixXd& a) {
  assign(static_cast<int>(a.rows()), [&a](int j, int i) { return a(j, i) != 0.0; });
}

void close_under(const std::vector<std::vector<int>>& edges, std::vector<char>& mark,
                 std::vector<int>& stack, std::vector<int>& out) {
  stack.clear();
  for (std::size_t i = 0; i < mark.size(); ++i) {
    if (mark[i]) stack.push_back(static_cast<int>(i));
  }
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (int j : edges[i]) {
      if (!mark[j]) {
        mark[j] = 1;
        stack.push_back(j);
      }
    }
  }
  out.clear();
  for (std::size_t i = 0; i < mark.size(); ++i) {
    if (mark[i]) out.push_back(static_cast<int>(i));
  }
}

bool structurally_zero(const StateSpace& system, int in, int out) {
  if (system.d()(out, in) != 0.0) return false;
  const int n = system.num_states();
  StateGraph graph;
  graph.assign(system.a());
  std::vector<char> mark(n, 0);
  for (int k = 0; k < n; ++k) mark[k] = system.b()(k, in) != 0.0 ? 1 : 0;
  std::vector<int> stack, reached;
  close_under(graph.from, mark, stack, reached);
  for (int k : reached) {
    if (system.c()(out, k) != 0.0) return false;
  }
  return true;
}

}  // namespace aerotune
