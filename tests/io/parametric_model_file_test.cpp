// Parametric model files: parameters, expression entries, uncertainty,
// sample files, and each error's location and message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "aerotune/core/error.hpp"
#include "aerotune/io/model_file.hpp"
#include "io/io_test_helpers.hpp"

namespace aerotune {
namespace {

using ::testing::HasSubstr;
using testing::error_of;

// Line numbers:
const char* const kFirstOrder =
    "format: aerotune-model/1\n"                                   // 1
    "name: lag\n"                                                  // 2
    "sample_time: 0\n"                                             // 3
    "states: [x]\n"                                                // 4
    "inputs: [u]\n"                                                // 5
    "outputs: [y]\n"                                               // 6
    "parameters:\n"                                                // 7
    "  tau: {value: 0.5, lower: 0.01, range: [0.4, 0.6]}\n"        // 8
    "  K: {value: 2, sd: 0.1, unit: \"1\"}\n"                      // 9
    "  c: 3\n"                                                     // 10
    "A: [[-1/tau]]\n"                                              // 11
    "B: [[K/tau]]\n"                                               // 12
    "C: [[1 + 0.5*c]]\n";                                          // 13

std::string with_line(int line, const std::string& text) {
  return testing::replace_line(kFirstOrder, line, text);
}

TEST(ParametricModelFile, ReadsParametersAndExpressions) {
  const Model m = parse_model(kFirstOrder, "lag.yaml");
  ASSERT_TRUE(m.parametric.has_value());
  const ParametricStateSpace& p = *m.parametric;
  ASSERT_EQ(p.num_parameters(), 3);
  EXPECT_EQ(p.parameter_names(), (std::vector<std::string>{"tau", "K", "c"}));
  EXPECT_EQ(m.system.a()(0, 0), -1.0 / 0.5);
  EXPECT_EQ(m.system.b()(0, 0), 2.0 / 0.5);
  EXPECT_EQ(m.system.c()(0, 0), 1.0 + 0.5 * 3.0);
  const ModelParameter& tau = p.parameters()[0];
  EXPECT_EQ(tau.uncertainty.kind, UncertaintyKind::kRange);
  EXPECT_EQ(tau.uncertainty.lower, 0.4);
  EXPECT_EQ(tau.uncertainty.upper, 0.6);
  EXPECT_EQ(tau.lower, 0.01);
  EXPECT_EQ(tau.location, "lag.yaml:8: parameters.tau");
  const ModelParameter& k = p.parameters()[1];
  EXPECT_EQ(k.uncertainty.kind, UncertaintyKind::kNormal);
  EXPECT_EQ(k.uncertainty.sd, 0.1);
  EXPECT_EQ(k.uncertainty.lower, 2.0 - 2 * 0.1);  // the search box: +-2 sd
  EXPECT_EQ(p.parameters()[2].uncertain(), false);
  EXPECT_EQ(uncertain_parameter_indices(p.parameters()), (std::vector<int>{0, 1}));
  // The derivative of B = K/tau with respect to tau.
  EXPECT_DOUBLE_EQ(p.derivative(p.values(), 0).db(0, 0), -2.0 / 0.25);
}

TEST(ParametricModelFile, PercentGivesASymmetricRange) {
  const Model m =
      parse_model(with_line(8, "  tau: {value: -0.5, percent: 10}\n  tau2: 1"), "lag.yaml");
  const ModelParameter& tau = m.parametric->parameters()[0];
  EXPECT_DOUBLE_EQ(tau.uncertainty.lower, -0.55);
  EXPECT_DOUBLE_EQ(tau.uncertainty.upper, -0.45);
}

TEST(ParametricModelFile, ErrorsNameFileLineAndWhat) {
  EXPECT_EQ(error_of([] { parse_model(with_line(11, "A: [[-1/tua]]"), "lag.yaml"); }),
            "lag.yaml:11: A: row 1, column 1: unknown parameter 'tua' (did you mean 'tau'?)");
  EXPECT_EQ(error_of([] { parse_model(with_line(12, "B: [[K//tau]]"), "lag.yaml"); }),
            "lag.yaml:12: B: row 1, column 1: expected a number or a parameter name at "
            "character 3 of 'K//tau'");
  EXPECT_EQ(error_of([] { parse_model(with_line(13, "C: [[1 c]]"), "lag.yaml"); }),
            "lag.yaml:13: C: row 1, column 1: expected '+', '-', '*' or '/' at character 3 of "
            "'1 c'");
  EXPECT_EQ(error_of([] { parse_model(with_line(8, "  tau: {value: 0.5, rnage: [0.4, 0.6]}"),
                                      "lag.yaml"); }),
            "lag.yaml:8: parameters.tau: unknown key 'rnage' (did you mean 'range'?)");
  EXPECT_EQ(error_of([] { parse_model(with_line(8, "  tau: {value: 0.7, range: [0.4, 0.6]}"),
                                      "lag.yaml"); }),
            "lag.yaml:8: parameters.tau.range: [0.4, 0.6] does not contain the value 0.7");
  EXPECT_EQ(error_of([] { parse_model(with_line(8, "  tau: {value: 0.5, range: [0.4, 0.6], sd: 1}"),
                                      "lag.yaml"); }),
            "lag.yaml:8: parameters.tau: give one of 'range', 'percent' and 'sd', not several");
  EXPECT_EQ(error_of([] { parse_model(with_line(8, "  tau: {value: 0.5, lower: 0.45, range: [0.4, 0.6]}"),
                                      "lag.yaml"); }),
            "lag.yaml:8: parameters.tau: the uncertainty range [0.4, 0.6] leaves the bounds "
            "[0.45, inf]");
  EXPECT_EQ(error_of([] { parse_model(with_line(8, "  tau: {value: 0, range: [0, 0.6]}"), "lag.yaml"); }),
            "lag.yaml:8: parameters: parametric model: A row 1, column 1 = -1/tau is not finite "
            "at these parameter values");
  EXPECT_EQ(error_of([] { parse_model(with_line(8, "  2tau: 0.5"), "lag.yaml"); }),
            "lag.yaml:8: parameters.2tau: parameter name '2tau' is not an identifier (letters, "
            "digits and '_', not starting with a digit)");
  EXPECT_EQ(error_of([] { parse_model(with_line(9, "  K: {value: 2, sd: -0.1}"), "lag.yaml"); }),
            "lag.yaml:9: parameters.K.sd: must be > 0, got -0.1");
}

TEST(ParametricModelFile, AModelWithoutParametersKeepsItsMessages) {
  const std::string text = std::string(kFirstOrder).substr(0, std::string(kFirstOrder).find("parameters:")) +
                           "A: [[-1/tau]]\nB: [[1]]\nC: [[1]]\n";
  EXPECT_EQ(error_of([&] { parse_model(text, "x.yaml"); }),
            "x.yaml:7: A: row 1, column 1: expected a finite number, got '-1/tau'");
}

class SampleFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("aerotune-sample-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    write("lag.yaml", kFirstOrder);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  std::filesystem::path dir_;
};

TEST_F(SampleFile, ASampleIsTheModelAtItsValues) {
  const std::string path = write("fast.yaml",
                                 "format: aerotune-model/1\n"
                                 "name: lag-fast\n"
                                 "metadata: {description: fast sample}\n"
                                 "sample_of: {file: lag.yaml, values: {tau: 0.4, K: 2.2}}\n");
  const Model m = load_model_file(path);
  EXPECT_EQ(m.name, "lag-fast");
  EXPECT_EQ(m.metadata.description, "fast sample");
  EXPECT_EQ(m.sample_of, (dir_ / "lag.yaml").string());
  EXPECT_EQ(m.system.a()(0, 0), -1.0 / 0.4);
  EXPECT_EQ(m.system.b()(0, 0), 2.2 / 0.4);
  ASSERT_TRUE(m.parametric.has_value());
  EXPECT_EQ(m.parametric->parameters()[0].value, 0.4);
  EXPECT_TRUE(uncertain_parameter_indices(m.parametric->parameters()).empty());
}

TEST_F(SampleFile, Errors) {
  const std::string bad_name = write("a.yaml",
                                     "format: aerotune-model/1\n"
                                     "name: s\n"
                                     "sample_of:\n"
                                     "  file: lag.yaml\n"
                                     "  values: {tua: 0.4}\n");
  EXPECT_EQ(error_of([&] { load_model_file(bad_name); }),
            bad_name + ":5: sample_of.values.tua: 'lag.yaml' has no parameter 'tua' (did you mean 'tau'?)");
  const std::string outside = write("b.yaml",
                                    "format: aerotune-model/1\n"
                                    "name: s\n"
                                    "sample_of: {file: lag.yaml, values: {tau: 0.001}}\n");
  EXPECT_EQ(error_of([&] { load_model_file(outside); }),
            outside + ":3: sample_of.values.tau: 0.001 lies outside tau's bounds [0.01, inf]");
  const std::string extra = write("c.yaml",
                                  "format: aerotune-model/1\n"
                                  "name: s\n"
                                  "sample_time: 0\n"
                                  "sample_of: {file: lag.yaml, values: {}}\n");
  EXPECT_EQ(error_of([&] { load_model_file(extra); }),
            extra + ":3: sample_time: a sample file gives no 'sample_time': the model it samples "
                    "does (a sample has format, name, metadata, sample_of)");
  write("plain.yaml",
        "format: aerotune-model/1\nname: p\nsample_time: 0\nstates: [x]\ninputs: [u]\n"
        "outputs: [y]\nA: [[-1]]\nB: [[1]]\nC: [[1]]\n");
  const std::string not_parametric = write("d.yaml",
                                           "format: aerotune-model/1\n"
                                           "name: s\n"
                                           "sample_of: {file: plain.yaml, values: {}}\n");
  EXPECT_EQ(error_of([&] { load_model_file(not_parametric); }),
            not_parametric +
                ":3: sample_of.file: 'plain.yaml' is not a parametric model (it declares no "
                "parameters)");
}

}  // namespace
}  // namespace aerotune
