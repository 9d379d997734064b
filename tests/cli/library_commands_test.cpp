// `aerotune blocks` and `aerotune goals`: one line per kind, in the
// registry's order, and a block's reference with its options and
// parameters; an unknown name exits 2 with the nearest name.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "aerotune/blocks/factory.hpp"
#include "aerotune/goals/goal_factory.hpp"
#include "cli/run_cli.hpp"

namespace aerotune {
namespace {

using testing::run_cli;

std::vector<std::string> first_words(const std::string& text) {
  std::vector<std::string> words;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line) && !line.empty();) words.push_back(line.substr(0, line.find(' ')));
  return words;
}

TEST(LibraryCommands, BlocksListsEveryTypeOnALine) {
  const auto r = run_cli({"blocks"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(first_words(r.out), block_type_names());
}

TEST(LibraryCommands, BlocksTypePrintsItsReference) {
  const auto r = run_cli({"blocks", "pid"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* text : {"inputs:  e_angle, e_rate, aw", "derivative_filter (default none; none | Tf | N)",
                           "form (default errors; errors | two_dof)", "kaw = 10 1/s (fixed)",
                           "D(z) = 1/(Tf + F_D(z))"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << text << "\n" << r.out;
  }
  const auto bad = run_cli({"blocks", "lowpass"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("did you mean 'low_pass'"), std::string::npos) << bad.err;
}

TEST(LibraryCommands, GoalsListsEveryKindOnALine) {
  const auto r = run_cli({"goals"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(first_words(r.out), goal_kinds());
  const auto one = run_cli({"goals", "actuator_use"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_NE(one.out.find("docs/goals.md#actuator_use"), std::string::npos) << one.out;
  const auto bad = run_cli({"goals", "overshot"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("did you mean 'overshoot'"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace aerotune
