// The file parsers under seeded mutation (support/mutations.hpp), seeded
// with the shipped files: every mutated model (YAML and JSON), gains file
// and CSV record is accepted or refused with an error naming the file.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "aerotune/io/csv_table.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/io/model_file.hpp"
#include "support/mutations.hpp"

namespace aerotune {
namespace {

std::string shipped(const std::string& relative) {
  std::ifstream in(std::string(AEROTUNE_SOURCE_DIR) + "/" + relative, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_FALSE(text.str().empty()) << relative;
  return text.str();
}

void expect_both_outcomes(int accepted, int rejected, int rounds) {
  EXPECT_GT(accepted, 0) << "no mutation was accepted: the harness only breaks the file";
  EXPECT_GT(rejected, rounds / 10) << "almost every mutation was accepted";
}

TEST(ParserFuzz, ModelFilesYaml) {
  const int rounds = 3000;
  int rejected = 0;
  const int accepted = testing::fuzz_parser(
      shipped("models/r50-hover.yaml"), "fuzz/model.yaml", rounds, 1,
      [](const std::string& t) { parse_model(t, "fuzz/model.yaml"); }, &rejected);
  expect_both_outcomes(accepted, rejected, rounds);
}

TEST(ParserFuzz, ModelFilesJson) {
  const int rounds = 2000;
  int rejected = 0;
  const int accepted = testing::fuzz_parser(
      shipped("tests/fixtures/spec/r50-hover.json"), "fuzz/model.json", rounds, 2,
      [](const std::string& t) { parse_model(t, "fuzz/model.json"); }, &rejected);
  expect_both_outcomes(accepted, rejected, rounds);
}

TEST(ParserFuzz, GainsFiles) {
  const int rounds = 3000;
  int rejected = 0;
  const int accepted = testing::fuzz_parser(
      shipped("tests/fixtures/tune/r50.gains.yaml"), "fuzz/x.gains.yaml", rounds, 3,
      [](const std::string& t) { parse_gains_file(t, "fuzz/x.gains.yaml"); }, &rejected);
  expect_both_outcomes(accepted, rejected, rounds);
}

TEST(ParserFuzz, CsvRecords) {
  std::string record = "t[s],u[-],y[rad]\n";
  for (int k = 0; k < 200; ++k) {
    record += std::to_string(0.01 * k) + "," + ((k / 20) % 2 ? "0.3" : "-0.3") + "," +
              std::to_string(0.001 * k) + "\n";
  }
  const int rounds = 3000;
  int rejected = 0;
  const int accepted = testing::fuzz_parser(
      record, "fuzz/record.csv", rounds, 4,
      [](const std::string& t) { parse_csv_table(t, "fuzz/record.csv", {"t", "u", "y"}, "t"); },
      &rejected);
  expect_both_outcomes(accepted, rejected, rounds);
}

}  // namespace
}  // namespace aerotune
