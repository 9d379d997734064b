#include "aerotune/io/yaml_node.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/core/text.hpp"
#include "aerotune/io/text_file.hpp"
#include "io/quick_matrices.hpp"
#include "yaml-cpp/eventhandler.h"
#include "yaml-cpp/parser.h"

namespace aerotune::io {

namespace {

int mark_line(const YAML::Mark& mark) { return mark.is_null() ? 0 : mark.line + 1; }

// Notes where each document starts and nothing else: the parser's events
// for counting documents.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// The first two documents' starts. yaml-cpp's LoadAll never returns on
// some malformed flow input (a closing bracket too many followed by more
// text yields documents without end), so documents are counted by a pass
// that stops at the second.
std::vector<YAML::Mark> first_document_starts(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts events;
  for (int k = 0; k < 2 && parser.HandleNextDocument(events); ++k) {
  }
  return events.starts;
}
int mark_column(const YAML::Mark& mark) { return mark.is_null() ? 0 : mark.column + 1; }

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// "malformed JSON" for .json files, so the message speaks the user's format.
const char* format_name(const std::string& source) {
  return ends_with(source, ".json") || ends_with(source, ".JSON") ? "JSON" : "YAML";
}

bool is_integer(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  if (i == s.size()) return false;
  for (; i < s.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
  }
  return true;
}

// YAML's spellings of infinity and not-a-number.
bool parse_special(const std::string& s, double& value) {
  static const char* const kInf[] = {".inf", ".Inf", ".INF"};
  static const char* const kNan[] = {".nan", ".NaN", ".NAN"};
  std::string body = s;
  double sign = 1.0;
  if (!body.empty() && (body[0] == '-' || body[0] == '+')) {
    sign = body[0] == '-' ? -1.0 : 1.0;
    body.erase(0, 1);
    for (const char* nan : kNan) {
      if (body == nan) return false;  // a signed NaN is not YAML
    }
  }
  for (const char* inf : kInf) {
    if (body == inf) {
      value = sign * std::numeric_limits<double>::infinity();
      return true;
    }
  }
  for (const char* nan : kNan) {
    if (body == nan) {
      value = std::numeric_limits<double>::quiet_NaN();
      return true;
    }
  }
  return false;
}

// A scalar written as a string: quoted, or tagged !!str. Neither is read as
// a number or a boolean.
bool is_string_scalar(const YAML::Node& node) {
  return node.IsScalar() && (node.Tag() == "!" || node.Tag() == "tag:yaml.org,2002:str");
}

// Why `text` is not a number, or "" when it parsed into `value`.
std::string parse_number(const YAML::Node& node, const std::string& what, double& value) {
  if (!node.IsScalar()) {
    return "";  // callers check the node kind first
  }
  const std::string& text = node.Scalar();
  if (is_string_scalar(node)) {
    return fmt::format("expected {}, got the string \"{}\" (numbers are written without quotes)",
                       what, text);
  }
  if (parse_special(text, value)) return {};
  if (!is_decimal(text)) return fmt::format("expected {}, got '{}'", what, text);
  const char* first = text.data() + (text[0] == '+' ? 1 : 0);
  const auto result = std::from_chars(first, text.data() + text.size(), value);
  if (result.ec == std::errc::result_out_of_range) {
    return fmt::format("number '{}' is out of the range of a double", text);
  }
  if (result.ec != std::errc() || result.ptr != text.data() + text.size()) {
    return fmt::format("expected {}, got '{}'", what, text);
  }
  return {};
}

std::string plural(std::size_t count, const char* noun) {
  return fmt::format("{} {}{}", count, noun, count == 1 ? "" : "s");
}

}  // namespace

YamlNode::YamlNode(YAML::Node node, std::shared_ptr<const std::string> source, std::string path)
    : node_(std::move(node)), source_(std::move(source)), path_(std::move(path)) {
  line_ = mark_line(node_.Mark());
  column_ = mark_column(node_.Mark());
}

YamlNode& YamlNode::operator=(const YamlNode& other) {
  if (this != &other) {
    node_.reset(other.node_);  // rebind; YAML::Node::operator= would overwrite the target node
    source_ = other.source_;
    path_ = other.path_;
    line_ = other.line_;
    column_ = other.column_;
  }
  return *this;
}

YamlNode& YamlNode::operator=(YamlNode&& other) { return *this = static_cast<const YamlNode&>(other); }

YamlNode YamlNode::load_string(const std::string& text, const std::string& source) {
  auto shared_source = std::make_shared<const std::string>(source);
  YAML::Node document;
  std::vector<YAML::Mark> starts;
  try {
    starts = first_document_starts(text);
    document = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    const int line = mark_line(e.mark);
    const int column = mark_column(e.mark);
    throw InputError(fmt::format("{}{}: malformed {}: {}{}", source,
                                 line > 0 ? fmt::format(":{}", line) : std::string(),
                                 format_name(source), e.msg,
                                 column > 0 ? fmt::format(" (column {})", column) : std::string()));
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: malformed {}: {}", source, format_name(source), e.msg));
  }
  if (starts.size() > 1) {
    const int line = mark_line(starts[1]);
    throw InputError(fmt::format("{}{}: more than one document in one file; expected one", source,
                                 line > 0 ? fmt::format(":{}", line) : std::string()));
  }
  YamlNode root(document, shared_source, "");
  if (root.line_ == 0) root.line_ = 1;  // an empty document is "at" the top of the file
  return root;
}

YamlNode YamlNode::load_file(const std::string& path, const std::string& what) {
  return load_string(read_text_file(path, what), path);
}

YamlNode YamlNode::child(YAML::Node node, const std::string& path_suffix) const {
  std::string path;
  if (path_suffix.empty()) {
    path = path_;
  } else if (path_suffix[0] == '[') {
    path = path_ + path_suffix;
  } else {
    path = path_.empty() ? path_suffix : path_ + "." + path_suffix;
  }
  YamlNode result(std::move(node), source_, std::move(path));
  if (result.line_ == 0) {
    result.line_ = line_;
    result.column_ = column_;
  }
  return result;
}

YamlNode YamlNode::located_at(const YAML::Node& at) const {
  YamlNode result = *this;
  if (mark_line(at.Mark()) > 0) {
    result.line_ = mark_line(at.Mark());
    result.column_ = mark_column(at.Mark());
  }
  return result;
}

int YamlNode::line() const { return line_; }
int YamlNode::column() const { return column_; }

std::string YamlNode::where() const {
  std::string out = *source_;
  if (line_ > 0) out += fmt::format(":{}", line_);
  if (!path_.empty()) out += ": " + path_;
  return out;
}

void YamlNode::fail(const std::string& message) const {
  throw InputError(where() + ": " + message);
}

bool YamlNode::is_map() const { return node_.IsMap(); }
bool YamlNode::is_sequence() const { return node_.IsSequence(); }
bool YamlNode::is_scalar() const { return node_.IsScalar(); }
bool YamlNode::is_null() const { return !node_.IsDefined() || node_.IsNull(); }
bool YamlNode::is_quoted() const { return is_string_scalar(node_); }

std::size_t YamlNode::size() const {
  return (node_.IsMap() || node_.IsSequence()) ? node_.size() : 0;
}

std::string YamlNode::describe() const {
  if (is_null()) return "nothing (null)";
  if (node_.IsMap()) return "a map";
  if (node_.IsSequence()) return "a list";
  if (is_quoted()) return fmt::format("the string \"{}\"", node_.Scalar());
  return fmt::format("'{}'", node_.Scalar());
}

void YamlNode::expect_map() const {
  if (!node_.IsMap()) fail("expected a map, got " + describe());
}

void YamlNode::expect_sequence() const {
  if (!node_.IsSequence()) fail("expected a list, got " + describe());
}

std::optional<YamlNode> YamlNode::find(const std::string& key) const {
  expect_map();
  std::optional<YamlNode> found;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (!it->first.IsScalar() || it->first.Scalar() != key) continue;
    if (found) {
      located_at(it->first).fail(
          fmt::format("duplicate key '{}' (first at line {})", key, found->line()));
    }
    YamlNode value = child(it->second, key);
    // A null value has no position of its own (yaml-cpp marks the next token): use its key's.
    if (value.is_null() || value.line_ == 0) {
      value.line_ = mark_line(it->first.Mark());
      value.column_ = mark_column(it->first.Mark());
    }
    found = value;
  }
  return found;
}

bool YamlNode::has(const std::string& key) const {
  return node_.IsMap() && find(key).has_value();
}

YamlNode YamlNode::required(const std::string& key) const {
  auto value = find(key);
  if (!value) {
    // A present key that is a typo of the missing one is named, at its line.
    if (is_map()) {
      for (auto it = node_.begin(); it != node_.end(); ++it) {
        if (!it->first.IsScalar()) continue;
        const std::string& present = it->first.Scalar();
        if (nearest_name(present, {key}) == key) {
          located_at(it->first).fail(
              fmt::format("unknown key '{}' (did you mean '{}'?); '{}' is required", present, key,
                          key));
        }
      }
    }
    fail(fmt::format("missing key '{}'", key));
  }
  return *value;
}

std::optional<YamlNode> YamlNode::optional(const std::string& key) const {
  auto value = find(key);
  if (value && value->is_null()) return std::nullopt;
  return value;
}

std::optional<YamlNode> YamlNode::optional_renamed(const std::string& key,
                                                   const std::string& former) const {
  if (has(key) && has(former)) {
    required(former).fail(fmt::format("'{}' is the former name of '{}': give one of them", former, key));
  }
  return has(key) ? optional(key) : optional(former);
}

void YamlNode::check_keys(const std::vector<std::string>& allowed) const {
  expect_map();
  std::vector<std::pair<std::string, int>> seen;  // key, line
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const YamlNode at_key = located_at(it->first);
    if (!it->first.IsScalar()) at_key.fail("keys must be plain strings, got " + child(it->first, "").describe());
    const std::string& key = it->first.Scalar();
    if (!is_valid_utf8(key)) at_key.fail("a key that is not valid UTF-8 text");
    for (const auto& [previous, line] : seen) {
      if (previous == key) at_key.fail(fmt::format("duplicate key '{}' (first at line {})", key, line));
    }
    seen.emplace_back(key, at_key.line());
    bool known = false;
    for (const auto& name : allowed) known = known || name == key;
    if (known) continue;
    const std::string suggestion = did_you_mean(key, allowed);
    if (!suggestion.empty()) at_key.fail(fmt::format("unknown key '{}'{}", key, suggestion));
    at_key.fail(fmt::format("unknown key '{}'; expected one of: {}", key, join(allowed)));
  }
}

std::vector<std::pair<std::string, YamlNode>> YamlNode::entries() const {
  expect_map();
  std::vector<std::pair<std::string, YamlNode>> out;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const YamlNode at_key = located_at(it->first);
    if (!it->first.IsScalar()) at_key.fail("keys must be plain strings, got " + child(it->first, "").describe());
    const std::string& key = it->first.Scalar();
    if (!is_valid_utf8(key)) at_key.fail("a key that is not valid UTF-8 text");
    for (const auto& [previous, value] : out) {
      if (previous == key) {
        at_key.fail(fmt::format("duplicate key '{}' (first at line {})", key, value.line()));
      }
    }
    YamlNode value = child(it->second, key);
    if (value.is_null() || value.line_ == 0) {
      value.line_ = at_key.line_;
      value.column_ = at_key.column_;
    }
    out.emplace_back(key, std::move(value));
  }
  return out;
}

YamlNode YamlNode::at(std::size_t index) const {
  expect_sequence();
  if (index >= node_.size()) {
    fail(fmt::format("has {} {}, no index {}", node_.size(),
                     node_.size() == 1 ? "entry" : "entries", index));
  }
  return child(node_[index], fmt::format("[{}]", index));
}

std::vector<YamlNode> YamlNode::elements() const {
  expect_sequence();
  std::vector<YamlNode> out;
  out.reserve(node_.size());
  for (std::size_t i = 0; i < node_.size(); ++i) {
    out.push_back(child(node_[i], fmt::format("[{}]", i)));
  }
  return out;
}

double YamlNode::as_double() const {
  if (!node_.IsScalar()) fail("expected a number, got " + describe());
  double value = 0.0;
  const std::string error = parse_number(node_, "a number", value);
  if (!error.empty()) fail(error);
  return value;
}

double YamlNode::as_finite_double() const {
  if (!node_.IsScalar()) fail("expected a finite number, got " + describe());
  double value = 0.0;
  const std::string error = parse_number(node_, "a finite number", value);
  if (!error.empty()) fail(error);
  if (!std::isfinite(value)) fail(fmt::format("expected a finite number, got '{}'", node_.Scalar()));
  return value;
}

long long YamlNode::as_int() const {
  if (!node_.IsScalar()) fail("expected an integer, got " + describe());
  const std::string& text = node_.Scalar();
  if (is_quoted()) {
    fail(fmt::format("expected an integer, got the string \"{}\" (numbers are written without quotes)",
                     text));
  }
  if (!is_integer(text)) fail(fmt::format("expected an integer, got '{}'", text));
  long long value = 0;
  const char* first = text.data() + (text[0] == '+' ? 1 : 0);
  const auto result = std::from_chars(first, text.data() + text.size(), value);
  if (result.ec == std::errc::result_out_of_range) {
    fail(fmt::format("integer '{}' is out of range", text));
  }
  if (result.ec != std::errc() || result.ptr != text.data() + text.size()) {
    fail(fmt::format("expected an integer, got '{}'", text));
  }
  return value;
}

bool YamlNode::as_bool() const {
  if (node_.IsScalar() && !is_quoted()) {
    const std::string& text = node_.Scalar();
    if (text == "true" || text == "True" || text == "TRUE") return true;
    if (text == "false" || text == "False" || text == "FALSE") return false;
  }
  fail("expected true or false, got " + describe());
}

std::string YamlNode::as_string() const {
  if (!node_.IsScalar()) fail("expected a string, got " + describe());
  if (!is_valid_utf8(node_.Scalar())) fail("the text is not valid UTF-8");
  return node_.Scalar();
}

double YamlNode::get_double(const std::string& key, double fallback) const {
  const auto value = optional(key);
  return value ? value->as_double() : fallback;
}

double YamlNode::get_finite_double(const std::string& key, double fallback) const {
  const auto value = optional(key);
  return value ? value->as_finite_double() : fallback;
}

long long YamlNode::get_int(const std::string& key, long long fallback) const {
  const auto value = optional(key);
  return value ? value->as_int() : fallback;
}

std::string YamlNode::get_string(const std::string& key, const std::string& fallback) const {
  const auto value = optional(key);
  return value ? value->as_string() : fallback;
}

bool YamlNode::get_bool(const std::string& key, bool fallback) const {
  const auto value = optional(key);
  return value ? value->as_bool() : fallback;
}

std::vector<double> YamlNode::as_finite_double_vector() const {
  if (!node_.IsSequence()) fail("expected a list of numbers, got " + describe());
  std::vector<double> out;
  out.reserve(node_.size());
  for (const auto& element : elements()) out.push_back(element.as_finite_double());
  return out;
}

std::vector<std::string> YamlNode::as_string_vector() const {
  if (!node_.IsSequence()) fail("expected a list of strings, got " + describe());
  std::vector<std::string> out;
  out.reserve(node_.size());
  for (const auto& element : elements()) out.push_back(element.as_string());
  return out;
}

std::string YamlNode::cell_prefix(std::size_t row, std::size_t col) {
  return fmt::format("row {}, column {}: ", row + 1, col + 1);
}

bool YamlNode::read_number(double* value) const {
  if (!node_.IsScalar()) return false;
  double v = 0.0;
  if (!parse_number(node_, "a number", v).empty()) return false;
  *value = v;
  return true;
}

std::vector<std::vector<YamlNode>> YamlNode::as_matrix_cells(int rows, int cols,
                                                             const std::string& rows_meaning) const {
  if (!node_.IsSequence()) fail("expected a list of rows, got " + describe());
  const std::size_t n_rows = node_.size();
  if (rows >= 0 && n_rows != static_cast<std::size_t>(rows)) {
    fail(fmt::format("has {}, expected {}{}", plural(n_rows, "row"), rows,
                     rows_meaning.empty() ? std::string() : " (" + rows_meaning + ")"));
  }
  std::vector<std::vector<YamlNode>> cells;
  std::size_t width = 0;
  for (std::size_t i = 0; i < n_rows; ++i) {
    const YAML::Node row = node_[i];
    const YamlNode row_here = located_at(row);
    if (!row.IsSequence()) {
      row_here.fail(fmt::format("row {}: expected a list of numbers, got {}", i + 1,
                                child(row, "").describe()));
    }
    if (i == 0) width = cols >= 0 ? static_cast<std::size_t>(cols) : row.size();
    if (row.size() != width) {
      row_here.fail(fmt::format("row {} has {}, expected {}{}", i + 1, plural(row.size(), "column"),
                                width, cols >= 0 ? "" : " (as row 1)"));
    }
    std::vector<YamlNode> out_row;
    for (std::size_t j = 0; j < row.size(); ++j) out_row.push_back(child(row[j], ""));
    cells.push_back(std::move(out_row));
  }
  return cells;
}

Eigen::MatrixXd YamlNode::as_matrix(int rows, int cols, const std::string& rows_meaning) const {
  const std::vector<std::vector<YamlNode>> cells = as_matrix_cells(rows, cols, rows_meaning);
  if (cells.empty()) return Eigen::MatrixXd(0, cols >= 0 ? cols : 0);
  Eigen::MatrixXd m(static_cast<Eigen::Index>(cells.size()),
                    static_cast<Eigen::Index>(cells[0].size()));
  for (std::size_t i = 0; i < cells.size(); ++i) {
    for (std::size_t j = 0; j < cells[i].size(); ++j) {
      const YamlNode& cell = cells[i][j];
      // The message is made only for an entry that fails: a large model
      // has millions of entries.
      if (!cell.node_.IsScalar()) {
        cell.fail(cell_prefix(i, j) + "expected a finite number, got " + cell.describe());
      }
      double value = 0.0;
      const std::string error = parse_number(cell.node_, "a finite number", value);
      if (!error.empty()) cell.fail(cell_prefix(i, j) + error);
      if (!std::isfinite(value)) {
        cell.fail(cell_prefix(i, j) +
                  fmt::format("expected a finite number, got '{}'", cell.node_.Scalar()));
      }
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = value;
    }
  }
  return m;
}

}  // namespace aerotune::io
