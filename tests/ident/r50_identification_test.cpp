// The identification flight (r50_flight_test.hpp): the
// bare-airframe on-axis responses from the joint input-output method held
// against the model's exact response at the samples (its ZOH
// discretisation, which is what sampled records of a held actuator
// measure).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "aerotune/lti/discretize.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "ident/r50_flight_test.hpp"

namespace aerotune {
namespace {

using testing::kActuators;
using testing::kOutputs;

TEST(R50Identification, JioOnAxisResponsesMatchTheModelWithinTheirRandomError) {
  const FrfResult& r = testing::r50_flight_test();
  const StateSpace plant = discretize(testing::reference_spec().models[0].model.system, 0.01);
  const FrequencyResponseEvaluator exact(plant);
  for (std::size_t i = 0; i < 4; ++i) {
    const FrfPair& p = r.pairs[i * kOutputs.size() + i];
    ASSERT_EQ(p.input, kActuators[i]);
    ASSERT_EQ(p.output, kOutputs[i]);
    EXPECT_EQ(p.method, FrfMethod::kJio);
    const int in = plant.input_index(kActuators[i]);
    const int out = plant.output_index(kOutputs[i]);
    const auto truth = [&](double hz) { return exact.at_rad_s(kTwoPi * hz)(out, in); };
    // Conditioned estimates: against 1.5 times their random error, as in
    // frequency_response_estimate_test.cpp.
    testing::expect_within_random_error(testing::agreement(p, r.frequencies_hz, truth, 0.6, 1.5),
                                        p.output + "/" + p.input, 15);
  }
}

}  // namespace
}  // namespace aerotune
