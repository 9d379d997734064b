#include "aerotune/blocks/matrix_gain.hpp"

#include "blocks/parameter_list.hpp"
#include "blocks/vector_ports.hpp"

namespace aerotune {

namespace {
constexpr int kMaxSize = 64;
}

std::vector<Parameter> MatrixGainBlock::default_parameters(int outputs, int inputs) {
  std::vector<Parameter> p;
  for (int i = 0; i < outputs; ++i) {
    for (int j = 0; j < inputs; ++j) {
      p.push_back({blocks_detail::entry_name("K", i, j), 0.0, true, -1e300, 1e300, "",
                   fmt::format("gain from in{} to out{}", j + 1, i + 1)});
    }
  }
  return p;
}

const std::vector<BlockOptionInfo>& MatrixGainBlock::option_info() {
  static const std::vector<BlockOptionInfo> o = {
      {"outputs", "1", {}, "ny, the number of outputs (rows of K), 1..64"},
      {"inputs", "1", {}, "nu, the number of inputs (columns of K), 1..64"}};
  return o;
}

std::pair<int, int> MatrixGainBlock::size_of(const BlockOptions& options) {
  return {options.integer("outputs", 1, kMaxSize, 1), options.integer("inputs", 1, kMaxSize, 1)};
}

MatrixGainBlock::MatrixGainBlock(std::string name, double sample_time,
                                 std::vector<Parameter> parameters, const BlockOptions& options)
    : Block(std::move(name), sample_time,
            blocks_detail::numbered_ports("in", size_of(options).second),
            blocks_detail::numbered_ports("out", size_of(options).first),
            blocks_detail::checked_parameters(
                std::move(parameters),
                default_parameters(size_of(options).first, size_of(options).second), kType)) {
  options.check(option_info());
  std::tie(ny_, nu_) = size_of(options);
  rebuild();
}

OptionValues MatrixGainBlock::option_values() const {
  OptionValues v;
  if (ny_ != 1) v.emplace_back("outputs", std::to_string(ny_));
  if (nu_ != 1) v.emplace_back("inputs", std::to_string(nu_));
  return v;
}

StateSpace MatrixGainBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  Eigen::MatrixXd k(ny_, nu_);
  for (int i = 0; i < ny_; ++i) {
    for (int j = 0; j < nu_; ++j) {
      const int p = i * nu_ + j;
      k(i, j) = value(p);
      derivatives[p].dd = Eigen::MatrixXd::Zero(ny_, nu_);
      derivatives[p].dd(i, j) = 1.0;
    }
  }
  return StateSpace::gain(k, sample_time(), inputs(), outputs());
}

}  // namespace aerotune
