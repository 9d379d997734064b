// The reference tune's gains, bit for bit: from the spec's start on one
// thread, and from its eight seeded starts on one and on two threads,
// against the %a fixture of tests/fixtures/tune/make_reference_gains.sh.
// A change meant to move no number must leave every bit of these.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/tune/tune.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

// run -> parameter -> value, from the fixture's "run name hexfloat" lines.
std::map<std::string, std::map<std::string, double>> read_fixture() {
  std::ifstream in(std::string(AEROTUNE_SOURCE_DIR) + "/tests/fixtures/tune/reference-gains.txt");
  EXPECT_TRUE(in.good());
  std::map<std::string, std::map<std::string, double>> runs;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string run, name, hex;
    fields >> run >> name >> hex;
    runs[run][name] = std::strtod(hex.c_str(), nullptr);
  }
  return runs;
}

std::string hex(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%a", v);
  return text;
}

void expect_fixture_bits(const std::string& run, int starts, int threads) {
  const auto fixture = read_fixture();
  ASSERT_EQ(fixture.count(run), 1U) << run;
  const TuningSpec& spec = testing::reference_spec();
  Architecture architecture = build_architecture(spec);
  const auto goals = make_spec_goals(spec, architecture);
  TuneOptions options = spec.tuning;
  options.starts = starts;
  options.threads = threads;
  const TuneResult result = tune(architecture, goals, options, spec.goal_context);
  const auto& expected = fixture.at(run);
  ASSERT_EQ(static_cast<int>(expected.size()), architecture.num_parameters());
  for (int p = 0; p < architecture.num_parameters(); ++p) {
    const std::string& name = architecture.parameter_ref(p).name;
    ASSERT_EQ(expected.count(name), 1U) << name;
    EXPECT_EQ(hex(result.parameters(p)), hex(expected.at(name))) << run << ": " << name;
  }
}

TEST(ReferenceGains, OneStartIsTheFixtureBitForBit) { expect_fixture_bits("one-start", 1, 1); }

TEST(ReferenceGains, EightStartsAreTheFixtureBitForBitOnOneThread) {
  expect_fixture_bits("eight-starts", 8, 1);
}

TEST(ReferenceGains, EightStartsAreTheFixtureBitForBitOnTwoThreads) {
  expect_fixture_bits("eight-starts", 8, 2);
}

}  // namespace
}  // namespace aerotune
