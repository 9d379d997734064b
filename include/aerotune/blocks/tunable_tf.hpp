// A discrete SISO transfer function of fixed orders with tunable
// coefficients (as systune's tunableTF with a sample time):
//   H(z) = (num0 z^m + num1 z^(m-1) + ... + numm) / (z^n + den1 z^(n-1) + ... + denn),
// options `numerator` m and `denominator` n (0 <= m <= n <= 16, default
// m = 1, n = 2). The denominator is monic, so the parameters are
// den1..denn and num0..numm, all tunable (not a/b: the exported C's
// difference-equation macros are <BLOCK>_A<k>, <BLOCK>_B<k>); the start is 0.5^n/(z - 0.5)^n (stable, unit DC
// gain, every gradient nonzero). Realised in controllable canonical form (states x1..xn):
// the poles are the roots of the denominator, which a controller_poles goal
// keeps inside a region (stable, bounded frequency, minimum damping).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/blocks/block.hpp"

namespace aerotune {

class TunableTfBlock final : public Block {
 public:
  static constexpr const char* kType = "tunable_tf";
  static std::vector<Parameter> default_parameters(int numerator = 1, int denominator = 2);
  static const std::vector<BlockOptionInfo>& option_info();
  static std::pair<int, int> orders_of(const BlockOptions& options);  // (m, n)

  TunableTfBlock(std::string name, double sample_time,
                 std::vector<Parameter> parameters = default_parameters(),
                 const BlockOptions& options = {});

  std::string type() const override { return kType; }
  std::unique_ptr<Block> clone() const override { return std::make_unique<TunableTfBlock>(*this); }
  OptionValues option_values() const override;

 protected:
  StateSpace build(std::vector<RealizationDerivative>& derivatives) const override;

 private:
  int m_ = 1, n_ = 2;
};

}  // namespace aerotune
