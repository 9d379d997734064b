#include "io/quick_matrices.hpp"

#include <cctype>
#include <charconv>
#include <cmath>

namespace aerotune::io {

bool is_decimal(const std::string& s) {
  std::size_t i = 0;
  const std::size_t n = s.size();
  if (i < n && (s[i] == '-' || s[i] == '+')) ++i;
  std::size_t digits = 0;
  while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '-' || s[i] == '+')) ++i;
    std::size_t exponent_digits = 0;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++exponent_digits;
    if (exponent_digits == 0) return false;
  }
  return i == n;
}

namespace {

struct Line {
  std::size_t begin, end;  // [begin, end) without the newline
};

bool blank_or_comment(const std::string& text, std::size_t at, std::size_t end) {
  while (at < end && (text[at] == ' ' || text[at] == '\t' || text[at] == '\r')) ++at;
  return at == end || text[at] == '#';
}

// "  - [x, y, ...]" with an optional comment: its numbers appended to
// `values`, their count in `count`. False for any other line.
bool read_row(const std::string& text, const Line& line, std::vector<double>& values,
              std::size_t& count) {
  std::size_t at = line.begin;
  while (at < line.end && text[at] == ' ') ++at;
  if (at == line.begin || at + 1 >= line.end || text[at] != '-' || text[at + 1] != ' ') return false;
  at += 2;
  while (at < line.end && text[at] == ' ') ++at;
  if (at >= line.end || text[at] != '[') return false;
  ++at;
  const std::size_t close = text.find(']', at);
  if (close == std::string::npos || close >= line.end) return false;
  if (!blank_or_comment(text, close + 1, line.end)) return false;
  count = 0;
  std::string token;
  while (at < close) {
    std::size_t comma = text.find(',', at);
    if (comma == std::string::npos || comma > close) comma = close;
    std::size_t first = at, last = comma;
    while (first < last && text[first] == ' ') ++first;
    while (last > first && text[last - 1] == ' ') --last;
    if (first == last) {
      if (count == 0 && comma == close) break;  // "[]" or "[ ]"
      return false;
    }
    token.assign(text, first, last - first);
    if (!is_decimal(token)) return false;
    const char* begin = token.data() + (token[0] == '+' ? 1 : 0);
    double value = 0.0;
    const auto result = std::from_chars(begin, token.data() + token.size(), value);
    if (result.ec != std::errc() || result.ptr != token.data() + token.size() || !std::isfinite(value)) {
      return false;
    }
    values.push_back(value);
    ++count;
    at = comma + 1;
  }
  return true;
}

}  // namespace

QuickMatrices read_quick_matrices(const std::string& text, const std::vector<std::string>& keys,
                                  std::size_t min_rows) {
  QuickMatrices out;
  std::vector<Line> lines;
  for (std::size_t at = 0; at <= text.size();) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    lines.push_back({at, end});
    at = end + 1;
  }
  std::vector<char> blank(lines.size(), 0);
  std::vector<std::pair<std::size_t, std::string>> written;  // key lines rewritten
  for (const std::string& key : keys) {
    // The key at column 0, alone on its line, exactly once.
    std::size_t found = lines.size(), seen = 0;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const Line& l = lines[i];
      if (text.compare(l.begin, key.size(), key) != 0 || l.begin + key.size() >= l.end ||
          text[l.begin + key.size()] != ':') {
        continue;
      }
      ++seen;
      if (blank_or_comment(text, l.begin + key.size() + 1, l.end)) found = i;
    }
    if (seen != 1 || found == lines.size()) continue;
    std::vector<double> values;
    std::size_t rows = 0, cols = 0, count = 0, i = found + 1;
    bool ok = true;
    for (; i < lines.size(); ++i) {
      const Line& l = lines[i];
      if (l.begin < l.end && text[l.begin] != ' ') break;  // the next top-level key
      if (blank_or_comment(text, l.begin, l.end)) {
        // A blank line or a comment ends the rows only when a key follows.
        continue;
      }
      if (!read_row(text, l, values, count) || (rows > 0 && count != cols)) {
        ok = false;
        break;
      }
      cols = count;
      ++rows;
    }
    if (!ok || rows < min_rows) continue;
    Eigen::MatrixXd m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t c = 0; c < cols; ++c) {
        m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = values[r * cols + c];
      }
    }
    out.matrices[key] = std::move(m);
    for (std::size_t j = found + 1; j < i; ++j) blank[j] = 1;
    written.emplace_back(found, key + ": []");
  }
  // The text again, line by line.
  std::vector<const std::string*> replacement(lines.size(), nullptr);
  for (const auto& [line, content] : written) replacement[line] = &content;
  out.text.reserve(text.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (replacement[i]) {
      out.text += *replacement[i];
    } else if (!blank[i]) {
      out.text.append(text, lines[i].begin, lines[i].end - lines[i].begin);
    }
    if (lines[i].end < text.size()) out.text += '\n';
  }
  return out;
}

}  // namespace aerotune::io
