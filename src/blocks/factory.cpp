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
#include "aerotune/blocks/lead_lag.hpp"
#include "aerotune/blocks/low_pass.hpp"
#include "aerotune/blocks/matrix_gain.hpp"
#include "aerotune/blocks/notch.hpp"
#include "aerotune/blocks/pi.hpp"
#include "aerotune/blocks/pid.hpp"
#include "aerotune/blocks/plant.hpp"
#include "aerotune/blocks/saturation.hpp"
#include "aerotune/blocks/sum.hpp"
#include "aerotune/blocks/tunable_ss.hpp"
#include "aerotune/blocks/tunable_tf.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune {

namespace {

using Maker = std::function<std::unique_ptr<Block>(const BlockSpec&, std::vector<Parameter>)>;
// A block whose parameter list depends on its options.
using OptionMaker = std::function<std::unique_ptr<Block>(const BlockSpec&, const BlockOptions&,
                                                         std::vector<Parameter>)>;
using ParametersFor = std::function<std::vector<Parameter>(const BlockOptions&)>;

struct Entry {
  BlockTypeInfo info;
  Maker make;
  bool tunable_allowed = true;  // saturation limits are invisible to linear analysis
  // Blocks with options: the parameter defaults for the options, and the maker.
  ParametersFor parameters_for = {};
  OptionMaker make_with_options = {};
};

// A block type with options: T(name, ts, parameters, options).
template <typename T>
Entry option_entry(BlockTypeInfo info, ParametersFor parameters_for) {
  Entry e;
  e.info = std::move(info);
  e.parameters_for = std::move(parameters_for);
  e.make_with_options = [](const BlockSpec& spec, const BlockOptions& options,
                           std::vector<Parameter> parameters) -> std::unique_ptr<Block> {
    return std::make_unique<T>(spec.name, spec.sample_time, std::move(parameters), options);
  };
  return e;
}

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
    {
      Entry pid;
      pid.info = {PidBlock::kType,
                  "PID with anti-windup: u = kP e_angle + kI F(z) e_angle + kD L(z) e_rate (form "
                  "errors), or kP (b r - y) + kI F(z)(r - y) + kD D(z)(c r - y) (form two_dof)",
                  names_of(PidBlock::default_inputs()), names_of(PidBlock::default_outputs()),
                  PidBlock::default_parameters(), PidOptions::info(),
                  "form errors (default): inputs e_angle, e_rate, aw\n"
                  "  u = kP e_angle + kI F_I(z) e_angle + kD L(z) e_rate\n"
                  "  L = 1 without a derivative filter, else 1/(Tf s + 1) as F_D/(Tf + F_D)\n"
                  "form two_dof: inputs r, y, aw\n"
                  "  u = kP (b r - y) + kI F_I(z) (r - y) + kD D(z) (c r - y)\n"
                  "  D(z) = 1/(Tf + F_D(z)), the discrete s/(Tf s + 1); derivative_on: "
                  "measurement is c = 0\n"
                  "F(z) = Ts (alpha z + 1 - alpha)/(z - 1): forward Euler alpha = 0, backward "
                  "Euler 1, Tustin 1/2\n"
                  "integrator state in actuator units, back-calculation from aw = u_sat - u:\n"
                  "  xI[k+1] = xI[k] + Ts (kI e[k] + kaw aw[k]),  u[k] = xI[k] + kI Ts alpha_I e[k] + ...\n"
                  "states xI (and xD with a filter or in two_dof); exported as x = A x + B u, "
                  "y = C x + D u"};
      pid.parameters_for = [](const BlockOptions& o) {
        return PidBlock::default_parameters(PidOptions::parse(o));
      };
      pid.make_with_options = [](const BlockSpec& spec, const BlockOptions& o,
                                 std::vector<Parameter> parameters) -> std::unique_ptr<Block> {
        return std::make_unique<PidBlock>(spec.name, spec.sample_time, std::move(parameters),
                                          PidOptions::parse(o));
      };
      e.push_back(std::move(pid));
    }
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
    e.push_back(option_entry<NotchBlock>(
        {NotchBlock::kType,
         "notch (wp^2/wz^2)(s^2 + 2 zz wz s + wz^2)/(s^2 + 2 zp wp s + wp^2), or by centre, width "
         "and depth; Tustin pre-warped at the zero frequency",
         {"in"},
         {"out"},
         NotchBlock::default_parameters(),
         NotchBlock::option_info(),
         "form poles_zeros (default): N(s) = (wp^2/wz^2)(s^2 + 2 zz wz s + wz^2)/(s^2 + 2 zp wp s "
         "+ wp^2)\n"
         "form centre_width_depth: N(s) = (s^2 + 2 zz w0 s + w0^2)/(s^2 + 2 zp w0 s + w0^2),\n"
         "  w0 = 2 pi fc, zp = width/(2 fc), zz = zp 10^(depth/20)\n"
         "Tustin s = k (z - 1)/(z + 1), k = w/tan(w Ts/2) at w = wz (w0): the discrete gain at "
         "the notch frequency is the continuous one; states n1, n2"},
        [](const BlockOptions& o) {
          return NotchBlock::default_parameters(NotchBlock::centre_form_of(o));
        }));
    e.push_back({{LagBlock::kType, "1/(tau s + 1), ZOH", {"in"}, {"out"},
                  LagBlock::default_parameters()},
                 simple_maker<LagBlock>()});
    e.push_back(option_entry<LeadLagBlock>(
        {LeadLagBlock::kType, "lead-lag k (s/wz + 1)/(s/wp + 1), wz = 2 pi fz, wp = 2 pi fp",
         {"in"}, {"out"}, LeadLagBlock::default_parameters(), LeadLagBlock::option_info(),
         "C(s) = k (s/wz + 1)/(s/wp + 1) = k (wp/wz)[1 + (wz - wp)/(s + wp)]: a lead for fz < fp\n"
         "Tustin pre-warped at sqrt(wz wp), the frequency of the phase extreme (default), or "
         "ZOH; one state x"},
        [](const BlockOptions&) { return LeadLagBlock::default_parameters(); }));
    e.push_back(option_entry<LowPassBlock>(
        {LowPassBlock::kType,
         "low-pass wc/(s + wc) or wc^2/(s^2 + 2 zeta wc s + wc^2), wc = 2 pi fc",
         {"in"}, {"out"}, LowPassBlock::default_parameters(), LowPassBlock::option_info(),
         "order 1: wc/(s + wc); order 2 (default): wc^2/(s^2 + 2 zeta wc s + wc^2)\n"
         "Tustin pre-warped at wc (default: exact gain at fc, the biquad of flight-controller "
         "gyro filters) or ZOH (exact for a held input); states x (, x_rate)"},
        [](const BlockOptions& o) {
          return LowPassBlock::default_parameters(LowPassBlock::order_of(o));
        }));
    e.push_back(option_entry<MatrixGainBlock>(
        {MatrixGainBlock::kType, "out = K in, K an outputs x inputs matrix of entries K<i>_<j>",
         {"in1"}, {"out1"}, MatrixGainBlock::default_parameters(),
         MatrixGainBlock::option_info(),
         "out_i = sum_j K<i>_<j> in_j; each entry tunable (default, start 0) or fixed; no states"},
        [](const BlockOptions& o) {
          const auto [ny, nu] = MatrixGainBlock::size_of(o);
          return MatrixGainBlock::default_parameters(ny, nu);
        }));
    e.push_back(option_entry<TunableTfBlock>(
        {TunableTfBlock::kType,
         "H(z) = (num0 z^m + ... + numm)/(z^n + den1 z^(n-1) + ... + denn), coefficients tunable",
         {"in"}, {"out"}, TunableTfBlock::default_parameters(), TunableTfBlock::option_info(),
         "discrete, monic denominator of order n, numerator of order m <= n\n"
         "start 0.5^n/(z - 0.5)^n; controllable canonical form, states x1..xn, poles the "
         "denominator's roots (keep them in a region with a controller_poles goal)"},
        [](const BlockOptions& o) {
          const auto [m, n] = TunableTfBlock::orders_of(o);
          return TunableTfBlock::default_parameters(m, n);
        }));
    e.push_back(option_entry<TunableSsBlock>(
        {TunableSsBlock::kType,
         "x[k+1] = A x + B in, out = C x + D in, every entry tunable (A full or tridiagonal)",
         {"in1"}, {"out1"}, TunableSsBlock::default_parameters(),
         TunableSsBlock::option_info(),
         "discrete state space of fixed order; parameters A<i>_<j>, B<i>_<j>, C<i>_<j>, "
         "D<i>_<j>\n"
         "start A = 0.5 I, B = [I 0], C = 0, D = 0; structure tridiagonal keeps |i - j| <= 1 in "
         "A; feedthrough false fixes D = 0"},
        [](const BlockOptions& o) {
          return TunableSsBlock::default_parameters(TunableSsShape::parse(o));
        }));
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
    // The references of the blocks without options.
    const std::vector<std::pair<const char*, const char*>> references = {
        {GainBlock::kType, "out[k] = k in[k]; no states"},
        {SumBlock::kType, "out[k] = sum_i sign_i in_i[k]; no states, no parameters"},
        {IntegratorBlock::kType, "x[k+1] = x[k] + Ts in[k], out[k] = x[k]: Ts/(z - 1), forward Euler"},
        {DelayBlock::kType, "x[k+1] = in[k], out[k] = x[k]: z^-1"},
        {PiBlock::kType,
         "u = kP e + kI Ts/(z - 1) e, integrator in actuator units:\n"
         "  xI[k+1] = xI[k] + Ts (kI e[k] + kaw aw[k]),  u[k] = kP e[k] + xI[k]"},
        {FeedforwardBlock::kType,
         "FF(z) = c (z - a)/(z - b): x[k+1] = b x[k] + in[k], out = c (b - a) x[k] + c in[k]"},
        {CommandFilterBlock::kType,
         "CM(s) = w^2/(s^2 + 2 zeta w s + w^2), w = 2 pi wn, states ref and rate (ref' = rate),\n"
         "ZOH (exact for a held command); outputs ref and rate"},
        {LagBlock::kType, "1/(tau s + 1) by ZOH: x[k+1] = e^(-Ts/tau) x[k] + (1 - e^(-Ts/tau)) in[k], out = x"},
        {SaturationBlock::kType,
         "simulation and C: out = clamp(in, lower, upper), excess = out - in (feeds a pid's aw)\n"
         "linear analysis: out = in, excess = 0"},
        {PlantBlock::kType,
         "a model of the spec; continuous models are discretised at the controller Ts (ZOH or "
         "Tustin, plant_discretization), with computation_delay_samples whole-sample delays"},
    };
    for (auto& entry : e) {
      for (const auto& [type, text] : references) {
        if (entry.info.type == type) entry.info.reference = text;
      }
    }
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

  const BlockOptions options(spec.options, spec.name, type, spec.location);
  options.check(entry.info.options);
  // Values first, so the block is built once with all of them (a pair like
  // lower/upper is only valid together).
  std::vector<Parameter> parameters =
      entry.parameters_for ? entry.parameters_for(options) : entry.info.parameters;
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
    block = entry.make_with_options ? entry.make_with_options(spec, options, std::move(parameters))
                                    : entry.make(spec, std::move(parameters));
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
