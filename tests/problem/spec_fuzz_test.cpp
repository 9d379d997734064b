// The spec parser under seeded mutation (support/mutations.hpp), seeded with
// the reference spec: every mutated spec is assembled into a tuning problem
// (models read, architecture built, goals built) or refused with an error
// naming the spec, or the model file it refers to.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "aerotune/problem/tuning_spec.hpp"
#include "support/mutations.hpp"

namespace aerotune {
namespace {

TEST(SpecFuzz, ReferenceSpecMutations) {
  const std::string source = std::string(AEROTUNE_SOURCE_DIR) + "/specs/r50-inner-loop.yaml";
  std::ifstream in(source, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  const int rounds = 1500;
  int rejected = 0;
  const int accepted = testing::fuzz_parser(
      text.str(), source, rounds, 5, [&](const std::string& t) { parse_tuning_spec(t, source); },
      &rejected);
  EXPECT_GT(accepted, 0);
  EXPECT_GT(rejected, rounds / 10);
}

}  // namespace
}  // namespace aerotune
