// A quick read of the large number matrices of a YAML file. The located
// reader builds yaml-cpp's node tree, a heap node per number: a 2000-state
// model's A (4 million numbers) takes seconds and gigabytes that way. Only
// the plain layout is read here: a top-level key alone on its line ("A:",
// optionally a comment), then one row per line, "  - [x, y, ...]"
// (optionally a comment), every entry a YAML 1.2 / JSON decimal. A key
// laid out otherwise, or with an entry that is not such a number, is left
// in the text for the located reader, which reads it as before and reports
// its errors at their lines.
#pragma once

#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

namespace aerotune::io {

struct QuickMatrices {
  std::map<std::string, Eigen::MatrixXd> matrices;  // by key
  // The text with each read key written "key: []" and its rows blanked,
  // every line where it was (messages keep their line numbers).
  std::string text;
};

// The matrices under `keys` with at least `min_rows` rows (smaller ones
// stay in the text: their cost does not matter).
QuickMatrices read_quick_matrices(const std::string& text, const std::vector<std::string>& keys,
                                  std::size_t min_rows);

// YAML 1.2 core / JSON decimal: [-+]? (\.[0-9]+ | [0-9]+(\.[0-9]*)?) ([eE][-+]?[0-9]+)?
bool is_decimal(const std::string& s);

}  // namespace aerotune::io
