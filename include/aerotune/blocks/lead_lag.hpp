// Lead-lag compensator with unity-scaled DC gain k:
//   C(s) = k (s/wz + 1)/(s/wp + 1),   wz = 2 pi fz, wp = 2 pi fp,
// a phase lead for fz < fp, a lag for fz > fp, the extreme phase at
// sqrt(wz wp). Discretised by Tustin pre-warped at sqrt(wz wp) (the
// default, so the discrete phase extreme sits where it was designed) or by
// zero-order hold (option `discretization: zoh`). One state.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/blocks/block.hpp"

namespace aerotune {

class LeadLagBlock final : public Block {
 public:
  static constexpr const char* kType = "lead_lag";
  // k (1, fixed), fz (Hz, 1, fixed, > 0), fp (Hz, 10, fixed, > 0; both below Nyquist).
  static std::vector<Parameter> default_parameters();
  static const std::vector<BlockOptionInfo>& option_info();

  LeadLagBlock(std::string name, double sample_time,
               std::vector<Parameter> parameters = default_parameters(),
               const BlockOptions& options = {});

  std::string type() const override { return kType; }
  std::unique_ptr<Block> clone() const override { return std::make_unique<LeadLagBlock>(*this); }
  OptionValues option_values() const override;

 protected:
  StateSpace build(std::vector<RealizationDerivative>& derivatives) const override;

 private:
  bool zoh_ = false;
};

}  // namespace aerotune
