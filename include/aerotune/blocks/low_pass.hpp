// Low-pass filter of first or second order (option `order`, default 2),
//   order 1:  wc/(s + wc),
//   order 2:  wc^2/(s^2 + 2 zeta wc s + wc^2),   wc = 2 pi fc,
// discretised by Tustin pre-warped at wc (the default: the biquad of PX4's
// and ArduPilot's gyro filters, exact gain at fc) or by zero-order hold
// (option `discretization: zoh`, exact for a held input).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/blocks/block.hpp"

namespace aerotune {

class LowPassBlock final : public Block {
 public:
  static constexpr const char* kType = "low_pass";
  // fc (Hz, 20, fixed, 0 < fc < Nyquist), then zeta (order 2: 0.7071, fixed, > 0).
  static std::vector<Parameter> default_parameters(int order = 2);
  static const std::vector<BlockOptionInfo>& option_info();
  static int order_of(const BlockOptions& options);

  LowPassBlock(std::string name, double sample_time,
               std::vector<Parameter> parameters = default_parameters(),
               const BlockOptions& options = {});

  std::string type() const override { return kType; }
  std::unique_ptr<Block> clone() const override { return std::make_unique<LowPassBlock>(*this); }
  OptionValues option_values() const override;

 protected:
  StateSpace build(std::vector<RealizationDerivative>& derivatives) const override;

 private:
  int order_ = 2;
  bool zoh_ = false;
};

}  // namespace aerotune
