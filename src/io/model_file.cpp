#include "aerotune/io/model_file.hpp"

#include <fmt/format.h>

#include <cctype>
#include <map>
#include <utility>

#include "aerotune/core/error.hpp"
#include "aerotune/io/text_file.hpp"
#include "aerotune/io/yaml_node.hpp"
#include "io/quick_matrices.hpp"

namespace aerotune {

namespace {

using io::YamlNode;

const std::vector<std::string> kTopKeys = {"format", "name",   "metadata", "sample_time",
                                           "states", "inputs", "outputs",  "A",
                                           "B",      "C",      "D"};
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

Model read_model(const YamlNode& root, const QuickMatrixMap& quick = {}) {
  if (!root.is_map()) {
    root.fail(fmt::format("expected a model (a map with format: {}), got {}", kModelFormat,
                          root.is_null() ? std::string("an empty document") : root.describe()));
  }
  root.check_keys(kTopKeys);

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

  const YamlNode ts_node = root.required("sample_time");
  const double ts = ts_node.as_finite_double();
  if (ts < 0.0) ts_node.fail(fmt::format("must be >= 0 seconds (0 = continuous), got {}", ts));

  ChannelList states = read_channels(root, "states", "state");
  ChannelList inputs = read_channels(root, "inputs", "input");
  ChannelList outputs = read_channels(root, "outputs", "output");
  const int n = static_cast<int>(states.channels.size());
  const int m = static_cast<int>(inputs.channels.size());
  const int p = static_cast<int>(outputs.channels.size());

  Eigen::MatrixXd a = read_matrix(root, "A", n, n, "one per state", quick);
  Eigen::MatrixXd b = read_matrix(root, "B", n, m, "one per state", quick);
  Eigen::MatrixXd c = read_matrix(root, "C", p, n, "one per output", quick);
  Eigen::MatrixXd d = read_matrix(root, "D", p, m, "one per output", quick);

  try {
    model.system = StateSpace(std::move(a), std::move(b), std::move(c), std::move(d), ts,
                              std::move(states.channels), std::move(inputs.channels),
                              std::move(outputs.channels));
  } catch (const InputError& e) {
    root.fail(e.what());  // everything is checked above; this keeps the file name if not
  }
  model.state_descriptions = std::move(states.descriptions);
  model.input_descriptions = std::move(inputs.descriptions);
  model.output_descriptions = std::move(outputs.descriptions);
  return model;
}

}  // namespace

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
