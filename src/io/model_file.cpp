#include "aerotune/io/model_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <utility>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/io/text_file.hpp"
#include "aerotune/io/yaml_node.hpp"
#include "io/matrix_expression.hpp"
#include "io/model_reader.hpp"
#include "io/quick_matrices.hpp"

namespace aerotune {

namespace {

using io::YamlNode;

const std::vector<std::string> kTopKeys = {"format",  "name",       "metadata", "sample_time",
                                           "states",  "inputs",     "outputs",  "parameters",
                                           "A",       "B",          "C",        "D",
                                           "sample_of"};
const std::vector<std::string> kSampleKeys = {"format", "name", "metadata", "sample_of"};
const std::vector<std::string> kParameterKeys = {"value", "unit",    "description", "lower", "upper",
                                                 "free",  "range",   "percent",     "sd",
                                                 "box_sigmas", "stage"};
const std::vector<std::string> kMetadataKeys = {"vehicle", "condition", "source", "description",
                                                "extra"};
const std::vector<std::string> kChannelKeys = {"name", "unit", "description"};

// Signal names are referred to from specs, command-line flags and CSV headers,
// so they are plain identifiers.
bool is_identifier(const std::string& name) {
  if (name.empty()) return false;
  const auto first = static_cast<unsigned char>(name[0]);
  if (!(std::isalpha(first) || name[0] == '_')) return false;
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (!(std::isalnum(c) || ch == '_')) return false;
  }
  return true;
}

struct ChannelList {
  Channels channels;
  std::vector<std::string> descriptions;
};

// `key` is a list whose entries are a name or {name, unit, description}.
ChannelList read_channels(const YamlNode& root, const std::string& key, const char* singular) {
  const YamlNode list = root.required(key);
  if (!list.is_sequence()) {
    list.fail(fmt::format("expected a list of {} names (or {{name, unit, description}} maps), got {}",
                          singular, list.describe()));
  }
  ChannelList out;
  std::vector<YamlNode> where_named;  // for "first at" in duplicate messages
  for (const YamlNode& entry : list.elements()) {
    Channel channel;
    std::string description;
    YamlNode name_node = entry;
    if (entry.is_map()) {
      entry.check_keys(kChannelKeys);
      name_node = entry.required("name");
      channel.unit = entry.get_string("unit", "");
      description = entry.get_string("description", "");
    } else if (!entry.is_scalar()) {
      entry.fail(fmt::format("expected {} {} name or a map {{name, unit, description}}, got {}",
                             singular[0] == 'i' ? "an" : "a", singular, entry.describe()));
    }
    channel.name = name_node.as_string();
    if (!is_identifier(channel.name)) {
      name_node.fail(fmt::format(
          "{} name '{}' is not an identifier (letters, digits and '_', not starting with a digit)",
          singular, channel.name));
    }
    for (std::size_t i = 0; i < out.channels.size(); ++i) {
      if (out.channels[i].name == channel.name) {
        name_node.fail(fmt::format("duplicate {} name '{}' (first at {}, line {})", singular,
                                   channel.name, where_named[i].key_path(), where_named[i].line()));
      }
    }
    where_named.push_back(entry);
    out.channels.push_back(std::move(channel));
    out.descriptions.push_back(std::move(description));
  }
  return out;
}

// Matrices read before the located reader (io/quick_matrices.hpp), by key.
using QuickMatrixMap = std::map<std::string, Eigen::MatrixXd>;

// Thrown when a quickly read matrix does not fit: the file is then read
// again by the located reader alone, which reports where.
struct ReadAgain {};

// A matrix of rows; may be omitted when it has no entries, and D (zeros) always.
Eigen::MatrixXd read_matrix(const YamlNode& root, const std::string& key, int rows, int cols,
                            const char* rows_meaning, const QuickMatrixMap& quick) {
  if (const auto it = quick.find(key); it != quick.end()) {
    if (it->second.rows() != rows || it->second.cols() != cols) throw ReadAgain{};
    return it->second;
  }
  const bool empty = rows == 0 || cols == 0;
  const auto value = root.optional(key);
  if (!value) {
    if (empty || key == "D") return Eigen::MatrixXd::Zero(rows, cols);
    root.fail(fmt::format("missing key '{}' ({} x {})", key, rows, cols));
  }
  if (empty && value->is_sequence() && value->size() == 0) return Eigen::MatrixXd::Zero(rows, cols);
  return value->as_matrix(rows, cols, rows_meaning);
}

// A parameter: a bare number (its value) or a map (kParameterKeys).
ModelParameter read_parameter(const std::string& name, const YamlNode& node) {
  ModelParameter p;
  p.name = name;
  p.location = node.where();
  if (!is_identifier(name)) {
    node.fail(fmt::format(
        "parameter name '{}' is not an identifier (letters, digits and '_', not starting with a digit)",
        name));
  }
  if (!node.is_map()) {
    p.value = node.as_finite_double();
    return p;
  }
  node.check_keys(kParameterKeys);
  p.value = node.required("value").as_finite_double();
  p.unit = node.get_string("unit", "");
  p.description = node.get_string("description", "");
  p.free = node.get_bool("free", true);
  if (const auto stage = node.optional("stage")) {
    const std::string s = stage->as_string();
    if (s == "time") {
      p.stage = FitStage::kTime;
    } else if (s != "frequency") {
      stage->fail(fmt::format("expected 'frequency' (the default: fitted to the frequency responses) or "
                              "'time' (fitted to time records afterwards), got '{}'{}",
                              s, did_you_mean(s, {"frequency", "time"})));
    }
  }
  if (auto v = node.optional("lower")) p.lower = v->as_finite_double();
  if (auto v = node.optional("upper")) p.upper = v->as_finite_double();
  if (!(p.lower < p.upper)) {
    node.required("upper").fail(fmt::format("must be above lower = {}, got {}", p.lower, p.upper));
  }
  if (!(p.value >= p.lower && p.value <= p.upper)) {
    node.required("value").fail(
        fmt::format("{} lies outside the bounds [{}, {}]", p.value, p.lower, p.upper));
  }
  int given = 0;
  for (const char* key : {"range", "percent", "sd"}) given += node.has(key) ? 1 : 0;
  if (given > 1) node.fail("give one of 'range', 'percent' and 'sd', not several");
  ParameterUncertainty& u = p.uncertainty;
  if (auto r = node.optional("range")) {
    const std::vector<double> v = r->as_finite_double_vector();
    if (v.size() != 2 || !(v[0] < v[1])) r->fail("expected [lower, upper] with lower < upper");
    if (!(v[0] <= p.value && p.value <= v[1])) {
      r->fail(fmt::format("[{}, {}] does not contain the value {}", v[0], v[1], p.value));
    }
    u.kind = UncertaintyKind::kRange;
    u.lower = v[0];
    u.upper = v[1];
  } else if (auto pc = node.optional("percent")) {
    const double percent = pc->as_finite_double();
    if (!(percent > 0.0 && percent < 100.0)) pc->fail(fmt::format("must lie in (0, 100), got {}", percent));
    if (p.value == 0.0) pc->fail("a percentage of a value of 0 is no range; give 'range'");
    u.kind = UncertaintyKind::kRange;
    const double half = std::abs(p.value) * percent / 100.0;
    u.lower = p.value - half;
    u.upper = p.value + half;
  } else if (auto sd = node.optional("sd")) {
    u.sd = sd->as_finite_double();
    if (!(u.sd > 0.0)) sd->fail(fmt::format("must be > 0, got {}", u.sd));
    u.kind = UncertaintyKind::kNormal;
    u.box_sigmas = node.get_finite_double("box_sigmas", u.box_sigmas);
    if (!(u.box_sigmas > 0.0)) node.required("box_sigmas").fail("must be > 0");
    u.lower = std::max(p.lower, p.value - u.box_sigmas * u.sd);
    u.upper = std::min(p.upper, p.value + u.box_sigmas * u.sd);
  }
  if (node.has("box_sigmas") && u.kind != UncertaintyKind::kNormal) {
    node.required("box_sigmas").fail("applies to an 'sd' uncertainty only");
  }
  if (u.kind == UncertaintyKind::kRange && (u.lower < p.lower || u.upper > p.upper)) {
    node.fail(fmt::format("the uncertainty range [{}, {}] leaves the bounds [{}, {}]", u.lower,
                          u.upper, p.lower, p.upper));
  }
  return p;
}

std::vector<ModelParameter> read_parameters(const YamlNode& node) {
  node.expect_map();
  std::vector<ModelParameter> out;
  for (const auto& [name, value] : node.entries()) out.push_back(read_parameter(name, value));
  return out;
}

// A matrix of a parametric model: numbers into `constant`, every other
// entry an expression over `names` into `entries`.
void read_parametric_matrix(const YamlNode& root, const std::string& key, ModelMatrix which,
                            int rows, int cols, const char* rows_meaning,
                            const std::vector<std::string>& names, Eigen::MatrixXd& constant,
                            std::vector<MatrixEntry>& entries) {
  constant = Eigen::MatrixXd::Zero(rows, cols);
  const bool empty = rows == 0 || cols == 0;
  const auto value = root.optional(key);
  if (!value) {
    if (empty || key == "D") return;
    root.fail(fmt::format("missing key '{}' ({} x {})", key, rows, cols));
  }
  if (empty && value->is_sequence() && value->size() == 0) return;
  const auto cells = value->as_matrix_cells(rows, cols, rows_meaning);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    for (std::size_t j = 0; j < cells[i].size(); ++j) {
      const YamlNode& cell = cells[i][j];
      const std::string prefix = YamlNode::cell_prefix(i, j);
      if (!cell.is_scalar()) {
        cell.fail(prefix + "expected a number or an expression of the parameters, got " +
                  cell.describe());
      }
      double number = 0.0;
      if (cell.read_number(&number)) {
        if (!std::isfinite(number)) {
          cell.fail(prefix + fmt::format("expected a finite number, got '{}'", cell.as_string()));
        }
        constant(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = number;
        continue;
      }
      MatrixEntry entry;
      entry.matrix = which;
      entry.row = static_cast<int>(i);
      entry.col = static_cast<int>(j);
      std::string error;
      if (!io_detail::parse_matrix_expression(cell.as_string(), names, &entry.expression, &error)) {
        cell.fail(prefix + error);
      }
      entries.push_back(std::move(entry));
    }
  }
}

ModelMetadata read_metadata(const YamlNode& root) {
  ModelMetadata metadata;
  const auto node = root.optional("metadata");
  if (!node) return metadata;
  node->expect_map();
  node->check_keys(kMetadataKeys);
  metadata.vehicle = node->get_string("vehicle", "");
  metadata.condition = node->get_string("condition", "");
  metadata.source = node->get_string("source", "");
  metadata.description = node->get_string("description", "");
  if (const auto extra = node->optional("extra")) {
    extra->expect_map();
    for (const auto& [key, value] : extra->entries()) {
      if (!value.is_null()) metadata.extra[key] = value.as_string();
    }
  }
  return metadata;
}

Model read_model(const YamlNode& root, const QuickMatrixMap& quick = {},
                 const std::vector<std::string>& extra_keys = {});

// A sample file: the model it names at the values it gives.
void read_sample(const YamlNode& root, Model& model) {
  const YamlNode sample = root.required("sample_of");
  sample.check_keys({"file", "values"});
  const YamlNode file = sample.required("file");
  model.sample_of = resolve_beside(root.source(), file.as_string());
  Model base;
  try {
    base = read_model(YamlNode::load_file(model.sample_of, "model file"));
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}\n  (sampled at {})", e.what(), file.where()));
  }
  if (!base.parametric) {
    file.fail(fmt::format("'{}' is not a parametric model (it declares no parameters)",
                          file.as_string()));
  }
  if (!base.sample_of.empty()) {
    file.fail(fmt::format("'{}' is itself a sample; name the parametric model it samples",
                          file.as_string()));
  }
  const ParametricStateSpace& structure = *base.parametric;
  Eigen::VectorXd values = structure.values();
  const std::vector<std::string> names = structure.parameter_names();
  const YamlNode given = sample.required("values");
  given.expect_map();
  for (const auto& [name, node] : given.entries()) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      node.fail(fmt::format("'{}' has no parameter '{}'{}", file.as_string(), name,
                            did_you_mean(name, names)));
    }
    const ModelParameter& p = structure.parameters()[it - names.begin()];
    const double v = node.as_finite_double();
    if (!(v >= p.lower && v <= p.upper)) {
      node.fail(fmt::format("{} lies outside {}'s bounds [{}, {}]", v, name, p.lower, p.upper));
    }
    values[it - names.begin()] = v;
  }
  // A sample is one point: its parameters are certain.
  std::vector<ModelParameter> parameters = structure.parameters();
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    parameters[i].value = values[static_cast<Eigen::Index>(i)];
    parameters[i].uncertainty = ParameterUncertainty{};
  }
  model.parametric = io::rethrow_located(given, [&] {
    return ParametricStateSpace(std::move(parameters), structure.nominal(), structure.entries());
  });
  model.system = model.parametric->nominal();
  model.state_descriptions = base.state_descriptions;
  model.input_descriptions = base.input_descriptions;
  model.output_descriptions = base.output_descriptions;
}

Model read_model(const YamlNode& root, const QuickMatrixMap& quick,
                 const std::vector<std::string>& extra_keys) {
  if (!root.is_map()) {
    root.fail(fmt::format("expected a model (a map with format: {}), got {}", kModelFormat,
                          root.is_null() ? std::string("an empty document") : root.describe()));
  }
  if (extra_keys.empty()) {
    for (const char* key : {"delays", "pairs"}) {
      if (const auto node = root.optional(key)) {
        node->fail(fmt::format("'{}' belongs to a fit structure (aerotune fit reads it), not to a model "
                               "file: a fitted model writes its delays as Pade states",
                               key));
      }
    }
  }
  std::vector<std::string> keys = kTopKeys;
  keys.insert(keys.end(), extra_keys.begin(), extra_keys.end());
  root.check_keys(keys);

  if (!root.has("format")) {
    root.fail(fmt::format("missing key 'format' (a model file says format: {})", kModelFormat));
  }
  const YamlNode format = root.required("format");
  if (format.as_string() != kModelFormat) {
    format.fail(fmt::format("unsupported format '{}'; this version of aerotune reads '{}'",
                            format.as_string(), kModelFormat));
  }

  Model model;
  const YamlNode name = root.required("name");
  model.name = name.as_string();
  if (model.name.empty()) name.fail("model name is empty");
  model.metadata = read_metadata(root);
  if (root.has("sample_of")) {
    for (const auto& [key, value] : root.entries()) {
      if (std::find(kSampleKeys.begin(), kSampleKeys.end(), key) == kSampleKeys.end()) {
        value.fail(fmt::format("a sample file gives no '{}': the model it samples does "
                               "(a sample has format, name, metadata, sample_of)",
                               key));
      }
    }
    read_sample(root, model);
    return model;
  }

  const YamlNode ts_node = root.required("sample_time");
  const double ts = ts_node.as_finite_double();
  if (ts < 0.0) ts_node.fail(fmt::format("must be >= 0 seconds (0 = continuous), got {}", ts));

  ChannelList states = read_channels(root, "states", "state");
  ChannelList inputs = read_channels(root, "inputs", "input");
  ChannelList outputs = read_channels(root, "outputs", "output");
  const int n = static_cast<int>(states.channels.size());
  const int m = static_cast<int>(inputs.channels.size());
  const int p = static_cast<int>(outputs.channels.size());

  Eigen::MatrixXd a, b, c, d;
  std::vector<ModelParameter> parameters;
  std::vector<MatrixEntry> entries;
  const auto parameters_node = root.optional("parameters");
  if (parameters_node) {
    parameters = read_parameters(*parameters_node);
    std::vector<std::string> names;
    for (const ModelParameter& q : parameters) names.push_back(q.name);
    read_parametric_matrix(root, "A", ModelMatrix::kA, n, n, "one per state", names, a, entries);
    read_parametric_matrix(root, "B", ModelMatrix::kB, n, m, "one per state", names, b, entries);
    read_parametric_matrix(root, "C", ModelMatrix::kC, p, n, "one per output", names, c, entries);
    read_parametric_matrix(root, "D", ModelMatrix::kD, p, m, "one per output", names, d, entries);
  } else {
    a = read_matrix(root, "A", n, n, "one per state", quick);
    b = read_matrix(root, "B", n, m, "one per state", quick);
    c = read_matrix(root, "C", p, n, "one per output", quick);
    d = read_matrix(root, "D", p, m, "one per output", quick);
  }

  try {
    model.system = StateSpace(std::move(a), std::move(b), std::move(c), std::move(d), ts,
                              std::move(states.channels), std::move(inputs.channels),
                              std::move(outputs.channels));
  } catch (const InputError& e) {
    root.fail(e.what());  // everything is checked above; this keeps the file name if not
  }
  if (parameters_node) {
    // The model at the parameters' values: an entry that is not finite
    // there (a divisor of 0) is an error at the parameters.
    model.parametric = io::rethrow_located(*parameters_node, [&] {
      return ParametricStateSpace(std::move(parameters), model.system, std::move(entries));
    });
    model.system = model.parametric->nominal();
  }
  model.state_descriptions = std::move(states.descriptions);
  model.input_descriptions = std::move(inputs.descriptions);
  model.output_descriptions = std::move(outputs.descriptions);
  return model;
}

}  // namespace

Model io_detail::read_model_node(const YamlNode& root, const std::vector<std::string>& extra_keys) {
  return read_model(root, {}, extra_keys);
}

Model load_model_file(const std::string& path) {
  Model model = parse_model(read_text_file(path, "model file"), path);
  model.path = path;
  return model;
}

// Matrices of fewer rows are left to the located reader alone.
constexpr std::size_t kQuickRows = 64;

Model parse_model(const std::string& text, const std::string& source) {
  const io::QuickMatrices quick = io::read_quick_matrices(text, {"A", "B", "C", "D"}, kQuickRows);
  if (!quick.matrices.empty()) {
    try {
      return read_model(YamlNode::load_string(quick.text, source), quick.matrices);
    } catch (const InputError&) {
      // The located reader on the whole text gives the message at its line.
    } catch (const ReadAgain&) {
    }
  }
  return read_model(YamlNode::load_string(text, source));
}

}  // namespace aerotune
