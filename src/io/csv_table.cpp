#include "aerotune/io/csv_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/core/text.hpp"
#include "aerotune/io/text_file.hpp"

namespace aerotune {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// Fields separated by commas; a field that starts with a double quote runs
// to the closing quote ("" inside is one quote), commas included.
std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t begin = line.find_first_not_of(" \t", start);
    if (begin != std::string::npos && line[begin] == '"') {
      std::string field;
      std::size_t i = begin + 1;
      for (; i < line.size(); ++i) {
        if (line[i] != '"') {
          field += line[i];
        } else if (i + 1 < line.size() && line[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          break;
        }
      }
      out.push_back(field);
      const std::size_t comma = line.find(',', i);
      if (comma == std::string::npos) return out;
      start = comma + 1;
      continue;
    }
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos
                                                                     : comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

CsvColumn parse_column(const std::string& field) {
  CsvColumn c;
  const auto open = field.find('[');
  if (open != std::string::npos && !field.empty() && field.back() == ']') {
    c.name = trim(field.substr(0, open));
    c.unit = field.substr(open + 1, field.size() - open - 2);
  } else {
    c.name = field;
  }
  return c;
}

// The shortest text that reads back to the same double.
std::string exact(double v) { return fmt::format("{}", v); }

}  // namespace

CsvTable parse_csv_columns(const std::string& text, const std::string& source,
                           const CsvRequest& request) {
  std::vector<std::string> names = request.numbers;
  names.insert(names.end(), request.optional_numbers.begin(), request.optional_numbers.end());
  const std::size_t num_numeric = names.size();
  const std::size_t num_finite = request.numbers.size();
  names.insert(names.end(), request.text.begin(), request.text.end());
  const std::string& increasing = request.increasing;
  CsvTable table;
  table.path = source;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  const auto next_line = [&]() {
    while (std::getline(in, line)) {
      ++line_no;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 BOM
      if (!trim(line).empty()) return true;
    }
    return false;
  };
  const std::string expected = join(names, ",");
  if (!next_line()) {
    throw InputError(fmt::format("{}: empty file; expected a header naming {}", source, expected));
  }
  table.header_line = line_no;
  std::vector<std::string> header_names;
  for (const std::string& field : split_fields(line)) {
    table.header.push_back(parse_column(field));
    header_names.push_back(table.header.back().name);
  }
  std::vector<int> index;
  for (const std::string& name : names) {
    const auto it = std::find(header_names.begin(), header_names.end(), name);
    if (it == header_names.end()) {
      // Suggest only among columns not requested themselves.
      std::vector<std::string> others;
      for (const auto& h : header_names) {
        if (std::find(names.begin(), names.end(), h) == names.end()) others.push_back(h);
      }
      throw InputError(fmt::format("{}:{}: header has no column '{}'{}; expected a header naming "
                                   "{} (got '{}')",
                                   source, line_no, name, did_you_mean(name, others), expected,
                                   trim(line)));
    }
    index.push_back(static_cast<int>(it - header_names.begin()));
  }
  const int order =
      increasing.empty()
          ? -1
          : static_cast<int>(std::find(names.begin(), names.end(), increasing) - names.begin());
  std::vector<std::vector<double>> values(num_numeric);
  table.text.resize(names.size() - num_numeric);
  while (next_line()) {
    const std::vector<std::string> f = split_fields(line);
    if (f.size() != table.header.size()) {
      throw InputError(fmt::format("{}:{}: {} fields, the header has {}", source, line_no, f.size(),
                                   table.header.size()));
    }
    for (std::size_t c = 0; c < names.size(); ++c) {
      const std::string& field = f[static_cast<std::size_t>(index[c])];
      if (c >= num_numeric) {
        table.text[c - num_numeric].push_back(field);
        continue;
      }
      if (c >= num_finite && (field.empty() || field == "nan" || field == "inf" || field == "-inf")) {
        values[c].push_back(field == "inf"    ? std::numeric_limits<double>::infinity()
                            : field == "-inf" ? -std::numeric_limits<double>::infinity()
                                              : std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(field.c_str(), &end);
      if (field.empty() || end != field.c_str() + field.size()) {
        throw InputError(fmt::format("{}:{}: column '{}': '{}' is not a number", source, line_no,
                                     names[c], field));
      }
      if (!std::isfinite(v)) {
        throw InputError(fmt::format("{}:{}: column '{}': {} is not a finite number", source,
                                     line_no, names[c], field));
      }
      if (static_cast<int>(c) == order && !values[c].empty() && !(v > values[c].back())) {
        throw InputError(fmt::format("{}:{}: {} = {} does not increase (previous {} = {})", source,
                                     line_no, names[c], field, names[c], exact(values[c].back())));
      }
      values[c].push_back(v);
    }
    table.lines.push_back(line_no);
  }
  for (auto& column : values) {
    table.columns.push_back(
        Eigen::Map<const Eigen::VectorXd>(column.data(), static_cast<Eigen::Index>(column.size())));
  }
  return table;
}

CsvTable parse_csv_table(const std::string& text, const std::string& source,
                         const std::vector<std::string>& names, const std::string& increasing) {
  CsvRequest request;
  request.numbers = names;
  request.increasing = increasing;
  return parse_csv_columns(text, source, request);
}

CsvTable read_csv_columns(const std::string& path, const CsvRequest& request) {
  return parse_csv_columns(read_text_file(path, "CSV file"), path, request);
}

CsvTable read_csv_table(const std::string& path, const std::vector<std::string>& names,
                        const std::string& increasing) {
  return parse_csv_table(read_text_file(path, "CSV file"), path, names, increasing);
}

std::vector<std::pair<double, double>> read_command_table(const std::string& path) {
  const CsvTable table = read_csv_table(path, {"t", "value"}, "t");
  if (table.rows() == 0) {
    throw InputError(fmt::format("{}:{}: no command points after the header", path,
                                 table.header_line));
  }
  std::vector<std::pair<double, double>> points;
  for (Eigen::Index k = 0; k < table.rows(); ++k) {
    points.emplace_back(table.columns[0](k), table.columns[1](k));
  }
  return points;
}

}  // namespace aerotune
