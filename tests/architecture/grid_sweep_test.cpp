// The whole-grid sweep (evaluate_entries_on_grid) against evaluate_entries
// at every grid point, bit for bit: sixteen points per lane group, a partial
// last group, requests of every shape, and parameter changes that take the
// controller blocks through the grid cache (fixed) and past it (tuned).
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <utility>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "architecture/test_helpers.hpp"

namespace aerotune {
namespace {

constexpr double kTs = 0.01;

bool same_bits(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(std::complex<double>) * a.size()) == 0;
}

TEST(GridSweep, MatchesPointByPointBitForBit) {
  Architecture arch = testing::reference_architecture();
  // Two whole lane groups and a partial one.
  const std::vector<double> grid = logspace(0.05, 0.45 * 2 * M_PI / kTs, 37);
  ClosedLoopFrequencyResponse fr(arch, testing::mixed_inputs(), testing::mixed_outputs(), grid);
  const auto requests = testing::mixed_entry_requests();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.05, 0.5);
  Eigen::MatrixXcd swept, point;
  int compared = 0;
  // Six parameter sets: the first changes find the tuned blocks in the grid
  // cache, the later ones compute them at every lane. One set has a gain at
  // exactly zero (a zero coefficient on every lane).
  for (int round = 0; round < 6; ++round) {
    for (int i : arch.tunable_parameters()) arch.set_parameter(i, u(rng));
    if (round == 4) arch.set_parameter(arch.tunable_parameters().front(), 0.0);
    for (const auto& request : requests) {
      fr.evaluate_entries_on_grid(request, swept);
      const auto ne = static_cast<Eigen::Index>(request.size());
      ASSERT_EQ(swept.rows(), static_cast<Eigen::Index>(grid.size()));
      ASSERT_EQ(swept.cols(), ne * arch.num_models());
      for (std::size_t k = 0; k < grid.size(); ++k) {
        fr.evaluate_entries(static_cast<int>(k), request, point);
        // Row k holds the point's entries model after model.
        Eigen::MatrixXcd row(ne, arch.num_models());
        for (int m = 0; m < arch.num_models(); ++m) {
          row.col(m) = swept.row(static_cast<Eigen::Index>(k)).segment(m * ne, ne).transpose();
        }
        EXPECT_TRUE(same_bits(row, point))
            << "round " << round << ", " << request.size() << " entries, point " << k << ":\n"
            << row << "\nagainst\n"
            << point;
        EXPECT_GT(point.norm(), 0.0);
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 6 * 3 * 37);
}

// Inputs at the analysis points only, as the goals' sweep has them: no
// command is injected, so the command filters' steps are left out of the
// program, and the sweep must skip their inputs.
TEST(GridSweep, SkipsTheStepsNoInputReaches) {
  Architecture arch = testing::reference_architecture();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.05, 0.5);
  const std::vector<std::string> inputs = {"dlat", "dlon", "dped", "dcol"};
  const std::vector<double> grid = logspace(0.05, 0.45 * 2 * M_PI / kTs, 20);
  ClosedLoopFrequencyResponse fr(arch, inputs, inputs, grid);
  const std::vector<std::pair<int, int>> request = {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {0, 1}};
  Eigen::MatrixXcd swept, point;
  for (int round = 0; round < 4; ++round) {
    for (int i : arch.tunable_parameters()) arch.set_parameter(i, u(rng));
    fr.evaluate_entries_on_grid(request, swept);
    const auto ne = static_cast<Eigen::Index>(request.size());
    for (std::size_t k = 0; k < grid.size(); ++k) {
      fr.evaluate_entries(static_cast<int>(k), request, point);
      for (int m = 0; m < arch.num_models(); ++m) {
        EXPECT_TRUE(same_bits(swept.row(static_cast<Eigen::Index>(k)).segment(m * ne, ne).transpose(),
                              point.col(m)))
            << "round " << round << " point " << k << " model " << m;
      }
    }
  }
}

TEST(GridSweep, RejectsAnEntryOutsideTheTransfer) {
  Architecture arch = testing::reference_architecture();
  ClosedLoopFrequencyResponse fr(arch, {"dlat"}, {"phi"}, {1.0, 2.0});
  Eigen::MatrixXcd out;
  EXPECT_THROW(fr.evaluate_entries_on_grid({{0, 1}}, out), InputError);
  EXPECT_THROW(fr.evaluate_entries_on_grid({{-1, 0}}, out), InputError);
}

}  // namespace
}  // namespace aerotune
