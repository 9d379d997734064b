// Fit-structure files (delays, pairs, stage) and the model-file writer:
// each bad structure's location and message, and a written model read back
// to the same bits.
#include "aerotune/io/fit_structure.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "aerotune/core/error.hpp"
#include "aerotune/io/model_file.hpp"
#include "io/io_test_helpers.hpp"

namespace aerotune {
namespace {

using ::testing::HasSubstr;
using testing::error_of;

// Line numbers:
const char* const kStructure =
    "format: aerotune-model/1\n"                                         // 1
    "name: roll\n"                                                       // 2
    "sample_time: 0\n"                                                   // 3
    "states: [p, b]\n"                                                   // 4
    "inputs: [dlat, dped]\n"                                             // 5
    "outputs: [p, r]\n"                                                  // 6
    "parameters:\n"                                                      // 7
    "  Lb: {value: 150, lower: 0}\n"                                     // 8
    "  tau_f: {value: 0.05, lower: 0.001}\n"                             // 9
    "  Blat: {value: 0.14, stage: time}\n"                               // 10
    "  g: {value: 2, free: false}\n"                                     // 11
    "  tau: {value: 0.02, lower: 0}\n"                                   // 12
    "A: [[0, Lb], [-1, -1/tau_f]]\n"                                     // 13
    "B: [[0, 0], [Blat/tau_f, 0]]\n"                                     // 14
    "C: [[1, 0], [0, g]]\n"                                              // 15
    "delays:\n"                                                          // 16
    "  dlat: {parameter: tau, pade_order: 3}\n"                          // 17
    "pairs:\n"                                                           // 18
    "  - {input: dlat, output: p, from_hz: 0.1, to_hz: 5}\n"             // 19
    "  - {input: dped, output: r}\n";                                    // 20

std::string with_line(int line, const std::string& text) { return testing::replace_line(kStructure, line, text); }

std::string structure_error(const std::string& text) {
  return error_of([&] { parse_fit_structure(text, "s.yaml"); });
}

TEST(FitStructure, ReadsDelaysPairsAndStages) {
  const FitStructure s = parse_fit_structure(kStructure, "s.yaml");
  ASSERT_EQ(s.delays.size(), 1u);
  EXPECT_EQ(s.delays[0].delay.input, 0);
  EXPECT_EQ(s.delays[0].delay.parameter, 4);
  EXPECT_EQ(s.delays[0].delay.order, 3);
  EXPECT_EQ(s.input_delays(), (std::vector<int>{4, -1}));
  ASSERT_EQ(s.pairs.size(), 2u);
  EXPECT_EQ(s.pairs[0].output, "p");
  EXPECT_DOUBLE_EQ(s.pairs[0].from_hz, 0.1);
  EXPECT_DOUBLE_EQ(s.pairs[0].to_hz, 5.0);
  EXPECT_EQ(s.pairs[1].from_hz, 0.0);
  EXPECT_TRUE(std::isinf(s.pairs[1].to_hz));
  EXPECT_THAT(s.pairs[1].location, HasSubstr("s.yaml:20"));
  const auto& ps = s.model.parametric->parameters();
  EXPECT_EQ(ps[2].stage, FitStage::kTime);
  EXPECT_EQ(ps[0].stage, FitStage::kFrequency);
  EXPECT_FALSE(ps[3].free);
}

TEST(FitStructure, BadStructuresNameFileLineAndTheNearestName) {
  EXPECT_THAT(structure_error(with_line(13, "A: [[0, Lbb], [-1, -1/tau_f]]")),
              HasSubstr("s.yaml:13: A: row 1, column 2: unknown parameter 'Lbb' (did you mean 'Lb'?)"));
  EXPECT_THAT(structure_error(with_line(13, "A: [[0, Lb, 0], [-1, -1/tau_f, 0]]")),
              HasSubstr("s.yaml:13: A: row 1 has 3 columns, expected 2"));
  EXPECT_THAT(structure_error(with_line(14, "B: [[0, 0]]")), HasSubstr("s.yaml:14: B: has 1 row, expected 2"));
  EXPECT_THAT(structure_error(with_line(17, "  dlat: {parameter: tua}")),
              HasSubstr("s.yaml:17: delays.dlat.parameter: unknown parameter 'tua' (did you mean 'tau'?)"));
  EXPECT_THAT(structure_error(with_line(17, "  dlt: tau")),
              HasSubstr("s.yaml:17: delays.dlt: the model has no input 'dlt' (did you mean 'dlat'?)"));
  EXPECT_THAT(structure_error(with_line(17, "  dlat: tau_f")), HasSubstr("appears in a matrix too"));
  EXPECT_THAT(structure_error(with_line(17, "  dlat: {parameter: tau, pade_order: 12}")),
              HasSubstr("s.yaml:17: delays.dlat.pade_order: must be an integer in [1, 8], got 12"));
  EXPECT_THAT(structure_error(with_line(19, "  - {input: dlat, output: q}")),
              HasSubstr("s.yaml:19: pairs[0].output: the model has no output 'q' (did you mean 'p'?)"));
  EXPECT_THAT(structure_error(with_line(19, "  - {input: dlat, output: p, from_hz: 5, to_hz: 1}")),
              HasSubstr("s.yaml:19: pairs[0]: expected 0 <= from_hz < to_hz, got 5 and 1"));
  EXPECT_THAT(structure_error(with_line(20, "  - {input: dlat, output: p}")), HasSubstr("listed twice"));
  EXPECT_THAT(structure_error(with_line(10, "  Blat: {value: 0.14, stage: tme}")),
              HasSubstr("s.yaml:10: parameters.Blat.stage: expected 'frequency'"));
  EXPECT_THAT(structure_error(with_line(12, "  tau: {value: 0.02, lower: 0}\n  unused: 3")),
              HasSubstr("free parameter 'unused' appears in no matrix"));
  const std::string no_pairs = std::string(kStructure).substr(0, std::string(kStructure).find("pairs:"));
  EXPECT_THAT(structure_error(no_pairs), HasSubstr("s.yaml:1: missing key 'pairs'"));
  // A model file is no structure: it rejects the fit-only keys.
  EXPECT_THAT(error_of([&] { parse_model(kStructure, "m.yaml"); }),
              HasSubstr("m.yaml:17: delays: 'delays' belongs to a fit structure"));
}

TEST(ModelFileText, ReadsBackToTheSameModelBitForBit) {
  const Model original = load_model_file(testing::source("models/r50-hover.yaml"));
  const std::string text = model_file_text(original, "a header\nof two lines");
  EXPECT_EQ(text.rfind("# a header\n# of two lines\nformat: aerotune-model/1\n", 0), 0u) << text.substr(0, 80);
  const Model back = parse_model(text, "back.yaml");
  EXPECT_EQ(back.name, original.name);
  EXPECT_EQ(back.metadata.extra, original.metadata.extra);
  EXPECT_EQ(back.metadata.source, original.metadata.source);
  EXPECT_EQ(back.input_descriptions, original.input_descriptions);
  ASSERT_TRUE(back.parametric.has_value());
  EXPECT_EQ(back.parametric->parameter_names(), original.parametric->parameter_names());
  EXPECT_EQ(back.parametric->values(), original.parametric->values());
  EXPECT_EQ(back.parametric->entries().size(), original.parametric->entries().size());
  for (int k = 0; k < original.parametric->num_parameters(); ++k) {
    const ModelParameter& a = original.parametric->parameters()[static_cast<std::size_t>(k)];
    const ModelParameter& b = back.parametric->parameters()[static_cast<std::size_t>(k)];
    EXPECT_EQ(a.uncertainty.kind, b.uncertainty.kind) << a.name;
    EXPECT_EQ(a.uncertainty.lower, b.uncertainty.lower) << a.name;
    EXPECT_EQ(a.lower, b.lower) << a.name;
    // The same entries: the derivatives agree exactly.
    const StateSpaceDerivative da = original.parametric->derivative(original.parametric->values(), k);
    const StateSpaceDerivative db = back.parametric->derivative(back.parametric->values(), k);
    EXPECT_EQ(da.da, db.da) << a.name;
    EXPECT_EQ(da.db, db.db) << a.name;
  }
  EXPECT_EQ(back.system.a(), original.system.a());
  EXPECT_EQ(back.system.b(), original.system.b());
  EXPECT_EQ(back.system.c(), original.system.c());

  // Sums, signs, numbers as factors and an sd uncertainty with its box.
  const char* const sums =
      "format: aerotune-model/1\nname: s\nsample_time: 0\nstates: [x]\ninputs: [u]\noutputs: [y]\n"
      "parameters:\n  a: {value: 0.3, sd: 0.01, box_sigmas: 3, stage: time}\n  b: {value: -1.5, free: false}\n"
      "A: [[-a - 2*b/a + 0.1]]\nB: [[-b*3.5/a]]\nC: [[1]]\nD: [[a*b - b]]\n";
  const Model m = parse_model(sums, "s.yaml");
  const Model again = parse_model(model_file_text(m), "again.yaml");
  EXPECT_EQ(again.system.a(), m.system.a());
  EXPECT_EQ(again.system.b(), m.system.b());
  EXPECT_EQ(again.system.d(), m.system.d());
  const ModelParameter& a = again.parametric->parameters()[0];
  EXPECT_EQ(a.uncertainty.kind, UncertaintyKind::kNormal);
  EXPECT_EQ(a.uncertainty.box_sigmas, 3.0);
  EXPECT_EQ(a.stage, FitStage::kTime);
  EXPECT_FALSE(again.parametric->parameters()[1].free);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(again.parametric->derivative(again.parametric->values(), k).da,
              m.parametric->derivative(m.parametric->values(), k).da);
  }
}

}  // namespace
}  // namespace aerotune
