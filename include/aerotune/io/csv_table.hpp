// Numeric tables in CSV files: a header row naming the columns, then rows
// of numbers. Every CSV the engine reads (flight and relay records,
// command tables) goes through this one reader, with one set of rules:
// - lines end in "\n" or "\r\n"; blank lines are skipped; fields are
//   trimmed of spaces and tabs;
// - a header field "name[unit]" names the column `name` with that unit (the
//   convention of `aerotune simulate`'s output); "name" alone has no unit;
// - every field of a requested column is a finite number; every row has as
//   many fields as the header;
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
  Eigen::Index rows() const { return static_cast<Eigen::Index>(lines.size()); }
};

// Reads the columns `names` of the CSV file at `path` (other columns are
// ignored); `increasing` ("" for none) must be one of `names`.
CsvTable read_csv_table(const std::string& path, const std::vector<std::string>& names,
                        const std::string& increasing = "");
// The same from text; `source` names it in messages.
CsvTable parse_csv_table(const std::string& text, const std::string& source,
                         const std::vector<std::string>& names, const std::string& increasing = "");

// A command table `t,value` (t in s, strictly increasing; at least one row).
std::vector<std::pair<double, double>> read_command_table(const std::string& path);

}  // namespace aerotune
