#include "aerotune/blocks/factory.hpp"

#include <fmt/format.h>

#include <functional>
#include <set>

#include "aerotune/blocks/command_filter.hpp"
#include "aerotune/blocks/delay.hpp"
#include "aerotune/blocks/feedforward.hpp"
#include "aerotune/blocks/gain.hpp"
#include "aerotune/blocks/integrator.hpp"
#include "aerotune/blocks/lag.hpp"
#include "aerotune/blocks/notch.hpp"
#include "aerotune/blocks/pi.hpp"
#include "aerotune/blocks/pid.hpp"
#include "aerotune/blocks/plant.hpp"
#include "aerotune/blocks/saturation.hpp"
#include "aerotune/blocks/sum.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune {

namespace {

using Maker = std::function<std::unique_ptr<Block>(const BlockSpec&, std::vector<Parameter>)>;

struct Entry {
  BlockTypeInfo info;
  Maker make;
  bool tunable_allowed = true;  // saturation limits are invisible to linear analysis
};

std::vector<std::string> names_of(const Channels& channels) { return channel_names(channels); }

template <typename T>
Maker simple_maker() {
  return [](const BlockSpec& spec, std::vector<Parameter> parameters) -> std::unique_ptr<Block> {
    return std::make_unique<T>(spec.name, spec.sample_time, std::move(parameters));
  };
}

const std::vector<Entry>& registry() {
  static const std::vector<Entry> entries = [] {
    std::vector<Entry> e;
    e.push_back({{GainBlock::kType, "out = k in", {"in"}, {"out"},
                  GainBlock::default_parameters()},
                 simple_maker<GainBlock>()});
    e.push_back({{SumBlock::kType,
                  "out = sum of sign_i in_i (signs +1/-1; input names given, default in1, in2, ...)",
                  {"in1", "in2", "..."},
                  {"out"},
                  {}},
                 [](const BlockSpec& spec, std::vector<Parameter>) -> std::unique_ptr<Block> {
                   std::vector<double> signs = spec.signs;
                   if (signs.empty()) signs.assign(spec.input_names.size(), 1.0);
                   return std::make_unique<SumBlock>(spec.name, spec.sample_time, signs,
                                                     spec.input_names);
                 }});
    e.push_back({{IntegratorBlock::kType,
                  "Ts/(z-1): x[k+1] = x[k] + Ts in[k], out = x (sum of the samples before this)",
                  {"in"},
                  {"out"},
                  {}},
                 [](const BlockSpec& spec, std::vector<Parameter>) -> std::unique_ptr<Block> {
                   return std::make_unique<IntegratorBlock>(spec.name, spec.sample_time);
                 }});
    e.push_back({{DelayBlock::kType, "unit delay z^-1", {"in"}, {"out"}, {}},
                 [](const BlockSpec& spec, std::vector<Parameter>) -> std::unique_ptr<Block> {
                   return std::make_unique<DelayBlock>(spec.name, spec.sample_time);
                 }});
    e.push_back({{PidBlock::kType,
                  "u = kP e_angle + kI Ts/(z-1) e_angle + kD e_rate; integrator in actuator "
                  "units with back-calculation xI += Ts (kI e_angle + kaw aw)",
                  names_of(PidBlock::default_inputs()), names_of(PidBlock::default_outputs()),
                  PidBlock::default_parameters()},
                 simple_maker<PidBlock>()});
    e.push_back({{PiBlock::kType,
                  "u = kP e + kI Ts/(z-1) e; back-calculation xI += Ts (kI e + kaw aw)",
                  names_of(PiBlock::default_inputs()), names_of(PiBlock::default_outputs()),
                  PiBlock::default_parameters()},
                 simple_maker<PiBlock>()});
    e.push_back({{FeedforwardBlock::kType, "FF(z) = c (z - a)/(z - b)", {"in"}, {"out"},
                  FeedforwardBlock::default_parameters()},
                 simple_maker<FeedforwardBlock>()});
    e.push_back({{CommandFilterBlock::kType,
                  "w^2/(s^2 + 2 zeta w s + w^2), w = 2 pi wn, ZOH; outputs the filtered command "
                  "and its rate",
                  names_of(CommandFilterBlock::default_inputs()),
                  names_of(CommandFilterBlock::default_outputs()),
                  CommandFilterBlock::default_parameters()},
                 simple_maker<CommandFilterBlock>()});
    e.push_back({{NotchBlock::kType,
                  "(wp^2/wz^2)(s^2 + 2 zz wz s + wz^2)/(s^2 + 2 zp wp s + wp^2), Tustin "
                  "pre-warped at wz",
                  {"in"},
                  {"out"},
                  NotchBlock::default_parameters()},
                 simple_maker<NotchBlock>()});
    e.push_back({{LagBlock::kType, "1/(tau s + 1), ZOH", {"in"}, {"out"},
                  LagBlock::default_parameters()},
                 simple_maker<LagBlock>()});
    e.push_back({{SaturationBlock::kType,
                  "out = clamp(in, lower, upper), excess = out - in in simulation; identity "
                  "(out = in, excess = 0) in linear analysis",
                  {"in"}, names_of(SaturationBlock::default_outputs()),
                  SaturationBlock::default_parameters()},
                 simple_maker<SaturationBlock>(), false});
    e.push_back({{PlantBlock::kType,
                  "a model: continuous -> ZOH at the controller Ts; discrete at that Ts as is",
                  {"<model inputs>"},
                  {"<model outputs>"},
                  {}},
                 [](const BlockSpec& spec, std::vector<Parameter>) -> std::unique_ptr<Block> {
                   return std::make_unique<PlantBlock>(spec.name, spec.sample_time, *spec.model);
                 }});
    return e;
  }();
  return entries;
}

const Entry& find_entry(const std::string& type, const std::string& context);

std::string with_location(const std::string& location, const std::string& message) {
  return location.empty() ? message : location + ": " + message;
}

const Entry& find_entry(const std::string& type, const std::string& context) {
  for (const auto& e : registry()) {
    if (e.info.type == type) return e;
  }
  const auto names = block_type_names();
  throw InputError(with_location(
      context, fmt::format("unknown block type '{}'{}; known types: {}", type,
                           did_you_mean(type, names), fmt::join(names, ", "))));
}

}  // namespace

const std::vector<BlockTypeInfo>& block_types() {
  static const std::vector<BlockTypeInfo> types = [] {
    std::vector<BlockTypeInfo> t;
    for (const auto& e : registry()) t.push_back(e.info);
    return t;
  }();
  return types;
}

std::vector<std::string> block_type_names() {
  std::vector<std::string> names;
  for (const auto& e : registry()) names.push_back(e.info.type);
  return names;
}

const BlockTypeInfo& block_type(const std::string& type) { return find_entry(type, "").info; }

std::unique_ptr<Block> make_block(const BlockSpec& spec) {
  const Entry& entry = find_entry(spec.type, spec.location);
  const std::string& type = entry.info.type;
  auto fail = [&](const std::string& context, const std::string& message) {
    throw InputError(with_location(
        context.empty() ? spec.location : context,
        fmt::format("block '{}' ({}): {}", spec.name, type, message)));
  };
  if (spec.name.empty()) fail("", "the block needs a name");
  if (type != SumBlock::kType && (!spec.signs.empty() || !spec.input_names.empty())) {
    fail("", "signs and input names apply to sum blocks only");
  }
  if (type == PlantBlock::kType && !spec.model) fail("", "a plant block needs a model");
  if (type != PlantBlock::kType && spec.model) fail("", "only plant blocks take a model");

  // Values first, so the block is built once with all of them (a pair like
  // lower/upper is only valid together).
  std::vector<Parameter> parameters = entry.info.parameters;
  std::vector<std::string> names;
  for (const auto& p : parameters) names.push_back(p.name);
  std::vector<int> index_of(spec.parameters.size(), -1);
  std::set<std::string> seen;
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    const ParameterOverride& o = spec.parameters[k];
    int index = -1;
    for (std::size_t i = 0; i < parameters.size(); ++i) {
      if (parameters[i].name == o.name) index = static_cast<int>(i);
    }
    if (index < 0) {
      fail(o.location,
           names.empty()
               ? fmt::format("has no parameters, got '{}'", o.name)
               : fmt::format("unknown parameter '{}'{}; known: {}", o.name,
                             did_you_mean(o.name, names), fmt::join(names, ", ")));
    }
    if (!seen.insert(o.name).second) fail(o.location, fmt::format("parameter '{}' given twice", o.name));
    Parameter& p = parameters[index];
    if (!o.unit.empty() && o.unit != p.unit) {
      fail(o.location, fmt::format("parameter '{}' is in {}, not '{}'", o.name,
                                  p.unit.empty() ? std::string("no unit (dimensionless)")
                                                 : "'" + p.unit + "'",
                                  o.unit));
    }
    if (o.value) {
      if (!std::isfinite(*o.value)) {
        fail(o.location, fmt::format("parameter '{}' = {} is not finite", o.name, *o.value));
      }
      p.value = *o.value;
    }
    if (o.tunable.value_or(false) && !entry.tunable_allowed) {
      fail(o.location, fmt::format("parameter '{}' cannot be tunable (linear analysis does not "
                                  "see it)",
                                  o.name));
    }
    const bool tunable = o.tunable.value_or(p.tunable);
    if (!tunable && (o.lower || o.upper)) {
      fail(o.location, fmt::format("bounds of '{}' apply only when it is tunable", o.name));
    }
    index_of[k] = index;
  }

  std::unique_ptr<Block> block;
  try {
    block = entry.make(spec, std::move(parameters));
  } catch (const InputError& e) {
    throw InputError(with_location(spec.location, e.what()));
  }
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    const ParameterOverride& o = spec.parameters[k];
    if (!o.tunable && !o.lower && !o.upper) continue;
    const Parameter& p = block->parameters()[index_of[k]];
    try {
      block->set_tunable(index_of[k], o.tunable.value_or(p.tunable), o.lower.value_or(p.lower),
                         o.upper.value_or(p.upper));
    } catch (const InputError& e) {
      throw InputError(with_location(o.location.empty() ? spec.location : o.location, e.what()));
    }
  }
  // A default-tunable parameter whose start value moved outside its default
  // bounds (e.g. feedforward b = 1.2) is caught here too.
  for (int i = 0; i < block->num_parameters(); ++i) {
    const Parameter& p = block->parameters()[i];
    if (p.tunable && !(p.lower <= p.value && p.value <= p.upper)) {
      fail("", fmt::format("start value of {} = {} is outside its bounds [{}, {}]", p.name,
                           p.value, p.lower, p.upper));
    }
  }
  return block;
}

}  // namespace aerotune
