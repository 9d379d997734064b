// Static MIMO gain out = K in, K an ny x nu matrix (options `outputs: ny`,
// `inputs: nu`, default 1 x 1) whose entries K<i>_<j> (row i, column j,
// from 1) are each tunable (the default, start 0) or fixed. Vector ports:
// inputs in1..in<nu>, outputs out1..out<ny>. No states.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/blocks/block.hpp"

namespace aerotune {

class MatrixGainBlock final : public Block {
 public:
  static constexpr const char* kType = "matrix_gain";
  static std::vector<Parameter> default_parameters(int outputs = 1, int inputs = 1);
  static const std::vector<BlockOptionInfo>& option_info();
  // (outputs, inputs) from the options.
  static std::pair<int, int> size_of(const BlockOptions& options);

  MatrixGainBlock(std::string name, double sample_time,
                  std::vector<Parameter> parameters = default_parameters(),
                  const BlockOptions& options = {});

  std::string type() const override { return kType; }
  std::unique_ptr<Block> clone() const override { return std::make_unique<MatrixGainBlock>(*this); }
  OptionValues option_values() const override;
  // The gain matrix at the current parameters.
  Eigen::MatrixXd gain() const { return realization().d(); }

 protected:
  StateSpace build(std::vector<RealizationDerivative>& derivatives) const override;

 private:
  int ny_ = 1, nu_ = 1;
};

}  // namespace aerotune
