// A discrete state-space block of fixed order with tunable matrices (as
// systune's tunableSS with a sample time):
//   x[k+1] = A x[k] + B in[k],   out[k] = C x[k] + D in[k].
// Options: `order` n (1..32, default 2), `inputs` nu and `outputs` ny
// (default 1), `structure: full` (every entry of A) or `tridiagonal`
// (A(i, j) for |i - j| <= 1, which every real diagonalisable A is similar
// to, with fewer parameters), `feedthrough: true` (D tunable) or `false`
// (D = 0, which breaks algebraic loops). Parameters A<i>_<j>, B<i>_<j>,
// C<i>_<j>, D<i>_<j> (from 1), all tunable; start A = 0.5 I, B = [I 0],
// C = 0, D = 0, a stable realisation from which every gradient is nonzero.
// Keep the tuned A stable with a controller_poles goal.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/blocks/block.hpp"

namespace aerotune {

struct TunableSsShape {
  int order = 2, inputs = 1, outputs = 1;
  bool tridiagonal = false;
  bool feedthrough = true;
  static TunableSsShape parse(const BlockOptions& options);
};

class TunableSsBlock final : public Block {
 public:
  static constexpr const char* kType = "tunable_ss";
  static std::vector<Parameter> default_parameters(const TunableSsShape& shape = {});
  static const std::vector<BlockOptionInfo>& option_info();

  TunableSsBlock(std::string name, double sample_time,
                 std::vector<Parameter> parameters = default_parameters(),
                 const BlockOptions& options = {});

  std::string type() const override { return kType; }
  std::unique_ptr<Block> clone() const override { return std::make_unique<TunableSsBlock>(*this); }
  OptionValues option_values() const override;

 protected:
  StateSpace build(std::vector<RealizationDerivative>& derivatives) const override;

 private:
  TunableSsShape shape_;
};

}  // namespace aerotune
