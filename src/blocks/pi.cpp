#include "aerotune/blocks/pi.hpp"

#include "blocks/integrating_controller.hpp"
#include "blocks/parameter_list.hpp"

namespace aerotune {

namespace {
enum { kKp, kKi, kKaw };
}  // namespace

std::vector<Parameter> PiBlock::default_parameters() {
  return {
      {"kP", 0.0, true, -1e300, 1e300, "", "proportional gain on e"},
      {"kI", 0.0, true, -1e300, 1e300, "1/s", "integral gain on e: kI Ts/(z-1)"},
      {"kaw", 10.0, false, -1e300, 1e300, "1/s",
       "back-calculation anti-windup gain on aw (1/tracking time constant)"},
  };
}

Channels PiBlock::default_inputs() { return {{"e", ""}, {"aw", ""}}; }
Channels PiBlock::default_outputs() { return {{"u", ""}}; }

PiBlock::PiBlock(std::string name, double sample_time, std::vector<Parameter> parameters)
    : Block(std::move(name), sample_time, default_inputs(), default_outputs(),
            blocks_detail::checked_parameters(std::move(parameters), default_parameters(),
                                              kType)) {
  rebuild();
}

StateSpace PiBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  blocks_detail::IntegratingGains g;
  g.kp = value(kKp);
  g.ki = value(kKi);
  g.kaw = value(kKaw);
  g.kp_index = kKp;
  g.ki_index = kKi;
  g.kaw_index = kKaw;
  const std::string problem = blocks_detail::antiwindup_problem(g.kaw, sample_time());
  require(problem.empty(), problem);
  return blocks_detail::integrating_controller(g, sample_time(), inputs(), outputs(), derivatives);
}

}  // namespace aerotune
