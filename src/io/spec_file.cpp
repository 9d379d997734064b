#include "aerotune/io/spec_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "aerotune/blocks/factory.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/io/text_file.hpp"

namespace aerotune {

using io::YamlNode;
using io::rethrow_located;

namespace {

ParameterOverride parse_parameter(const std::string& name, const YamlNode& node) {
  ParameterOverride o;
  o.name = name;
  o.location = node.where();
  // A bare number or `value:` fixes the parameter; `start:` tunes it.
  if (node.is_scalar()) {
    o.value = node.as_finite_double();
    o.tunable = false;
    return o;
  }
  node.check_keys({"value", "start", "tunable", "lower", "upper", "unit"});
  if (node.has("value") && node.has("start")) node.fail("give 'value' or 'start', not both");
  if (auto v = node.optional("value")) {
    o.value = v->as_finite_double();
    o.tunable = false;
  }
  if (auto v = node.optional("start")) {
    o.value = v->as_finite_double();
    o.tunable = true;
  }
  if (auto v = node.optional("tunable")) o.tunable = v->as_bool();
  if (auto v = node.optional("lower")) o.lower = v->as_double();
  if (auto v = node.optional("upper")) o.upper = v->as_double();
  o.unit = node.get_string("unit", "");
  return o;
}

std::vector<ParameterOverride> parse_parameters(const YamlNode& node) {
  node.expect_map();
  std::vector<ParameterOverride> out;
  for (const auto& [name, value] : node.entries()) out.push_back(parse_parameter(name, value));
  return out;
}

CascadedInnerLoopSpec parse_template(const YamlNode& arch,
                                     std::map<std::string, std::string>& locations) {
  arch.check_keys({"template", "sample_time", "plant_discretization", "computation_delay_samples",
                   "actuator_range", "antiwindup_gain", "axes"});
  CascadedInnerLoopSpec t;
  t.sample_time = arch.required("sample_time").as_finite_double();
  if (!(t.sample_time > 0)) arch.required("sample_time").fail("must be > 0 (seconds)");
  if (auto r = arch.optional("actuator_range")) {
    const auto v = r->as_finite_double_vector();
    if (v.size() != 2 || !(v[0] < v[1])) r->fail("expected [lower, upper] with lower < upper");
    t.actuator_lower = v[0];
    t.actuator_upper = v[1];
  }
  t.antiwindup_gain = arch.get_finite_double("antiwindup_gain", t.antiwindup_gain);
  const YamlNode axes = arch.required("axes");
  axes.expect_map();
  for (const auto& [name, a] : axes.entries()) {
    a.check_keys({"actuator", "sign", "angle", "rate", "wn_hz", "zeta", "notch",
                  "turn_coordination", "gains"});
    CascadedAxis axis;
    axis.name = name;
    axis.location = a.where();
    axis.actuator = a.required("actuator").as_string();
    locations.emplace(axis.actuator, a.required("actuator").where());
    for (const char* key : {"angle", "rate"}) {
      if (a.has(key)) locations.emplace(a.required(key).as_string(), a.required(key).where());
    }
    axis.sign = a.get_finite_double("sign", 1.0);
    if (axis.sign != 1.0 && axis.sign != -1.0) a.required("sign").fail("must be +1 or -1");
    axis.angle = a.get_string("angle", "");
    axis.rate = a.required("rate").as_string();
    axis.wn_hz = a.required("wn_hz").as_finite_double();
    axis.zeta = a.get_finite_double("zeta", 1.0);
    axis.turn_coordination = a.get_bool("turn_coordination", true);
    if (auto n = a.optional("notch")) {
      n->check_keys({"wz", "zz", "wp", "zp"});
      NotchSettings ns;
      ns.wz_rad_s = n->required("wz").as_finite_double();
      ns.zz = n->required("zz").as_finite_double();
      ns.wp_rad_s = n->get_finite_double("wp", ns.wp_rad_s);
      ns.zp = n->get_finite_double("zp", ns.zp);
      axis.notch = ns;
    }
    if (auto g = a.optional("gains")) axis.parameters = parse_parameters(*g);
    t.axes.push_back(std::move(axis));
  }
  return t;
}

// Signal list of a port binding: a list in port order, or a map port -> signal.
std::vector<std::string> parse_ports(const YamlNode& node, const Channels& ports,
                                     const char* what, bool allow_missing) {
  std::vector<std::string> out(ports.size());
  if (node.is_sequence()) {
    if (node.size() != ports.size()) {
      node.fail(fmt::format("{} {} given, the block has {} ({})", node.size(), what, ports.size(),
                            fmt::join(channel_names(ports), ", ")));
    }
    for (std::size_t i = 0; i < ports.size(); ++i) out[i] = node.at(i).as_string();
    return out;
  }
  node.expect_map();
  const auto names = channel_names(ports);
  // A vector port: `in: [a, b]` binds the numbered ports in1, in2.
  std::vector<std::string> keys = names;
  for (const auto& [key, value] : node.entries()) {
    if (!value.is_sequence() || std::find(names.begin(), names.end(), key) != names.end()) continue;
    if (std::find(names.begin(), names.end(), key + "1") == names.end()) continue;
    keys.push_back(key);
    for (std::size_t k = 0; k < value.size(); ++k) {
      const std::string port = key + std::to_string(k + 1);
      const auto it = std::find(names.begin(), names.end(), port);
      if (it == names.end()) {
        value.fail(fmt::format("{} signals given for the vector port '{}', the block has {} ({})",
                               value.size(), key, k, fmt::join(names, ", ")));
      }
      if (node.has(port)) value.fail(fmt::format("port '{}' is bound twice", port));
      out[it - names.begin()] = value.at(k).as_string();
    }
  }
  node.check_keys(keys);
  for (std::size_t i = 0; i < ports.size(); ++i) {
    if (node.has(names[i])) {
      out[i] = node.required(names[i]).as_string();
    } else if (out[i].empty() && !allow_missing) {
      node.fail(fmt::format("missing {} '{}'", what, names[i]));
    }
  }
  return out;
}

Diagram parse_explicit(const YamlNode& arch, std::map<std::string, std::string>& locations) {
  arch.check_keys({"sample_time", "plant_discretization", "computation_delay_samples", "inputs",
                   "plant", "analysis_points", "blocks", "axes", "loops"});
  Diagram d;
  d.sample_time = arch.required("sample_time").as_finite_double();
  if (!(d.sample_time > 0)) arch.required("sample_time").fail("must be > 0 (seconds)");
  if (auto n = arch.optional("inputs")) d.inputs = n->as_string_vector();
  const YamlNode plant = arch.required("plant");
  plant.check_keys({"inputs", "outputs"});
  d.plant_inputs = plant.required("inputs").as_string_vector();
  d.plant_outputs = plant.required("outputs").as_string_vector();
  for (const char* key : {"inputs", "outputs"}) {
    const YamlNode list = plant.required(key);
    for (std::size_t i = 0; i < list.size(); ++i) {
      locations.emplace(list.at(i).as_string(), list.at(i).where());
    }
  }
  if (auto n = arch.optional("analysis_points")) d.analysis_points = n->as_string_vector();
  for (const YamlNode& b : arch.required("blocks").elements()) {
    b.check_keys({"name", "type", "axis", "group", "options", "inputs", "outputs", "parameters"});
    BlockSpec spec;
    spec.name = b.required("name").as_string();
    spec.type = b.required("type").as_string();
    spec.sample_time = d.sample_time;
    spec.location = b.where();
    if (auto p = b.optional("parameters")) spec.parameters = parse_parameters(*p);
    if (auto o = b.optional("options")) {
      o->expect_map();
      for (const auto& [name, value] : o->entries()) {
        spec.options.push_back({name, value.as_string(), value.where()});
      }
    }
    const YamlNode ins = b.required("inputs");
    std::vector<std::string> in_signals;
    if (spec.type == "sum") {
      // A sum's inputs are signals with an optional sign: [+r, -y].
      for (const YamlNode& e : ins.elements()) {
        std::string s = e.as_string();
        double sign = 1.0;
        if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
          sign = s[0] == '-' ? -1.0 : 1.0;
          s = s.substr(1);
        }
        if (s.empty()) e.fail("expected a signal name, optionally signed (+r, -y)");
        spec.signs.push_back(sign);
        in_signals.push_back(s);
      }
    }
    std::unique_ptr<Block> block = rethrow_located(b, [&] { return make_block(spec); });
    if (spec.type != "sum") in_signals = parse_ports(ins, block->inputs(), "inputs", false);
    const std::vector<std::string> out_signals =
        parse_ports(b.required("outputs"), block->outputs(), "outputs", true);
    const auto axis = b.optional_renamed("axis", "group");
    d.blocks.push_back(
        {std::move(block), in_signals, out_signals, axis ? axis->as_string() : std::string()});
  }
  if (auto axes = arch.optional_renamed("axes", "loops")) {
    for (const YamlNode& l : axes->elements()) {
      l.check_keys({"name", "command", "controlled", "reference", "actuator", "feedforward_input",
                    "feedforward_output", "sign", "command_filter"});
      AxisSpec loop;
      loop.name = l.required("name").as_string();
      loop.command = l.required("command").as_string();
      loop.controlled = l.required("controlled").as_string();
      loop.reference = l.get_string("reference", "");
      loop.actuator = l.required("actuator").as_string();
      loop.feedforward_input = l.get_string("feedforward_input", "");
      loop.feedforward_output = l.get_string("feedforward_output", "");
      loop.sign = l.get_finite_double("sign", 1.0);
      loop.command_filter = l.get_string("command_filter", "");
      d.axes.push_back(loop);
    }
  }
  return d;
}

// `samples: N` (and `seed: S`, default 1) on a model entry: N models drawn
// from the model's uncertain parameters, named NAME-sample-K.
std::vector<SpecModel> model_samples(const YamlNode& entry, const SpecModel& model) {
  std::vector<SpecModel> out;
  if (!entry.is_map()) return out;
  const auto count_node = entry.optional("samples");
  if (!count_node) {
    if (entry.has("seed")) entry.required("seed").fail("applies with 'samples' only");
    return out;
  }
  const long long count = count_node->as_int();
  if (count < 1 || count > 10000) count_node->fail(fmt::format("must be in [1, 10000], got {}", count));
  const std::vector<int> uncertain =
      model.model.parametric ? uncertain_parameter_indices(model.model.parametric->parameters())
                             : std::vector<int>{};
  if (uncertain.empty()) {
    count_node->fail(fmt::format("model '{}' ({}) has no uncertain parameters to sample", model.name,
                                 model.path));
  }
  const long long seed = entry.get_int("seed", 1);
  if (seed < 0) entry.required("seed").fail("must be >= 0");
  const ParametricStateSpace& structure = *model.model.parametric;
  for (long long k = 1; k <= count; ++k) {
    SpecModel sample = model;
    sample.name = fmt::format("{}-sample-{}", model.name, k);
    sample.sample_index = static_cast<int>(k);
    sample.sample_seed = static_cast<std::uint64_t>(seed);
    const Eigen::VectorXd values = sample_parameter_values(
        structure.parameters(), sample.sample_seed, static_cast<std::uint64_t>(k));
    sample.model.name = sample.name;
    sample.model.parametric = rethrow_located(*count_node, [&] { return structure.with_values(values); });
    sample.model.system = sample.model.parametric->nominal();
    out.push_back(std::move(sample));
  }
  return out;
}

PlantSettings parse_plant_settings(const YamlNode& arch) {
  PlantSettings p;
  if (auto m = arch.optional("plant_discretization")) {
    const std::string v = m->as_string();
    if (v == "zoh") {
      p.discretization = DiscretizationMethod::kZeroOrderHold;
    } else if (v == "tustin") {
      p.discretization = DiscretizationMethod::kTustin;
    } else {
      m->fail(fmt::format("unknown discretization '{}' (zoh or tustin){}", v,
                          did_you_mean(v, {"zoh", "tustin"})));
    }
  }
  if (auto n = arch.optional("computation_delay_samples")) {
    const long long v = n->as_int();
    if (v < 0 || v > 100) n->fail("must be between 0 and 100 samples");
    p.computation_delay_samples = static_cast<int>(v);
  }
  return p;
}

}  // namespace

const std::vector<std::string>& SpecFile::top_level_keys() {
  static const std::vector<std::string> keys = {"aerotune",     "name",           "description",
                                                "models",       "architecture",   "frequency_grid",
                                                "goals",        "tuning"};
  return keys;
}

SpecFile parse_spec_file(const std::string& text, const std::string& source) {
  const YamlNode root = YamlNode::load_string(text, source);
  root.expect_map();
  root.check_keys(SpecFile::top_level_keys());
  SpecFile s;
  s.root = root;
  s.path = source;
  s.hash = content_hash(text);
  if (auto v = root.optional("aerotune")) {
    if (v->as_int() != 1) v->fail("this engine reads spec format 1");
  }
  s.name = root.get_string("name", std::filesystem::path(source).stem().string());
  s.description = root.get_string("description", "");

  const YamlNode models = root.required("models");
  if (models.size() == 0) models.fail("at least one model is required");
  std::set<std::string> model_names;
  for (const YamlNode& m : models.elements()) {
    SpecModel sm;
    std::string file;
    if (m.is_scalar()) {
      file = m.as_string();
    } else {
      m.check_keys({"name", "file", "samples", "seed", "uncertainty"});
      file = m.required("file").as_string();
    }
    sm.path = resolve_beside(source, file);
    try {
      sm.model = load_model_file(sm.path);
    } catch (const InputError& e) {
      // The model file's own error names its file and line; say where it was referenced.
      throw InputError(fmt::format("{}\n  (model referenced at {})", e.what(), m.where()));
    }
    sm.name = m.is_map() ? m.get_string("name", sm.model.name) : sm.model.name;
    if (!model_names.insert(sm.name).second) m.fail(fmt::format("model name '{}' used twice", sm.name));
    if (const auto u = m.is_map() ? m.optional("uncertainty") : std::nullopt) {
      const std::string how = u->as_string();
      if (how != "worst-case") {
        u->fail(fmt::format("unknown uncertainty handling '{}'{} (worst-case; or samples: N)", how,
                            did_you_mean(how, {"worst-case"})));
      }
      if (!sm.model.parametric ||
          uncertain_parameter_indices(sm.model.parametric->parameters()).empty()) {
        u->fail(fmt::format("model '{}' ({}) has no uncertain parameters to search", sm.name,
                            sm.path));
      }
      sm.worst_case = true;
    }
    const std::vector<SpecModel> samples = model_samples(m, sm);
    s.models.push_back(std::move(sm));
    for (const SpecModel& sample : samples) {
      if (!model_names.insert(sample.name).second) {
        m.fail(fmt::format("model name '{}' used twice", sample.name));
      }
      s.models.push_back(sample);
    }
  }

  const YamlNode arch = root.required("architecture");
  arch.expect_map();
  s.plant = parse_plant_settings(arch);
  if (auto t = arch.optional("template")) {
    const std::string name = t->as_string();
    if (name != "cascaded-inner-loop") {
      t->fail(fmt::format("unknown template '{}'{}", name,
                          did_you_mean(name, {"cascaded-inner-loop"})));
    }
    s.template_table = parse_template(arch, s.plant_signal_locations);
    s.diagram = rethrow_located(arch, [&] { return expand_cascaded_inner_loop(*s.template_table); });
  } else {
    // A misspelt `template:` is named as such, not as a stray explicit key.
    for (const auto& [key, value] : arch.entries()) {
      if (nearest_name(key, {"template"}) == "template") {
        value.fail(fmt::format("unknown key '{}' (did you mean 'template'?)", key));
      }
    }
    s.diagram = parse_explicit(arch, s.plant_signal_locations);
  }

  if (auto g = root.optional("frequency_grid")) {
    g->check_keys({"from_hz", "to_hz", "points"});
    s.grid.from_hz = g->get_finite_double("from_hz", s.grid.from_hz);
    s.grid.points = static_cast<int>(g->get_int("points", s.grid.points));
    const double nyquist_hz = 0.5 / s.diagram.sample_time;
    if (!(s.grid.from_hz > 0)) g->fail("from_hz must be > 0");
    if (auto to = g->optional("to_hz")) {  // absent or `nyquist`: just below Nyquist (to_hz 0)
      if (!(to->is_scalar() && to->as_string() == "nyquist")) {
        s.grid.to_hz = to->as_finite_double();
        if (!(s.grid.to_hz > s.grid.from_hz && s.grid.to_hz < nyquist_hz)) {
          to->fail(fmt::format("must lie in (from_hz, Nyquist = {} Hz)", nyquist_hz));
        }
      }
    }
    if (s.grid.points < 2) g->required("points").fail("needs at least 2 points");
  }
  return s;
}

SpecFile load_spec_file(const std::string& path) { return parse_spec_file(read_text_file(path, "spec file"), path); }

}  // namespace aerotune
