// The goal table (text and JSON) shared by `tune` and `analyze`; the values
// come from evaluate_spec_goals (spec/tuning_spec.hpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/tune/tune.hpp"
#include "cli/format.hpp"

namespace aerotune::cli {

// Adds "goals": [{"name", "kind", "model", "hard", "value", "met", "where",
// "frequency_hz", "notes"}], "soft", "hard", "feasible" to `j`. A value that
// is not finite is null with a note; soft/hard are null without such goals.
void add_goals_json(const GoalEvaluation& e, Json& j);

// A table: goal, kind, model, hard/soft, value, pass/fail, where.
std::string goals_table(const GoalEvaluation& e);

}  // namespace aerotune::cli
