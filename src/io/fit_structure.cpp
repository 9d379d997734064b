#include "aerotune/io/fit_structure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/io/text_file.hpp"
#include "aerotune/io/yaml_node.hpp"
#include "io/model_reader.hpp"

namespace aerotune {

namespace {

using io::YamlNode;

constexpr int kDefaultPadeOrder = 2;

int index_in(const std::vector<std::string>& names, const std::string& name, const YamlNode& at,
             const char* what) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    at.fail(fmt::format("the model has no {} '{}'{}", what, name, did_you_mean(name, names)));
  }
  return static_cast<int>(it - names.begin());
}

std::vector<FitDelay> read_delays(const YamlNode& root, const ParametricStateSpace& model) {
  std::vector<FitDelay> out;
  const auto node = root.optional("delays");
  if (!node) return out;
  node->expect_map();
  const std::vector<std::string> inputs = channel_names(model.nominal().inputs());
  const std::vector<std::string> names = model.parameter_names();
  for (const auto& [input, value] : node->entries()) {
    FitDelay d;
    d.location = value.where();
    d.delay.input = index_in(inputs, input, value, "input");
    YamlNode parameter = value;
    if (value.is_map()) {
      value.check_keys({"parameter", "pade_order"});
      parameter = value.required("parameter");
      if (const auto order = value.optional("pade_order")) {
        const long long n = order->as_int();
        if (n < 1 || n > 8) order->fail(fmt::format("must be an integer in [1, 8], got {}", n));
        d.delay.order = static_cast<int>(n);
      }
    } else {
      d.delay.order = kDefaultPadeOrder;
    }
    const std::string name = parameter.as_string();
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      parameter.fail(fmt::format("unknown parameter '{}'{}: a delay is a declared parameter (s)", name,
                                 did_you_mean(name, names)));
    }
    d.delay.parameter = static_cast<int>(it - names.begin());
    const ModelParameter& p = model.parameters()[static_cast<std::size_t>(d.delay.parameter)];
    if (!model.entries_of(d.delay.parameter).empty()) {
      parameter.fail(fmt::format("parameter '{}' is a delay and appears in a matrix too; give the delay a "
                                 "parameter of its own",
                                 name));
    }
    if (p.value < 0.0 || (std::isfinite(p.lower) && p.lower < 0.0)) {
      parameter.fail(fmt::format("parameter '{}' is a delay: its value and lower bound must be >= 0 s", name));
    }
    if (p.stage == FitStage::kTime) {
      parameter.fail(fmt::format("parameter '{}' is a delay: delays are fitted to the frequency responses, "
                                 "not in the time domain (drop 'stage: time')",
                                 name));
    }
    for (const FitDelay& other : out) {
      if (other.delay.parameter == d.delay.parameter) {
        parameter.fail(fmt::format("parameter '{}' already delays input '{}'", name,
                                   inputs[static_cast<std::size_t>(other.delay.input)]));
      }
    }
    out.push_back(std::move(d));
  }
  return out;
}

std::vector<FitPair> read_pairs(const YamlNode& root, const StateSpace& model) {
  const YamlNode list = root.required("pairs");
  if (!list.is_sequence() || list.size() == 0) {
    list.fail("expected a list of {input, output, from_hz, to_hz}: the pairs to match");
  }
  const std::vector<std::string> inputs = channel_names(model.inputs());
  const std::vector<std::string> outputs = channel_names(model.outputs());
  std::vector<FitPair> out;
  for (const YamlNode& entry : list.elements()) {
    entry.expect_map();
    entry.check_keys({"input", "output", "from_hz", "to_hz"});
    FitPair p;
    p.location = entry.where();
    const YamlNode input = entry.required("input");
    const YamlNode output = entry.required("output");
    p.input = input.as_string();
    p.output = output.as_string();
    index_in(inputs, p.input, input, "input");
    index_in(outputs, p.output, output, "output");
    p.from_hz = entry.get_finite_double("from_hz", 0.0);
    if (const auto to = entry.optional("to_hz")) p.to_hz = to->as_finite_double();
    if (!(p.from_hz >= 0.0 && p.from_hz < p.to_hz)) {
      entry.fail(fmt::format("expected 0 <= from_hz < to_hz, got {} and {}", p.from_hz, p.to_hz));
    }
    for (const FitPair& q : out) {
      if (q.input == p.input && q.output == p.output) {
        entry.fail(fmt::format("pair {} -> {} is listed twice (first at {})", p.input, p.output, q.location));
      }
    }
    out.push_back(std::move(p));
  }
  return out;
}

FitStructure read_structure(const YamlNode& root) {
  FitStructure s;
  s.model = io_detail::read_model_node(root, {"delays", "pairs"});
  if (!s.model.parametric || !s.model.sample_of.empty()) {
    root.fail("a fit structure is a parametric model: it declares its 'parameters' (a sample file is not one)");
  }
  if (s.model.system.sample_time() != 0.0) {
    root.required("sample_time").fail("a fit structure is continuous: sample_time 0");
  }
  const ParametricStateSpace& model = *s.model.parametric;
  const auto parameters_node = root.required("parameters");
  s.delays = read_delays(root, model);
  for (int k = 0; k < model.num_parameters(); ++k) {
    const ModelParameter& p = model.parameters()[static_cast<std::size_t>(k)];
    const bool delay = std::any_of(s.delays.begin(), s.delays.end(),
                                   [k](const FitDelay& d) { return d.delay.parameter == k; });
    if (p.free && !delay && model.entries_of(k).empty()) {
      parameters_node.required(p.name).fail(fmt::format(
          "free parameter '{}' appears in no matrix and delays no input: the fit cannot move it "
          "(use it, fix it with 'free: false', or drop it)",
          p.name));
    }
  }
  s.pairs = read_pairs(root, s.model.system);
  return s;
}

}  // namespace

std::vector<int> FitStructure::input_delays() const {
  if (delays.empty()) return {};
  std::vector<int> out(static_cast<std::size_t>(model.system.num_inputs()), -1);
  for (const FitDelay& d : delays) out[static_cast<std::size_t>(d.delay.input)] = d.delay.parameter;
  return out;
}

FitStructure load_fit_structure(const std::string& path) {
  FitStructure s = parse_fit_structure(read_text_file(path, "fit structure"), path);
  s.model.path = path;
  return s;
}

FitStructure parse_fit_structure(const std::string& text, const std::string& source) {
  return read_structure(YamlNode::load_string(text, source));
}

}  // namespace aerotune
