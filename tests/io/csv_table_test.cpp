// The one CSV reader: its rules (units in brackets, CRLF, a byte-order
// mark, blank lines, columns in any order) and its located errors.
#include "aerotune/io/csv_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>
#include <fstream>
#include <string>

#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

std::string message_of(const std::string& text, const std::vector<std::string>& names,
                       const std::string& increasing = "") {
  try {
    parse_csv_table(text, "rec.csv", names, increasing);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CsvTable, ReadsNamedColumnsWithUnitsInAnyOrder) {
  const std::string text =
      "\xEF\xBB\xBFt[s], dlat[-],p[rad/s]\r\n0,0.5,1e-3\r\n\r\n0.01,-0.25,2\r\n";
  const CsvTable t = parse_csv_table(text, "rec.csv", {"p", "t"}, "t");
  ASSERT_EQ(t.header.size(), 3u);
  EXPECT_EQ(t.header[0].name, "t");
  EXPECT_EQ(t.header[0].unit, "s");
  EXPECT_EQ(t.header[2].unit, "rad/s");
  ASSERT_EQ(t.rows(), 2);
  EXPECT_EQ(t.columns[0](0), 1e-3);
  EXPECT_EQ(t.columns[0](1), 2.0);
  EXPECT_EQ(t.columns[1](1), 0.01);
  EXPECT_EQ(t.lines[1], 4);
}

TEST(CsvTable, ErrorsNameTheLineAndTheColumn) {
  EXPECT_EQ(message_of("t,u,x\n0,1,2\n", {"t", "u", "y"}),
            "rec.csv:1: header has no column 'y' (did you mean 'x'?); expected a header naming "
            "t,u,y (got 't,u,x')");
  EXPECT_EQ(message_of("t,value\n0,1\n1,x\n", {"t", "value"}),
            "rec.csv:3: column 'value': 'x' is not a number");
  EXPECT_EQ(message_of("t,value\n0,1\n0,2\n", {"t", "value"}, "t"),
            "rec.csv:3: t = 0 does not increase (previous t = 0)");
  EXPECT_EQ(message_of("t,value\n0,1,2\n", {"t", "value"}), "rec.csv:2: 3 fields, the header has 2");
  EXPECT_EQ(message_of("t,value\n0,inf\n", {"t", "value"}),
            "rec.csv:2: column 'value': inf is not a finite number");
  EXPECT_EQ(message_of("\n\n", {"t"}), "rec.csv: empty file; expected a header naming t");
}

TEST(CsvTable, TextOptionalNumbersAndQuotedFields) {
  CsvRequest request;
  request.numbers = {"wn"};
  request.optional_numbers = {"t90"};
  request.text = {"goal", "ok"};
  const CsvTable t = parse_csv_columns(
      "ok,goal,wn,t90\ntrue,\"disk, \"\"roll\"\"\",1.5,inf\nfalse,plain,2,\n false , g ,3,nan\n", "s.csv", request);
  ASSERT_EQ(t.rows(), 3);
  EXPECT_EQ(t.columns[0](2), 3.0);
  EXPECT_EQ(t.columns[1](0), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(t.columns[1](1)));  // "" is missing, not 0
  EXPECT_TRUE(std::isnan(t.columns[1](2)));
  ASSERT_EQ(t.text.size(), 2u);
  EXPECT_EQ(t.text[0], (std::vector<std::string>{"disk, \"roll\"", "plain", "g"}));
  EXPECT_EQ(t.text[1], (std::vector<std::string>{"true", "false", "false"}));
  // A finite column still refuses what an optional one takes.
  request.numbers = {"t90"};
  request.optional_numbers = {};
  request.text = {};
  EXPECT_THROW(parse_csv_columns("t90\n\n1\ninf\n", "s.csv", request), InputError);
  // A missing text column is named like any other.
  request.text = {"stopped_by"};
  try {
    parse_csv_columns("t90,stopped\n1,x\n", "s.csv", request);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.csv:1: header has no column 'stopped_by' (did you mean 'stopped'?)"),
              std::string::npos)
        << e.what();
  }
}

TEST(CsvTable, CommandTable) {
  const std::string path = ::testing::TempDir() + "aerotune_command.csv";
  {
    std::ofstream f(path);
    f << "t,value\n0.5,0\n1.5,2\n";
  }
  const auto table = read_command_table(path);
  ASSERT_EQ(table.size(), 2u);
  EXPECT_EQ(table[1].first, 1.5);
  EXPECT_EQ(table[1].second, 2.0);
  {
    std::ofstream f(path);
    f << "time,value\n0,1\n";
  }
  EXPECT_THROW(read_command_table(path), InputError);
  {
    std::ofstream f(path);
    f << "t,value\n";
  }
  EXPECT_THROW(read_command_table(path), InputError);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace aerotune
