// ClosedLoopFrequencyResponse's sparse paths against its dense ones and
// against the closed-loop realisation: evaluate_entries (which solves only
// the columns of X its entries read, and none for an output that sees no
// plant) against evaluate() at the same point, and an evaluator whose outputs
// see no plant (no closure at all) against the closed loop and against
// finite differences. An evaluator that takes its plant responses over from
// another, and off-grid values served from the plant memo, against fresh
// evaluations.
#include <gtest/gtest.h>

#include <algorithm>
#include <complex>
#include <memory>
#include <random>
#include <utility>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "architecture/frequency_derivative_check.hpp"
#include "architecture/test_helpers.hpp"

namespace aerotune {
namespace {

constexpr double kTs = 0.01;

void randomise(Architecture& arch, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.05, 0.5);
  for (int i : arch.tunable_parameters()) arch.set_parameter(i, u01(rng));
}

const std::vector<std::string>& kInputs = testing::mixed_inputs();
const std::vector<std::string>& kOutputs = testing::mixed_outputs();

TEST(FrequencyEvaluator, EntriesMatchFullEvaluation) {
  Architecture arch = testing::reference_architecture();
  randomise(arch, 21);
  const std::vector<double> grid = logspace(0.05, 0.45 * 2 * M_PI / kTs, 23);
  ClosedLoopFrequencyResponse fr(arch, kInputs, kOutputs, grid);
  const auto requests = testing::mixed_entry_requests();
  std::vector<Eigen::MatrixXcd> full;
  std::vector<Eigen::MatrixXcd> values(requests.size());
  int compared = 0;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    // The sparse requests first, the full evaluation last: no request can
    // read scratch a previous call left at this point.
    for (std::size_t r : {1, 2, 0}) fr.evaluate_entries(static_cast<int>(k), requests[r], values[r]);
    fr.evaluate(static_cast<int>(k), full);
    for (std::size_t r = 0; r < requests.size(); ++r) {
      const auto& request = requests[r];
      const Eigen::MatrixXcd& entries = values[r];
      ASSERT_EQ(entries.rows(), static_cast<Eigen::Index>(request.size()));
      ASSERT_EQ(entries.cols(), arch.num_models());
      for (std::size_t e = 0; e < request.size(); ++e) {
        for (int m = 0; m < arch.num_models(); ++m) {
          const int o = request[e].first, i = request[e].second;
          const auto want = full[m](o, i);
          const auto got = entries(static_cast<Eigen::Index>(e), m);
          if (o == 4 || o == 5 || o == 7) {
            // A feedforward output is R_mv on both paths: the same number.
            EXPECT_EQ(got, want) << kOutputs[o] << " <- " << kInputs[i];
          } else {
            // The two paths round differently (a plant input is read off X;
            // evaluate() forms R_mv + R_my P X), and a cross-axis entry is
            // small by cancellation: relative to the whole transfer.
            const double scale = std::max(std::abs(want), full[m].norm());
            EXPECT_LE(std::abs(got - want), 1e-13 * scale)
                << kOutputs[o] << " <- " << kInputs[i] << " model " << m << " w " << grid[k];
          }
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 1000);
}

// A feedforward output sees its command only: the evaluator skips the
// closure. Its values against the closed-loop realisation (an independent
// path), its derivatives against finite differences.
TEST(FrequencyEvaluator, OutputThatSeesNoPlantMatchesClosedLoop) {
  Architecture arch = testing::reference_architecture();
  randomise(arch, 5);
  const std::vector<std::string> inputs = {"roll.cmd", "pitch.cmd"};
  const std::vector<std::string> outputs = {"roll.u_ff", "pitch.u_ff"};
  const std::vector<double> grid = {0.2, 3.0, 40.0, 250.0};
  ClosedLoopFrequencyResponse fr(arch, inputs, outputs, grid);
  std::vector<Eigen::MatrixXcd> out;
  for (int m = 0; m < arch.num_models(); ++m) {
    const StateSpace cl = arch.closed_loop(m, inputs, outputs);
    for (std::size_t k = 0; k < grid.size(); ++k) {
      fr.evaluate(static_cast<int>(k), out);
      const Eigen::MatrixXcd h = frequency_response_dense(cl, grid[k]);
      EXPECT_LT((out[m] - h).norm() / std::max(1.0, h.norm()), 1e-10) << m << " " << grid[k];
      EXPECT_GT(std::abs(h(0, 0)), 1e-6);   // not trivially zero
      EXPECT_LT(std::abs(h(0, 1)), 1e-12);  // roll's filter does not see pitch's command
      fr.evaluate_at(grid[k] * 1.3, out);
      const Eigen::MatrixXcd h_at = frequency_response_dense(cl, grid[k] * 1.3);
      EXPECT_LT((out[m] - h_at).norm() / std::max(1.0, h_at.norm()), 1e-10);
    }
  }
  const int nonzero = testing::expect_grid_derivatives_match_finite_differences(arch, fr, 1e-6);
  EXPECT_GT(nonzero, 10);  // the feedforward parameters a, b, c of two axes
}

// Built from another evaluator's plant responses (other channels, same
// architecture and grid): the same numbers, bit for bit, as one built alone,
// also after the source is gone.
TEST(FrequencyEvaluator, SharedPlantGridMatchesFreshEvaluator) {
  Architecture arch = testing::reference_architecture();
  randomise(arch, 8);
  const std::vector<double> grid = logspace(0.05, 0.45 * 2 * M_PI / kTs, 17);
  std::unique_ptr<ClosedLoopFrequencyResponse> source =
      std::make_unique<ClosedLoopFrequencyResponse>(arch, std::vector<std::string>{"dlat"},
                                                    std::vector<std::string>{"dlat"}, grid);
  ClosedLoopFrequencyResponse shared(*source, kInputs, kOutputs);
  source.reset();
  ClosedLoopFrequencyResponse fresh(arch, kInputs, kOutputs, grid);
  ASSERT_EQ(shared.grid(), grid);
  std::vector<Eigen::MatrixXcd> a, b;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    shared.evaluate(static_cast<int>(k), a);
    fresh.evaluate(static_cast<int>(k), b);
    for (int m = 0; m < arch.num_models(); ++m) {
      EXPECT_EQ(a[m], b[m]) << "model " << m << " w " << grid[k];
    }
  }
  shared.evaluate_at(7.0, a);
  fresh.evaluate_at(7.0, b);
  for (int m = 0; m < arch.num_models(); ++m) EXPECT_EQ(a[m], b[m]);
}

// An evaluator of one model (the goals' single-channel ones) gives that
// model's numbers of the all-models evaluator, values and derivatives, on
// and off the grid, and so does one that takes its plant over.
TEST(FrequencyEvaluator, OneModelMatchesThatModelOfAll) {
  Architecture arch = testing::reference_architecture();
  randomise(arch, 13);
  ASSERT_GE(arch.num_models(), 2);
  const std::vector<double> grid = logspace(0.05, 0.45 * 2 * M_PI / kTs, 9);
  ClosedLoopFrequencyResponse all(arch, kInputs, kOutputs, grid);
  const std::vector<int> params = arch.tunable_parameters();
  std::vector<Eigen::MatrixXcd> a, b;
  std::vector<std::vector<Eigen::MatrixXcd>> da, db;
  for (int m = 0; m < arch.num_models(); ++m) {
    ClosedLoopFrequencyResponse source(arch, m, {"dlat"}, {"phi"}, grid);
    ClosedLoopFrequencyResponse one(source, kInputs, kOutputs);
    ASSERT_EQ(one.num_models(), 1);
    for (std::size_t k = 0; k < grid.size(); ++k) {
      all.evaluate_with_derivatives(static_cast<int>(k), params, a, da);
      one.evaluate_with_derivatives(static_cast<int>(k), params, b, db);
      EXPECT_EQ(b[0], a[m]) << "model " << m << " w " << grid[k];
      for (std::size_t j = 0; j < params.size(); ++j) EXPECT_EQ(db[0][j], da[m][j]);
    }
    all.evaluate_with_derivatives_at(3.3, params, a, da);
    one.evaluate_with_derivatives_at(3.3, params, b, db);
    EXPECT_EQ(b[0], a[m]) << "model " << m;
    for (std::size_t j = 0; j < params.size(); ++j) EXPECT_EQ(db[0][j], da[m][j]);
    EXPECT_GT(b[0].norm(), 0.0);
  }
  EXPECT_THROW(ClosedLoopFrequencyResponse(arch, arch.num_models(), {"dlat"}, {"phi"}, grid),
               InputError);
  EXPECT_THROW(ClosedLoopFrequencyResponse(arch, -1, {"dlat"}, {"phi"}, grid), InputError);
}

// Off grid, the plant's response is kept for the last few frequencies, so
// the derivatives at a refined peak reuse it: the values and derivatives must
// be those of an evaluator that never saw the frequency, including after the
// memo has wrapped round.
TEST(FrequencyEvaluator, OffGridPlantMemoMatchesFreshEvaluation) {
  Architecture arch = testing::reference_architecture();
  randomise(arch, 13);
  const std::vector<int> params = arch.tunable_parameters();
  const std::vector<double> grid = {1.0};
  ClosedLoopFrequencyResponse memo(arch, kInputs, kOutputs, grid);
  std::vector<Eigen::MatrixXcd> out, want;
  std::vector<std::vector<Eigen::MatrixXcd>> dout, dwant;
  for (int round = 0; round < 3; ++round) {
    for (int i = 0; i < 40; ++i) {
      const double w = 0.3 + 0.7 * i;  // 40 frequencies: more than the memo holds
      memo.evaluate_at(w, out);
      if (i % 3 == 0) memo.evaluate_with_derivatives_at(w, params, out, dout);
      if (round == 2 && i % 7 == 0) {
        ClosedLoopFrequencyResponse fresh(arch, kInputs, kOutputs, grid);
        fresh.evaluate_with_derivatives_at(w, params, want, dwant);
        memo.evaluate_with_derivatives_at(w, params, out, dout);
        for (int m = 0; m < arch.num_models(); ++m) {
          EXPECT_EQ(out[m], want[m]) << "w " << w;
          for (std::size_t j = 0; j < params.size(); ++j) EXPECT_EQ(dout[m][j], dwant[m][j]);
        }
      }
    }
  }
}

// The grid evaluator keeps each block's response on the grid while the
// block's revision holds, and stops caching a block that keeps changing.
// After changes to fixed blocks (a notch, a command filter) and to tuned
// ones, more times than a block stays cached, every grid value must be that
// of an evaluator built after the change.
TEST(FrequencyEvaluator, GridBlockCacheFollowsParameterChanges) {
  Architecture arch = testing::reference_architecture();
  randomise(arch, 31);
  const std::vector<double> grid = logspace(0.05, 0.45 * 2 * M_PI / kTs, 11);
  ClosedLoopFrequencyResponse cached(arch, kInputs, kOutputs, grid);
  const int notch = arch.parameter_index("roll.wz");
  const int filter = arch.parameter_index("pitch.wn");
  const int gain = arch.tunable_parameters().front();
  std::vector<Eigen::MatrixXcd> got, want;
  for (int change = 0; change < 6; ++change) {
    for (std::size_t k = 0; k < grid.size(); ++k) cached.evaluate(static_cast<int>(k), got);
    if (change % 2 == 0) arch.set_parameter(notch, arch.parameter(notch).value * 1.05);
    if (change % 3 == 0) arch.set_parameter(filter, arch.parameter(filter).value * 1.1);
    arch.set_parameter(gain, arch.parameter(gain).value * 1.07);
    ClosedLoopFrequencyResponse fresh(arch, kInputs, kOutputs, grid);
    for (std::size_t k = 0; k < grid.size(); ++k) {
      cached.evaluate(static_cast<int>(k), got);
      fresh.evaluate(static_cast<int>(k), want);
      for (int m = 0; m < arch.num_models(); ++m) {
        EXPECT_EQ(got[m], want[m]) << "change " << change << " model " << m << " w " << grid[k];
      }
    }
  }
}

}  // namespace
}  // namespace aerotune
