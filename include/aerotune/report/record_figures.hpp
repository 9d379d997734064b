// Report figures from the engine's own records, read through the one CSV
// reader (io/csv_table.hpp); every error is InputError "file:line: ...".
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "aerotune/architecture/architecture.hpp"

namespace aerotune {

// `aerotune sweep -o` CSV: per axis the command-filter wn against the
// achieved t90 (per model, and the filter's own), the peak actuator
// fraction and the worst hard goal's value, the highest good wn (the stop)
// marked. Needs the columns axis, phase, wn_hz, t90_ref_s, t90_s_<model>
// for every model of `architecture`, worst_goal, worst_value,
// peak_actuator, ok, stopped_by. `index` numbers the figure id ("sweep-<index>").
nlohmann::ordered_json sweep_figure(const std::string& path, const Architecture& architecture, int index);

// `aerotune simulate -o` CSV: per axis the command, the reference, the
// controlled variable, and the actuator command before and after the
// saturation against time. Needs t and, for at least one axis, its
// controlled variable.
nlohmann::ordered_json simulation_figure(const std::string& path, const Architecture& architecture,
                                         int index);

// `aerotune fsf -o` CSV (t,step,lower,upper[,designed]): the step response
// estimated from relay data with its +-2 sigma band, beside the designed one.
nlohmann::ordered_json fsf_figure(const std::string& path, int index);

}  // namespace aerotune
