// Every goal kind's configuration as one type, and one factory for all:
// the spec layer parses each YAML goal entry into the matching config.
//
//   kind                   config                           default hard
//   margins                MarginsGoalConfig                yes
//   sensitivity            SensitivityGoalConfig            yes
//   gain                   GainGoalConfig                   yes
//   feedforward_authority  FeedforwardAuthorityGoalConfig   yes
//   step_tracking          StepTrackingGoalConfig           no (soft)
//   poles                  PolesGoalConfig                  yes
//   stability              StabilityGoalConfig              yes (implicit: always add one)
//   controller_poles       ControllerPolesGoalConfig        yes
//   actuator_use           ActuatorUseGoalConfig            yes
//   overshoot              OvershootGoalConfig              yes
//   variance               VarianceGoalConfig               yes
//   rejection              RejectionGoalConfig              yes
//   tracking               TrackingGoalConfig               no (soft)
//   min_loop_gain          MinLoopGainGoalConfig            yes
//   max_loop_gain          MaxLoopGainGoalConfig            yes
//   loop_shape             LoopShapeGoalConfig              yes
#pragma once

#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "aerotune/goals/actuator_use_goal.hpp"
#include "aerotune/goals/controller_poles_goal.hpp"
#include "aerotune/goals/feedforward_authority_goal.hpp"
#include "aerotune/goals/gain_goal.hpp"
#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/loop_gain_goal.hpp"
#include "aerotune/goals/margins_goal.hpp"
#include "aerotune/goals/overshoot_goal.hpp"
#include "aerotune/goals/poles_goal.hpp"
#include "aerotune/goals/rejection_goal.hpp"
#include "aerotune/goals/sensitivity_goal.hpp"
#include "aerotune/goals/stability_goal.hpp"
#include "aerotune/goals/step_tracking_goal.hpp"
#include "aerotune/goals/tracking_goal.hpp"
#include "aerotune/goals/variance_goal.hpp"

namespace aerotune {

using GoalConfig =
    std::variant<MarginsGoalConfig, SensitivityGoalConfig, GainGoalConfig,
                 FeedforwardAuthorityGoalConfig, StepTrackingGoalConfig, PolesGoalConfig,
                 StabilityGoalConfig, ControllerPolesGoalConfig, ActuatorUseGoalConfig,
                 OvershootGoalConfig, VarianceGoalConfig, RejectionGoalConfig,
                 TrackingGoalConfig, MinLoopGainGoalConfig, MaxLoopGainGoalConfig,
                 LoopShapeGoalConfig>;

// The kind names, in the variant's order.
const std::vector<std::string>& goal_kinds();
// One line per kind, in goal_kinds() order: what it bounds (`aerotune goals`).
const std::vector<std::string>& goal_kind_summaries();
// The kind name of a config ("margins", ...).
std::string goal_kind(const GoalConfig& config);
// A default config of the named kind; InputError with did-you-mean otherwise.
GoalConfig default_goal_config(const std::string& kind, const std::string& context = "");

// Builds the goal; throws InputError (prefixed with the config's context)
// for names the architecture does not know or invalid settings.
std::unique_ptr<Goal> make_goal(const GoalConfig& config, const Architecture& architecture);

}  // namespace aerotune
