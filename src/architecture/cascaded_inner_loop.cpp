#include "aerotune/architecture/cascaded_inner_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune {

namespace {

// Default bounds of the tunable gains: positive feedback gains (the axis
// sign carries the direction), a stable feedforward pole.
struct DefaultTunable {
  const char* name;
  double start;
  double lower;
  double upper;
};

class DiagramBuilder {
 public:
  DiagramBuilder(Diagram& diagram, double ts) : diagram_(diagram), ts_(ts) {}

  void add(const std::string& type, const std::string& name, const std::string& group,
           std::vector<std::string> ins, std::vector<std::string> outs,
           std::vector<ParameterOverride> params = {}, std::vector<double> signs = {},
           const std::string& context = "") {
    BlockSpec spec;
    spec.type = type;
    spec.name = name;
    spec.sample_time = ts_;
    spec.parameters = std::move(params);
    spec.signs = std::move(signs);
    spec.location = context;
    diagram_.blocks.push_back({make_block(spec), std::move(ins), std::move(outs), group});
  }

 private:
  Diagram& diagram_;
  double ts_;
};

ParameterOverride fixed(const std::string& name, double value) {
  ParameterOverride o;
  o.name = name;
  o.value = value;
  o.tunable = false;
  return o;
}

ParameterOverride tunable(const DefaultTunable& d) {
  ParameterOverride o;
  o.name = d.name;
  o.value = d.start;
  o.tunable = true;
  o.lower = d.lower;
  o.upper = d.upper;
  return o;
}

// The axis's overrides for the parameters of one block (by local name).
std::vector<ParameterOverride> for_block(const CascadedAxis& axis,
                                         std::vector<ParameterOverride> defaults,
                                         const std::vector<std::string>& names,
                                         std::vector<bool>& used) {
  for (std::size_t k = 0; k < axis.parameters.size(); ++k) {
    const ParameterOverride& o = axis.parameters[k];
    bool mine = false;
    for (const auto& n : names) mine = mine || (n == o.name);
    if (!mine) continue;
    used[k] = true;
    bool merged = false;
    for (auto& d : defaults) {
      if (d.name != o.name) continue;
      if (o.value) d.value = o.value;
      if (o.tunable) {
        d.tunable = o.tunable;
        // A gain the spec fixes drops the template's default bounds (bounds
        // given with it are still an error, reported by the block).
        if (!*o.tunable) d.lower = d.upper = std::nullopt;
      }
      if (o.lower) d.lower = o.lower;
      if (o.upper) d.upper = o.upper;
      if (!o.unit.empty()) d.unit = o.unit;
      d.location = o.location;
      merged = true;
    }
    if (!merged) defaults.push_back(o);
  }
  return defaults;
}

}  // namespace

Diagram expand_cascaded_inner_loop(const CascadedInnerLoopSpec& spec) {
  Diagram d;
  d.sample_time = spec.sample_time;
  if (!(spec.sample_time > 0.0)) {
    throw InputError(fmt::format("cascaded-inner-loop: sample_time must be > 0 (got {})",
                                 spec.sample_time));
  }
  if (!(spec.actuator_lower < spec.actuator_upper)) {
    throw InputError("cascaded-inner-loop: actuator range needs lower < upper");
  }
  if (spec.axes.empty()) throw InputError("cascaded-inner-loop: the axis table is empty");
  DiagramBuilder build(d, spec.sample_time);
  std::set<std::string> names, actuators;
  std::vector<std::string> outputs;  // plant outputs read, in order of first use
  const auto read_output = [&](const std::string& name) {
    if (std::find(outputs.begin(), outputs.end(), name) == outputs.end()) outputs.push_back(name);
  };

  for (const CascadedAxis& axis : spec.axes) {
    const std::string where = axis.location.empty() ? "axis '" + axis.name + "'" : axis.location;
    if (axis.name.empty()) throw InputError(where + ": axis needs a name");
    if (!names.insert(axis.name).second) {
      throw InputError(fmt::format("{}: axis '{}' appears twice", where, axis.name));
    }
    if (axis.sign != 1.0 && axis.sign != -1.0) {
      throw InputError(fmt::format("{}: sign must be +1 or -1 (got {})", where, axis.sign));
    }
    if (axis.actuator.empty()) throw InputError(where + ": axis needs an actuator (plant input)");
    if (!actuators.insert(axis.actuator).second) {
      throw InputError(fmt::format("{}: actuator '{}' is driven by two axes", where, axis.actuator));
    }
    if (axis.rate.empty()) throw InputError(where + ": axis needs a rate output");
    const bool attitude = !axis.angle.empty();
    const std::string p = axis.name + ".";
    std::vector<bool> used(axis.parameters.size(), false);

    d.inputs.push_back(p + "cmd");
    const bool tc = attitude && axis.turn_coordination;
    if (tc) d.inputs.push_back(p + "w_tc");

    // Command filter (fixed during a tune; the sweep moves wn).
    build.add("command_filter", p + "cf", axis.name, {p + "cmd"},
              {p + "ref", attitude ? p + "rate_ref_cf" : std::string()},
              for_block(axis, {fixed("wn", axis.wn_hz), fixed("zeta", axis.zeta)}, {"wn", "zeta"},
                        used),
              {}, axis.location);
    std::string rate_ref = p + "ref";
    if (attitude) {
      rate_ref = p + "rate_ref";
      if (tc) {
        build.add("sum", p + "tc", "", {p + "rate_ref_cf", p + "w_tc"}, {rate_ref}, {}, {1, 1});
      } else {
        build.add("gain", p + "rate_pass", "", {p + "rate_ref_cf"}, {rate_ref}, {fixed("k", 1.0)});
      }
      build.add("sum", p + "e_angle", "", {p + "ref", axis.angle}, {p + "e_angle"}, {}, {1, -1});
      build.add("sum", p + "e_rate", "", {rate_ref, axis.rate}, {p + "e_rate"}, {}, {1, -1});
      build.add("pid", p + "pid", axis.name, {p + "e_angle", p + "e_rate", p + "aw"}, {p + "u_fb"},
                for_block(axis,
                          {tunable({"kP", 0.1, 0.0, 10.0}), tunable({"kI", 0.05, 0.0, 10.0}),
                           tunable({"kD", 0.05, 0.0, 5.0}), fixed("kaw", spec.antiwindup_gain)},
                          {"kP", "kI", "kD", "kaw"}, used),
                {}, axis.location);
      read_output(axis.angle);
    } else {
      build.add("sum", p + "e", "", {p + "ref", axis.rate}, {p + "e"}, {}, {1, -1});
      build.add("pi", p + "pi", axis.name, {p + "e", p + "aw"}, {p + "u_fb"},
                for_block(axis,
                          {tunable({"kP", 0.1, 0.0, 10.0}), tunable({"kI", 0.05, 0.0, 10.0}),
                           fixed("kaw", spec.antiwindup_gain)},
                          {"kP", "kI", "kaw"}, used),
                {}, axis.location);
    }
    read_output(axis.rate);
    build.add("feedforward", p + "ff", axis.name, {rate_ref}, {p + "u_ff"},
              for_block(axis,
                        {tunable({"a", 0.0, -0.99, 0.99}), tunable({"b", 0.0, -0.99, 0.99}),
                         tunable({"c", 0.0, -10.0, 10.0})},
                        {"a", "b", "c"}, used),
              {}, axis.location);
    build.add("sum", p + "u_sum", "", {p + "u_fb", p + "u_ff"}, {p + "u_c"}, {}, {1, 1});
    std::string before_sign = p + "u_c";
    if (axis.notch) {
      const NotchSettings& n = *axis.notch;
      build.add("notch", p + "notch", axis.name, {p + "u_c"}, {p + "u_notch"},
                for_block(axis,
                          {fixed("wz", n.wz_rad_s), fixed("zz", n.zz), fixed("wp", n.wp_rad_s),
                           fixed("zp", n.zp)},
                          {"wz", "zz", "wp", "zp"}, used),
                {}, axis.location);
      before_sign = p + "u_notch";
    }
    build.add("gain", p + "sign", "", {before_sign}, {p + "u_cmd"}, {fixed("k", axis.sign)});
    build.add("saturation", p + "sat", "", {p + "u_cmd"}, {axis.actuator, p + "u_excess"},
              {fixed("lower", spec.actuator_lower), fixed("upper", spec.actuator_upper)});
    // Excess back to controller units for the integrator's back-calculation.
    build.add("gain", p + "aw_sign", "", {p + "u_excess"}, {p + "aw"}, {fixed("k", axis.sign)});

    for (std::size_t k = 0; k < used.size(); ++k) {
      if (used[k]) continue;
      const ParameterOverride& o = axis.parameters[k];
      std::vector<std::string> known = {"wn", "zeta", "a", "b", "c"};
      for (const char* n : attitude ? std::vector<const char*>{"kP", "kI", "kD", "kaw"}
                                    : std::vector<const char*>{"kP", "kI", "kaw"}) {
        known.push_back(n);
      }
      if (axis.notch) {
        for (const char* n : {"wz", "zz", "wp", "zp"}) known.push_back(n);
      }
      throw InputError(fmt::format("{}: axis '{}' has no parameter '{}'{}",
                                   o.location.empty() ? where : o.location, axis.name, o.name,
                                   did_you_mean(o.name, known)));
    }

    d.plant_inputs.push_back(axis.actuator);
    d.analysis_points.push_back(axis.actuator);
    AxisSpec loop;
    loop.name = axis.name;
    loop.command = p + "cmd";
    loop.controlled = attitude ? axis.angle : axis.rate;
    loop.reference = p + "ref";
    loop.actuator = axis.actuator;
    loop.feedforward_output = p + "u_ff";
    loop.feedforward_input = rate_ref;
    loop.sign = axis.sign;
    loop.command_filter = p + "cf";
    d.axes.push_back(loop);
  }
  d.plant_outputs = outputs;
  return d;
}

}  // namespace aerotune
