// with_continuous_plants: the tuner's discretised plants swapped for the
// continuous models gives the same run at the samples (ZOH is exact there)
// and real motion between them, where the discrete plant only holds.
#include <gtest/gtest.h>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/sim/continuous_plants.hpp"
#include "aerotune/sim/hybrid_simulation.hpp"
#include "aerotune/io/model_file.hpp"
#include "support/reference_problem.hpp"
#include "sim/sim_test_helpers.hpp"

namespace aerotune {
namespace {

TEST(ContinuousPlants, SameSamplesAndRealIntersampleMotion) {
  const Architecture continuous_ref = testing::tuned_reference_architecture();
  // The tuner's form: each plant discretised (ZOH) before it enters the architecture.
  std::vector<StateSpace> models;
  std::vector<std::unique_ptr<Block>> discrete;
  std::vector<std::string> names;
  for (int m = 0; m < continuous_ref.num_models(); ++m) {
    const Model model = load_model_file(testing::source_path(
        std::vector<std::string>{"models/r50-hover.yaml", "models/r50-hover-soft-rotor.yaml",
                                 "models/r50-hover-stiff-rotor.yaml"}[m]));
    models.push_back(model.system);
    discrete.push_back(testing::plant_block(discretize(model.system, 0.01), 0.01));
    names.push_back(continuous_ref.model_name(m));
  }
  Architecture tuned(continuous_ref.diagram(), std::move(discrete), names);
  tuned.set_parameter_values(continuous_ref.parameter_values());
  tuned.set_parameter(tuned.parameter_index("roll.kP"), 0.45);  // must be carried over

  const Architecture sim = with_continuous_plants(tuned, models);
  EXPECT_EQ(sim.parameter_values(), tuned.parameter_values());
  EXPECT_EQ(sim.model_name(2), tuned.model_name(2));

  HybridSimulationOptions opt;
  opt.points_per_sample = 4;
  opt.rtol = 1e-11;
  opt.atol = 1e-13;
  opt.duration = 1.5;
  Eigen::MatrixXd exo = Eigen::MatrixXd::Zero(1, tuned.diagram().inputs.size());
  exo(0, 0) = 0.02;  // roll.cmd step at t = 0
  const HybridSimulationResult a = simulate_hybrid(tuned, 1, exo, opt);
  const HybridSimulationResult b = simulate_hybrid(sim, 1, exo, opt);
  EXPECT_EQ(a.cvode_steps, 0);
  EXPECT_GT(b.cvode_steps, 0);
  const Eigen::MatrixXd ya = a.at_samples(a.outputs), yb = b.at_samples(b.outputs);
  EXPECT_LT((ya - yb).cwiseAbs().maxCoeff(), 1e-8 * ya.cwiseAbs().maxCoeff());
  // Between samples 100 and 101: the discrete plant holds, the continuous one moves.
  const int p = 4;  // phi is output 0 of the R-50 models
  EXPECT_EQ(a.outputs(100 * p + 2, 0), a.outputs(100 * p, 0));
  EXPECT_NE(b.outputs(100 * p + 2, 0), b.outputs(100 * p, 0));

  EXPECT_THROW(with_continuous_plants(tuned, {models[0]}), InputError);
}

}  // namespace
}  // namespace aerotune
