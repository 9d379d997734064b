// Numeric tables in CSV files: a header row naming the columns, then rows
// of numbers. Every CSV the engine reads (flight and relay records,
// command tables) goes through this one reader, with one set of rules:
// - lines end in "\n" or "\r\n"; blank lines are skipped; fields are
//   trimmed of spaces and tabs;
// - a header field "name[unit]" names the column `name` with that unit (the
//   convention of `aerotune simulate`'s output); "name" alone has no unit;
// - every field of a requested column is a finite number; every row has as
//   many fields as the header; a field in double quotes may hold commas
//   ("" inside it is one quote);
// - the `increasing` column, if named, strictly increases row by row.
// Errors are InputError "file:line: what is wrong", a missing column with
// the nearest header name.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace aerotune {

struct CsvColumn {
  std::string name;  // without the unit
  std::string unit;  // "" when the header gives none
};

struct CsvTable {
  std::string path;
  std::vector<CsvColumn> header;  // every header field, in file order
  // The requested columns, in the order requested: columns[c](row).
  std::vector<Eigen::VectorXd> columns;
  std::vector<int> lines;  // each row's line in the file
  int header_line = 0;
  // The requested text columns (read_csv_columns), in the order requested:
  // text[c][row], unquoted.
  std::vector<std::vector<std::string>> text;
  Eigen::Index rows() const { return static_cast<Eigen::Index>(lines.size()); }
};

// Reads the columns `names` of the CSV file at `path` (other columns are
// ignored); `increasing` ("" for none) must be one of `names`.
CsvTable read_csv_table(const std::string& path, const std::vector<std::string>& names,
                        const std::string& increasing = "");
// The same from text; `source` names it in messages.
CsvTable parse_csv_table(const std::string& text, const std::string& source,
                         const std::vector<std::string>& names, const std::string& increasing = "");

// What read_csv_columns reads: columns by kind, each column named once.
struct CsvRequest {
  std::vector<std::string> numbers;  // finite numbers
  // Numbers that may be missing or unbounded, as the engine's own tables
  // write them: "" and "nan" read as NaN, "inf" and "-inf" as infinities.
  std::vector<std::string> optional_numbers;
  std::vector<std::string> text;  // any text
  std::string increasing;         // "" or one of `numbers`
};

// The columns of `request`: CsvTable::columns holds `numbers` then
// `optional_numbers`, CsvTable::text the text columns.
CsvTable read_csv_columns(const std::string& path, const CsvRequest& request);
CsvTable parse_csv_columns(const std::string& text, const std::string& source,
                           const CsvRequest& request);

// A command table `t,value` (t in s, strictly increasing; at least one row).
std::vector<std::pair<double, double>> read_command_table(const std::string& path);

}  // namespace aerotune
