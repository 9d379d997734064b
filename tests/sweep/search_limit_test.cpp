// The sweep's stopping rule against predicates whose limit is known.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "aerotune/core/error.hpp"
#include "aerotune/sweep/sweep.hpp"

namespace aerotune {
namespace {

struct Trial {
  double wn;
  std::string phase;
};

TEST(SearchLimit, StepsOutThenBisectsToTheTolerance) {
  const double limit = 1.737;  // good iff wn <= limit
  std::vector<Trial> trials;
  double first_bad = 0.0;
  const double good = search_limit(
      1.3, 0.1, 10.0, 0.05, 0.02,
      [&](double wn, const std::string& phase) {
        trials.push_back({wn, phase});
        return wn <= limit;
      },
      &first_bad);
  // Steps 1.3 .. 1.8 (the first bad), then bisection of [1.7, 1.8].
  ASSERT_GE(trials.size(), 6u);
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(trials[k].wn, 1.3 + 0.1 * k, 1e-12);
    EXPECT_EQ(trials[k].phase, "step");
  }
  // ceil(log2(0.1 / 0.02)) = 3 bisections.
  ASSERT_EQ(trials.size(), 9u);
  for (std::size_t k = 6; k < trials.size(); ++k) EXPECT_EQ(trials[k].phase, "bisect");
  EXPECT_LE(good, limit);
  EXPECT_GT(first_bad, limit);
  EXPECT_LE(first_bad - good, 0.02);
  EXPECT_NEAR(good, limit, 0.02);
}

TEST(SearchLimit, StartPastTheLimitStepsInward) {
  const double limit = 1.137;
  std::vector<Trial> trials;
  double first_bad = 0.0;
  const double good = search_limit(
      1.3, 0.1, 10.0, 0.05, 0.02,
      [&](double wn, const std::string& phase) {
        trials.push_back({wn, phase});
        return wn <= limit;
      },
      &first_bad);
  // 1.3 (bad), 1.2 and 1.1 inward (1.1 good), then bisection of [1.1, 1.2].
  ASSERT_EQ(trials.size(), 6u);
  EXPECT_EQ(trials[0].phase, "step");
  EXPECT_EQ(trials[1].phase, "inward");
  EXPECT_NEAR(trials[1].wn, 1.2, 1e-12);
  EXPECT_EQ(trials[2].phase, "inward");
  EXPECT_NEAR(trials[2].wn, 1.1, 1e-12);
  EXPECT_EQ(trials[3].phase, "bisect");
  EXPECT_LE(good, limit);
  EXPECT_GT(first_bad, limit);
  EXPECT_LE(first_bad - good, 0.02);
}

TEST(SearchLimit, NothingGoodAndNoLimitInRange) {
  double first_bad = 0.0;
  int calls = 0;
  const double none = search_limit(
      2.0, 0.5, 5.0, 0.5, 0.01, [&](double, const std::string&) { ++calls; return false; },
      &first_bad);
  EXPECT_TRUE(std::isnan(none));
  EXPECT_EQ(first_bad, 0.5);  // 2.0, then inward 1.5, 1.0, 0.5: all bad
  EXPECT_EQ(calls, 4);
  calls = 0;
  const double all = search_limit(
      2.0, 0.5, 5.0, 0.5, 0.01, [&](double, const std::string&) { ++calls; return true; },
      &first_bad);
  EXPECT_DOUBLE_EQ(all, 5.0);  // 2.0, 2.5, ..., 5.0: the range's end, no rounding drift
  EXPECT_TRUE(std::isnan(first_bad));
  EXPECT_EQ(calls, 7);
  EXPECT_THROW(search_limit(1.0, 0.0, 2.0, 0.5, 0.01,
                            [](double, const std::string&) { return true; }, nullptr),
               InputError);
}

}  // namespace
}  // namespace aerotune
