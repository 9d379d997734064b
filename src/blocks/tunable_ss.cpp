#include "aerotune/blocks/tunable_ss.hpp"

#include <cstdlib>

#include "blocks/parameter_list.hpp"
#include "blocks/vector_ports.hpp"

namespace aerotune {

namespace {

// Visits every parameter in order: (matrix letter, row, column).
template <typename F>
void for_each_entry(const TunableSsShape& s, F f) {
  for (int i = 0; i < s.order; ++i) {
    for (int j = 0; j < s.order; ++j) {
      if (!s.tridiagonal || std::abs(i - j) <= 1) f('A', i, j);
    }
  }
  for (int i = 0; i < s.order; ++i) {
    for (int j = 0; j < s.inputs; ++j) f('B', i, j);
  }
  for (int i = 0; i < s.outputs; ++i) {
    for (int j = 0; j < s.order; ++j) f('C', i, j);
  }
  if (!s.feedthrough) return;
  for (int i = 0; i < s.outputs; ++i) {
    for (int j = 0; j < s.inputs; ++j) f('D', i, j);
  }
}

}  // namespace

TunableSsShape TunableSsShape::parse(const BlockOptions& o) {
  TunableSsShape s;
  s.order = o.integer("order", 1, 32, 2);
  s.inputs = o.integer("inputs", 1, 64, 1);
  s.outputs = o.integer("outputs", 1, 64, 1);
  s.tridiagonal = o.choice("structure", {"full", "tridiagonal"}, "full") == "tridiagonal";
  s.feedthrough = o.choice("feedthrough", {"true", "false"}, "true") == "true";
  return s;
}

const std::vector<BlockOptionInfo>& TunableSsBlock::option_info() {
  static const std::vector<BlockOptionInfo> o = {
      {"order", "2", {}, "n, the number of states, 1..32"},
      {"inputs", "1", {}, "nu, 1..64"},
      {"outputs", "1", {}, "ny, 1..64"},
      {"structure", "full", {"full", "tridiagonal"}, "which entries of A are parameters"},
      {"feedthrough", "true", {"true", "false"}, "D tunable, or D = 0"}};
  return o;
}

std::vector<Parameter> TunableSsBlock::default_parameters(const TunableSsShape& shape) {
  std::vector<Parameter> p;
  for_each_entry(shape, [&](char m, int i, int j) {
    double start = 0.0;
    if (m == 'A' && i == j) start = 0.5;
    if (m == 'B' && i == j) start = 1.0;
    p.push_back({blocks_detail::entry_name(std::string(1, m), i, j), start, true, -1e300, 1e300,
                 "", fmt::format("entry ({}, {}) of {}", i + 1, j + 1, m)});
  });
  return p;
}

TunableSsBlock::TunableSsBlock(std::string name, double sample_time,
                               std::vector<Parameter> parameters, const BlockOptions& options)
    : Block(std::move(name), sample_time,
            blocks_detail::numbered_ports("in", TunableSsShape::parse(options).inputs),
            blocks_detail::numbered_ports("out", TunableSsShape::parse(options).outputs),
            blocks_detail::checked_parameters(std::move(parameters),
                                              default_parameters(TunableSsShape::parse(options)),
                                              kType)) {
  options.check(option_info());
  shape_ = TunableSsShape::parse(options);
  rebuild();
}

OptionValues TunableSsBlock::option_values() const {
  const TunableSsShape d;
  OptionValues v;
  if (shape_.order != d.order) v.emplace_back("order", std::to_string(shape_.order));
  if (shape_.inputs != d.inputs) v.emplace_back("inputs", std::to_string(shape_.inputs));
  if (shape_.outputs != d.outputs) v.emplace_back("outputs", std::to_string(shape_.outputs));
  if (shape_.tridiagonal) v.emplace_back("structure", "tridiagonal");
  if (!shape_.feedthrough) v.emplace_back("feedthrough", "false");
  return v;
}

StateSpace TunableSsBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  const int n = shape_.order, m = shape_.inputs, q = shape_.outputs;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n), b = Eigen::MatrixXd::Zero(n, m),
                  c = Eigen::MatrixXd::Zero(q, n), d = Eigen::MatrixXd::Zero(q, m);
  int k = 0;
  for_each_entry(shape_, [&](char which, int i, int j) {
    RealizationDerivative& r = derivatives[k];
    Eigen::MatrixXd* target = nullptr;
    Eigen::MatrixXd* dtarget = nullptr;
    switch (which) {
      case 'A': target = &a; r.da = Eigen::MatrixXd::Zero(n, n); dtarget = &r.da; break;
      case 'B': target = &b; r.db = Eigen::MatrixXd::Zero(n, m); dtarget = &r.db; break;
      case 'C': target = &c; r.dc = Eigen::MatrixXd::Zero(q, n); dtarget = &r.dc; break;
      default: target = &d; r.dd = Eigen::MatrixXd::Zero(q, m); dtarget = &r.dd; break;
    }
    (*target)(i, j) = value(k);
    (*dtarget)(i, j) = 1.0;
    ++k;
  });
  Channels states;
  for (int i = 1; i <= n; ++i) states.push_back({"x" + std::to_string(i), ""});
  return StateSpace(a, b, c, d, sample_time(), states, inputs(), outputs());
}

}  // namespace aerotune
