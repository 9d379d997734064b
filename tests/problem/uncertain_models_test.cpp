// A spec naming a parametric model with `samples: N`: the samples are the
// model at the draws lti/model_parameter.hpp gives, and a model without
// uncertainty cannot be sampled.
#include <gtest/gtest.h>

#include <string>

#include "aerotune/core/error.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "io/io_test_helpers.hpp"

namespace aerotune {
namespace {

using testing::error_of;
using testing::read;
using testing::source;

std::string reference_with_models(const std::string& models) {
  std::string text = read(source("specs/r50-inner-loop.yaml"));
  const auto begin = text.find("models:\n");
  const auto end = text.find("\narchitecture:");
  text.replace(begin, end - begin, models);
  return text;
}

TEST(UncertainModels, SamplesAreDrawsOfTheParametricModel) {
  const TuningSpec s = parse_tuning_spec(
      reference_with_models("models:\n  - {name: nominal, file: ../models/r50-hover.yaml, "
                            "samples: 3, seed: 5}\n"),
      source("specs/x.yaml"));
  ASSERT_EQ(s.models.size(), 4u);
  EXPECT_EQ(s.models[0].name, "nominal");
  EXPECT_EQ(s.models[0].sample_index, 0);
  const ParametricStateSpace& structure = *s.models[0].model.parametric;
  for (int k = 1; k <= 3; ++k) {
    const SpecModel& m = s.models[k];
    EXPECT_EQ(m.name, "nominal-sample-" + std::to_string(k));
    EXPECT_EQ(m.sample_index, k);
    const Eigen::VectorXd drawn = sample_parameter_values(structure.parameters(), 5, k);
    EXPECT_EQ(m.model.parametric->values(), drawn);
    EXPECT_EQ(m.model.system.a(), structure.evaluate(drawn).a());
    // Only the uncertain parameters move, each inside its range.
    for (int i = 0; i < structure.num_parameters(); ++i) {
      const ModelParameter& p = structure.parameters()[i];
      if (!p.uncertain()) {
        EXPECT_EQ(drawn[i], p.value);
      } else {
        EXPECT_NE(drawn[i], p.value);
        EXPECT_GE(drawn[i], p.uncertainty.lower);
        EXPECT_LE(drawn[i], p.uncertainty.upper);
      }
    }
  }
  const Architecture a = build_architecture(s);
  EXPECT_EQ(a.num_models(), 4);
}

TEST(UncertainModels, WorstCaseEntry) {
  const TuningSpec s = parse_tuning_spec(
      reference_with_models("models:\n  - {name: nominal, file: ../models/r50-hover.yaml, "
                            "uncertainty: worst-case}\n"),
      source("specs/x.yaml"));
  ASSERT_EQ(s.models.size(), 1u);
  EXPECT_TRUE(s.models[0].worst_case);
  const std::string where = source("specs/x.yaml");
  EXPECT_EQ(error_of([&] {
              parse_tuning_spec(reference_with_models("models:\n  - {file: ../models/r50-hover.yaml, "
                                                      "uncertainty: worst-cse}\n"),
                                where);
            }),
            where + ":14: models[0].uncertainty: unknown uncertainty handling 'worst-cse' (did you "
                    "mean 'worst-case'?) (worst-case; or samples: N)");
  EXPECT_EQ(error_of([&] {
              parse_tuning_spec(reference_with_models("models:\n  - {file: ../models/r50-hover-soft-rotor.yaml, "
                                                      "uncertainty: worst-case}\n"),
                                where);
            }),
            where + ":14: models[0].uncertainty: model 'r50-hover-soft-rotor' (" +
                source("models/r50-hover-soft-rotor.yaml") + ") has no uncertain parameters to search");
}

TEST(UncertainModels, Errors) {
  const std::string where = source("specs/x.yaml");
  EXPECT_EQ(error_of([&] {
              parse_tuning_spec(reference_with_models(
                                    "models:\n  - {name: soft, file: ../models/r50-hover-soft-rotor.yaml, "
                                    "samples: 3}\n"),
                                where);
            }),
            where + ":14: models[0].samples: model 'soft' (" + source("models/r50-hover-soft-rotor.yaml") +
                ") has no uncertain parameters to sample");
  EXPECT_EQ(error_of([&] {
              parse_tuning_spec(reference_with_models(
                                    "models:\n  - {file: ../models/r50-hover.yaml, sampels: 3}\n"),
                                where);
            }),
            where + ":14: models[0]: unknown key 'sampels' (did you mean 'samples'?)");
}

}  // namespace
}  // namespace aerotune
