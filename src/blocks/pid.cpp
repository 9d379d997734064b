#include "aerotune/blocks/pid.hpp"

#include "blocks/integrating_controller.hpp"
#include "blocks/parameter_list.hpp"

namespace aerotune {

namespace {
enum { kKp, kKi, kKd, kKaw };
}  // namespace

std::vector<Parameter> PidBlock::default_parameters() {
  return {
      {"kP", 0.0, true, -1e300, 1e300, "", "proportional gain on e_angle"},
      {"kI", 0.0, true, -1e300, 1e300, "1/s", "integral gain on e_angle: kI Ts/(z-1)"},
      {"kD", 0.0, true, -1e300, 1e300, "s", "gain on the rate error e_rate"},
      {"kaw", 10.0, false, -1e300, 1e300, "1/s",
       "back-calculation anti-windup gain on aw (1/tracking time constant)"},
  };
}

Channels PidBlock::default_inputs() { return {{"e_angle", ""}, {"e_rate", ""}, {"aw", ""}}; }
Channels PidBlock::default_outputs() { return {{"u", ""}}; }

PidBlock::PidBlock(std::string name, double sample_time, std::vector<Parameter> parameters)
    : Block(std::move(name), sample_time, default_inputs(), default_outputs(),
            blocks_detail::checked_parameters(std::move(parameters), default_parameters(),
                                              kType)) {
  rebuild();
}

StateSpace PidBlock::build(std::vector<RealizationDerivative>& derivatives) const {
  blocks_detail::IntegratingGains g;
  g.kp = value(kKp);
  g.ki = value(kKi);
  g.kaw = value(kKaw);
  g.has_rate = true;
  g.kd = value(kKd);
  g.kp_index = kKp;
  g.ki_index = kKi;
  g.kd_index = kKd;
  g.kaw_index = kKaw;
  const std::string problem = blocks_detail::antiwindup_problem(g.kaw, sample_time());
  require(problem.empty(), problem);
  return blocks_detail::integrating_controller(g, sample_time(), inputs(), outputs(), derivatives);
}

}  // namespace aerotune
