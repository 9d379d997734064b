// The gain goal between signal vectors (gain_goal.hpp): private to src/goals.
#pragma once

#include <memory>

#include "aerotune/goals/gain_goal.hpp"

namespace aerotune::goals_detail {

std::unique_ptr<Goal> make_vector_gain_goal(const GainGoalConfig& config,
                                            const Architecture& architecture);

}  // namespace aerotune::goals_detail
