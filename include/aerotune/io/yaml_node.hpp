// Located YAML reading: every value read through a YamlNode knows its file,
// line and key path, so every error names all three:
//   models/x.yaml:14: A: row 3 has 12 columns, expected 14
// JSON input is read by the same parser (JSON is YAML 1.2 flow syntax), so
// both formats get the same checks and the same messages.
//
// Conventions (so every parser reports alike):
// - Key paths join map keys with '.' and index lists from 0: "blocks[3].type".
//   Prose in messages counts from 1 ("row 3"), as people do.
// - A value's line is where it starts; a null value ("key:" with nothing
//   after it) reports its key's line.
// - Scalars follow YAML 1.2 core / JSON: numbers are plain (not quoted),
//   booleans are true/false, null is null, ~ or nothing.
// - Duplicate keys in a map are an error wherever the map is read.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/core/error.hpp"

namespace aerotune::io {

class YamlNode {
 public:
  // Parses a whole file (read by read_text_file, `what` naming it);
  // throws InputError "file:line: ..." for malformed YAML/JSON, "file:
  // cannot read the <what>: reason" when it cannot be read. An empty file
  // gives a null root; more than one YAML document is an error.
  static YamlNode load_file(const std::string& path, const std::string& what = "file");
  // Parses text; `source` names it in messages (a path or "<string>").
  static YamlNode load_string(const std::string& text, const std::string& source);

  // Copies refer to the same document. Assignment rebinds this handle; it
  // never writes through to the document (YAML::Node's operator= would).
  YamlNode(const YamlNode&) = default;
  YamlNode(YamlNode&&) = default;
  YamlNode& operator=(const YamlNode& other);
  YamlNode& operator=(YamlNode&& other);
  ~YamlNode() = default;

  const std::string& source() const { return *source_; }
  const std::string& key_path() const { return path_; }  // "" for the root, e.g. "blocks[3].type"
  int line() const;                                       // 1-based; 0 when unknown
  int column() const;                                     // 1-based; 0 when unknown

  // Throws InputError "source:line: key_path: message".
  [[noreturn]] void fail(const std::string& message) const;
  // "source:line: key_path" prefix, for messages built elsewhere.
  std::string where() const;

  bool is_map() const;
  bool is_sequence() const;
  bool is_scalar() const;
  bool is_null() const;
  bool is_quoted() const;    // a scalar written in quotes ("1.5" is a string, not a number)
  std::size_t size() const;  // sequence length or map size; 0 otherwise
  // What this node is, for messages: "a map", "a list", "nothing (null)",
  // "'abc'", "the string \"1.5\"".
  std::string describe() const;
  // Fail with "expected a map, got a list" etc. unless the node is of that kind.
  void expect_map() const;
  void expect_sequence() const;

  // Map access. `required` fails with "missing key 'x'" (and, like every
  // accessor, fails unless this is a map). `optional` treats a null value
  // ("key:" or "key: null") as absent. `has` is true for any present key.
  bool has(const std::string& key) const;
  YamlNode required(const std::string& key) const;
  std::optional<YamlNode> optional(const std::string& key) const;
  // `optional(key)`, or the value of the key's former name `former` (so that
  // older files still read); both given is an error.
  std::optional<YamlNode> optional_renamed(const std::string& key, const std::string& former) const;
  // Fails on the first key not in `allowed` (at that key's line), with
  // " (did you mean 'x'?)" or, when nothing is close, the list of valid keys.
  void check_keys(const std::vector<std::string>& allowed) const;
  // Map entries in file order: (key, value).
  std::vector<std::pair<std::string, YamlNode>> entries() const;

  // Sequence access; fails unless this is a sequence.
  YamlNode at(std::size_t index) const;
  std::vector<YamlNode> elements() const;

  // Scalars; fail with "expected a number, got 'abc'" etc. as_double
  // accepts .inf/.nan spellings but `as_finite_double` rejects them.
  double as_double() const;
  double as_finite_double() const;
  long long as_int() const;
  bool as_bool() const;
  std::string as_string() const;

  // Value of an optional key, or the default.
  double get_double(const std::string& key, double fallback) const;
  double get_finite_double(const std::string& key, double fallback) const;
  long long get_int(const std::string& key, long long fallback) const;
  std::string get_string(const std::string& key, const std::string& fallback) const;
  bool get_bool(const std::string& key, bool fallback) const;

  std::vector<double> as_finite_double_vector() const;
  std::vector<std::string> as_string_vector() const;
  // A sequence of rows ([[..],[..]]); fails on ragged rows, non-finite
  // entries, or a shape other than rows x cols (-1 = any). Messages keep this
  // node's key path and name the row and column from 1, at the offending
  // line: "A: row 3 has 12 columns, expected 14",
  // "A: row 2, column 5: expected a finite number, got '.nan'",
  // "A: has 13 rows, expected 14 (one per state)" where `rows_meaning` =
  // "one per state". An empty list [] is accepted for a 0 x cols matrix.
  Eigen::MatrixXd as_matrix(int rows = -1, int cols = -1,
                            const std::string& rows_meaning = "") const;
  // The same shape checks, giving the entries themselves (rows of cells,
  // each at its own line with this node's key path) for a reader whose
  // entries are not all numbers; messages about a cell start with
  // cell_prefix(i, j) = "row i+1, column j+1: ".
  std::vector<std::vector<YamlNode>> as_matrix_cells(int rows = -1, int cols = -1,
                                                     const std::string& rows_meaning = "") const;
  static std::string cell_prefix(std::size_t row, std::size_t col);
  // A plain (unquoted) scalar that reads as a number: true and its value.
  bool read_number(double* value) const;

  const YAML::Node& raw() const { return node_; }

 private:
  YamlNode(YAML::Node node, std::shared_ptr<const std::string> source, std::string path);
  YamlNode child(YAML::Node node, const std::string& path_suffix) const;
  // Same node, reporting at `at`'s position (for keys and matrix entries).
  YamlNode located_at(const YAML::Node& at) const;
  // The value of `key` (nullopt when absent); fails when the key is repeated.
  std::optional<YamlNode> find(const std::string& key) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> source_;
  std::string path_;
  int line_ = 0;    // 1-based, 0 = unknown; falls back to the parent's
  int column_ = 0;
};

// Runs f(); an InputError it throws (a block's or the architecture's) is
// rethrown with `node`'s location in front, unless it already carries a
// location in the same file.
template <typename F>
auto rethrow_located(const YamlNode& node, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    const std::string message = e.what();
    if (message.rfind(node.source(), 0) == 0) throw;
    node.fail(message);
  }
}

}  // namespace aerotune::io
