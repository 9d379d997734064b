// Notch / pole-cancellation filter with unity DC gain:
//   N(s) = (wp^2/wz^2) (s^2 + 2 zz wz s + wz^2) / (s^2 + 2 zp wp s + wp^2)
// a complex zero pair (wz, zz) placed on a lightly damped plant mode over a
// pole pair (wp, zp); zp = 1 is the double real pole (s + wp)^2. Designed in
// continuous time, discretised by Tustin pre-warped at wz, so the discrete
// response at z = exp(j wz Ts) equals N(j wz).
//
// `form: centre_width_depth` takes the notch as PX4's and ArduPilot's
// harmonic notches state it: centre fc (Hz), width (Hz, the pole pair's
// -3 dB bandwidth 2 zp w0) and depth (dB, the gain at the centre, < 0):
//   N(s) = (s^2 + 2 zz w0 s + w0^2)/(s^2 + 2 zp w0 s + w0^2),  w0 = 2 pi fc,
//   zp = width/(2 fc),  zz = zp 10^(depth/20),
// Tustin pre-warped at w0, so the discrete gain at fc is exactly the depth.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/blocks/block.hpp"

namespace aerotune {

class NotchBlock final : public Block {
 public:
  static constexpr const char* kType = "notch";
  // Parameters in order (all fixed by default; the reference roll notch):
  //   wz = 11.880 rad/s (0 < wz < pi/Ts), zz = 0.2241 (>= 0),
  //   wp = 30 rad/s (> 0), zp = 1 (> 0).
  // centre_width_depth: fc = 20 Hz, width = 10 Hz, depth = -20 dB (fixed).
  static std::vector<Parameter> default_parameters(bool centre_form = false);
  static const std::vector<BlockOptionInfo>& option_info();
  static bool centre_form_of(const BlockOptions& options);

  NotchBlock(std::string name, double sample_time,
             std::vector<Parameter> parameters = default_parameters(),
             const BlockOptions& options = {});
  OptionValues option_values() const override;

  std::string type() const override { return kType; }
  std::unique_ptr<Block> clone() const override { return std::make_unique<NotchBlock>(*this); }

  // The continuous design N(s) at the current parameters (states n1, n2),
  // of the poles_zeros form.
  StateSpace continuous() const;

 protected:
  StateSpace build(std::vector<RealizationDerivative>& derivatives) const override;

 private:
  StateSpace build_centre(std::vector<RealizationDerivative>& derivatives) const;
  bool centre_ = false;
};

}  // namespace aerotune
