// Messages about the plant's signals point at the line of the key that
// names the signal and suggest from the right set: the model's inputs that
// no other axis uses.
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

// 1-based line of the first occurrence of `needle` in `text`.
int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  int line = 1;
  for (std::size_t i = 0; i < pos; ++i) line += text[i] == '\n';
  return line;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

TEST(SpecMessages, AMissingActuatorIsReportedAtItsActuatorLine) {
  const std::string where = source("specs/x.yaml");
  // pitch's actuator misspelt as the one roll already uses, plus a letter.
  const std::string text = replaced(read(source("specs/r50-inner-loop.yaml")), "actuator: dlon", "actuator: dlatt");
  const std::string msg = error_of([&] { parse_tuning_spec(text, where); });
  const std::string at = where + ":" + std::to_string(line_of(text, "actuator: dlatt")) + ":";
  EXPECT_NE(msg.find(at), std::string::npos) << msg;
  EXPECT_NE(msg.find("architecture.axes.pitch.actuator"), std::string::npos) << msg;
  EXPECT_NE(msg.find("has no input 'dlatt'"), std::string::npos) << msg;
  // dlat is roll's: not suggested; the free input dlon is listed.
  EXPECT_EQ(msg.find("did you mean 'dlat'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not used by another axis: dlon"), std::string::npos) << msg;
}

TEST(SpecMessages, AMissingRateOutputIsReportedAtItsLine) {
  const std::string where = source("specs/x.yaml");
  const std::string text = replaced(read(source("specs/r50-inner-loop.yaml")), "rate: q", "rate: qq");
  const std::string msg = error_of([&] { parse_tuning_spec(text, where); });
  EXPECT_NE(msg.find(where + ":" + std::to_string(line_of(text, "rate: qq")) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("has no output 'qq' (did you mean 'q'?)"), std::string::npos) << msg;
}

TEST(SpecMessages, ABadBlockOptionIsReportedAtItsLineWithTheTypesOptions) {
  const std::string path = source("examples/quadrotor-attitude/quadrotor-attitude-spec.yaml");
  const std::string text = replaced(read(path), "derivative_on: measurement", "derivative_at: measurement");
  const std::string msg = error_of([&] { parse_tuning_spec(text, path); });
  EXPECT_NE(msg.find(path + ":" + std::to_string(line_of(text, "derivative_at")) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("option 'derivative_at' is not known (did you mean 'derivative_on'?)"), std::string::npos) << msg;
}

}  // namespace
}  // namespace aerotune
