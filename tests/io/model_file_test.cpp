// Model files: the schema's checks, each error's exact message, and the JSON
// path against the YAML path.
#include "aerotune/io/model_file.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "aerotune/core/error.hpp"
#include "io/io_test_helpers.hpp"

namespace aerotune {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

// A valid two-state model; tests replace one line at a time. Line numbers:
const char* const kTiny =
    "format: aerotune-model/1\n"          // 1
    "name: tiny\n"                        // 2
    "sample_time: 0\n"                    // 3
    "states: [x1, x2]\n"                  // 4
    "inputs: [u]\n"                       // 5
    "outputs: [{name: y, unit: m}]\n"     // 6
    "A:\n"                                // 7
    "  - [0, 1]\n"                        // 8
    "  - [-4, -2]\n"                      // 9
    "B:\n"                                // 10
    "  - [0]\n"                           // 11
    "  - [1]\n"                           // 12
    "C: [[1, 0]]\n";                      // 13

// kTiny with line `line` (1-based) replaced by `text` (may hold several lines or none).
std::string tiny_with(int line, const std::string& text) {
  return testing::replace_line(kTiny, line, text);
}

std::string model_error(const std::string& text, const std::string& source = "models/x.yaml") {
  return error_of([&] { parse_model(text, source); });
}

TEST(ModelFile, TinyModelLoads) {
  const Model m = parse_model(kTiny, "models/x.yaml");
  EXPECT_EQ(m.name, "tiny");
  EXPECT_EQ(m.path, "");
  const StateSpace& s = m.system;
  EXPECT_EQ(s.num_states(), 2);
  EXPECT_EQ(s.num_inputs(), 1);
  EXPECT_EQ(s.num_outputs(), 1);
  EXPECT_FALSE(s.is_discrete());
  EXPECT_EQ(s.a()(1, 0), -4.0);
  EXPECT_EQ(s.b()(1, 0), 1.0);
  EXPECT_EQ(s.c()(0, 0), 1.0);
  EXPECT_EQ(s.d()(0, 0), 0.0);  // D omitted: zeros
  EXPECT_EQ(s.outputs()[0].name, "y");
  EXPECT_EQ(s.outputs()[0].unit, "m");
  EXPECT_EQ(s.states()[1].name, "x2");
  EXPECT_EQ(s.states()[1].unit, "");
  EXPECT_EQ(m.output_descriptions, std::vector<std::string>{""});
}

TEST(ModelFile, DiscreteModelAndMetadata) {
  const std::string text = tiny_with(3,
                                     "sample_time: 0.01\n"
                                     "metadata:\n"
                                     "  vehicle: test rig\n"
                                     "  condition: bench\n"
                                     "  extra: {rpm: 1500, note: \"x\"}\n"
                                     "D: [[0.5]]");
  const Model m = parse_model(text, "m.yaml");
  EXPECT_TRUE(m.system.is_discrete());
  EXPECT_EQ(m.system.sample_time(), 0.01);
  EXPECT_EQ(m.metadata.vehicle, "test rig");
  EXPECT_EQ(m.metadata.condition, "bench");
  EXPECT_EQ(m.metadata.source, "");
  EXPECT_EQ(m.metadata.extra.at("rpm"), "1500");
  EXPECT_EQ(m.metadata.extra.at("note"), "x");
  EXPECT_EQ(m.system.d()(0, 0), 0.5);
}

TEST(ModelFile, StaticGainNeedsNoStateMatrices) {
  const Model m = parse_model(
      "format: aerotune-model/1\nname: k\nsample_time: 0\nstates: []\ninputs: [u1, u2]\n"
      "outputs: [y]\nD: [[2, -3]]\n",
      "k.yaml");
  EXPECT_EQ(m.system.num_states(), 0);
  EXPECT_EQ(m.system.d()(0, 1), -3.0);
  // Empty lists are accepted for the empty matrices too.
  const Model m2 = parse_model(
      "format: aerotune-model/1\nname: k\nsample_time: 0\nstates: []\ninputs: [u1, u2]\n"
      "outputs: [y]\nA: []\nB: []\nC: [[]]\nD: [[2, -3]]\n",
      "k.yaml");
  EXPECT_EQ(m2.system.num_states(), 0);
  EXPECT_EQ(m2.system.num_outputs(), 1);
}

TEST(ModelFile, WrongColumnCountNamesRowAndLine) {
  EXPECT_EQ(model_error(tiny_with(9, "  - [-4, -2, 7]")),
            "models/x.yaml:9: A: row 2 has 3 columns, expected 2");
  EXPECT_EQ(model_error(tiny_with(13, "C: [[1, 0, 0]]")),
            "models/x.yaml:13: C: row 1 has 3 columns, expected 2");
  EXPECT_EQ(model_error(tiny_with(12, "  - [1, 2]")),
            "models/x.yaml:12: B: row 2 has 2 columns, expected 1");
  EXPECT_EQ(model_error(tiny_with(13, "C: [[1, 0]]\nD: [[0, 0]]")),
            "models/x.yaml:14: D: row 1 has 2 columns, expected 1");
}

TEST(ModelFile, WrongRowCountSaysWhatRowsAreFor) {
  EXPECT_EQ(model_error(tiny_with(9, "")), "models/x.yaml:8: A: has 1 row, expected 2 (one per state)");
  EXPECT_EQ(model_error(tiny_with(12, "  - [1]\n  - [2]")),
            "models/x.yaml:11: B: has 3 rows, expected 2 (one per state)");
  EXPECT_EQ(model_error(tiny_with(13, "C: [[1, 0], [0, 1]]")),
            "models/x.yaml:13: C: has 2 rows, expected 1 (one per output)");
  // More names than the matrices have: the names decide the dimensions.
  EXPECT_EQ(model_error(tiny_with(4, "states: [x1, x2, x3]")),
            "models/x.yaml:8: A: has 2 rows, expected 3 (one per state)");
}

TEST(ModelFile, NonFiniteEntriesAreRejected) {
  EXPECT_EQ(model_error(tiny_with(9, "  - [.nan, -2]")),
            "models/x.yaml:9: A: row 2, column 1: expected a finite number, got '.nan'");
  EXPECT_EQ(model_error(tiny_with(11, "  - [-.inf]")),
            "models/x.yaml:11: B: row 1, column 1: expected a finite number, got '-.inf'");
  EXPECT_EQ(model_error(tiny_with(13, "C: [[1, abc]]")),
            "models/x.yaml:13: C: row 1, column 2: expected a finite number, got 'abc'");
  EXPECT_EQ(model_error(tiny_with(3, "sample_time: .inf")),
            "models/x.yaml:3: sample_time: expected a finite number, got '.inf'");
}

TEST(ModelFile, DuplicateAndInvalidNames) {
  EXPECT_EQ(model_error(tiny_with(4, "states: [x1, x1]")),
            "models/x.yaml:4: states[1]: duplicate state name 'x1' (first at states[0], line 4)");
  EXPECT_EQ(model_error(tiny_with(6, "outputs:\n  - {name: y}\n  - name: y")),
            "models/x.yaml:8: outputs[1].name: duplicate output name 'y' (first at outputs[0], "
            "line 7)");
  EXPECT_EQ(model_error(tiny_with(5, "inputs: [\"u 1\"]")),
            "models/x.yaml:5: inputs[0]: input name 'u 1' is not an identifier (letters, digits "
            "and '_', not starting with a digit)");
  EXPECT_EQ(model_error(tiny_with(5, "inputs: [[u]]")),
            "models/x.yaml:5: inputs[0]: expected an input name or a map {name, unit, "
            "description}, got a list");
  EXPECT_EQ(model_error(tiny_with(5, "inputs: u")),
            "models/x.yaml:5: inputs: expected a list of input names (or {name, unit, "
            "description} maps), got 'u'");
}

TEST(ModelFile, UnknownKeysSuggestTheNearest) {
  EXPECT_EQ(model_error(tiny_with(3, "sampletime: 0")),
            "models/x.yaml:3: unknown key 'sampletime' (did you mean 'sample_time'?)");
  EXPECT_EQ(model_error(tiny_with(6, "outputs: [{name: y, unti: m}]")),
            "models/x.yaml:6: outputs[0]: unknown key 'unti' (did you mean 'unit'?)");
  EXPECT_EQ(model_error(tiny_with(2, "name: tiny\nmetadata:\n  vehicel: R-50")),
            "models/x.yaml:4: metadata: unknown key 'vehicel' (did you mean 'vehicle'?)");
  EXPECT_EQ(model_error(tiny_with(2, "name: tiny\nmetadata: {colour: red}")),
            "models/x.yaml:3: metadata: unknown key 'colour'; expected one of: vehicle, "
            "condition, source, description, extra");
}

TEST(ModelFile, MissingRequiredKeys) {
  EXPECT_EQ(model_error(tiny_with(3, "")), "models/x.yaml:1: missing key 'sample_time'");
  EXPECT_EQ(model_error(tiny_with(2, "")), "models/x.yaml:1: missing key 'name'");
  EXPECT_EQ(model_error(tiny_with(5, "")), "models/x.yaml:1: missing key 'inputs'");
  EXPECT_EQ(model_error(tiny_with(1, "")),
            "models/x.yaml:1: missing key 'format' (a model file says format: aerotune-model/1)");
  EXPECT_EQ(model_error(tiny_with(10, "")),  // B's rows fall into A
            "models/x.yaml:8: A: has 4 rows, expected 2 (one per state)");
  EXPECT_EQ(model_error(tiny_with(13, "")), "models/x.yaml:1: missing key 'C' (1 x 2)");
}

TEST(ModelFile, BadValues) {
  EXPECT_EQ(model_error(tiny_with(1, "format: aerotune-model/2")),
            "models/x.yaml:1: format: unsupported format 'aerotune-model/2'; this version of "
            "aerotune reads 'aerotune-model/1'");
  EXPECT_EQ(model_error(tiny_with(3, "sample_time: -0.01")),
            "models/x.yaml:3: sample_time: must be >= 0 seconds (0 = continuous), got -0.01");
  EXPECT_EQ(model_error(tiny_with(2, "name: \"\"")), "models/x.yaml:2: name: model name is empty");
  EXPECT_EQ(model_error(tiny_with(2, "name: tiny\nmetadata: [a]")),
            "models/x.yaml:3: metadata: expected a map, got a list");
  EXPECT_EQ(model_error(tiny_with(2, "name: tiny\nmetadata: {extra: {k: [1]}}")),
            "models/x.yaml:3: metadata.extra.k: expected a string, got a list");
}

TEST(ModelFile, MalformedAndEmptyDocuments) {
  EXPECT_THAT(model_error("format: aerotune-model/1\nA: [[1, 2\n"),
              StartsWith("models/x.yaml:3: malformed YAML: "));
  EXPECT_THAT(model_error("{\"format\": \"aerotune-model/1\",\n \"A\": [[1, 2]\n", "models/x.json"),
              StartsWith("models/x.json:"));
  EXPECT_THAT(model_error("{\"format\": \"aerotune-model/1\",\n \"A\": [[1, 2]\n", "models/x.json"),
              HasSubstr(": malformed JSON: "));
  EXPECT_EQ(model_error(""),
            "models/x.yaml:1: expected a model (a map with format: aerotune-model/1), got an "
            "empty document");
  EXPECT_EQ(model_error("- 1\n- 2\n"),
            "models/x.yaml:1: expected a model (a map with format: aerotune-model/1), got a list");
}

TEST(ModelFile, FileErrorsNameThePath) {
  EXPECT_EQ(error_of([] { load_model_file("models/does-not-exist.yaml"); }),
            "models/does-not-exist.yaml: cannot read the model file: No such file or directory");
}

// A large model's matrices in the plain layout are read without the node
// tree (io/quick_matrices.hpp): the same numbers as the located reader
// gives from another layout, and the same located messages for bad ones.
std::string large_model_text(int n, bool plain, const std::string& bad_entry = "") {
  std::string text = "format: aerotune-model/1\nname: big\nsample_time: 0\nstates: [";
  for (int i = 0; i < n; ++i) text += (i ? ", x" : "x") + std::to_string(i);
  text += "]\ninputs: [u]\noutputs: [y]\nA:  # the dynamics\n";
  std::string flow = "A: [";
  for (int i = 0; i < n; ++i) {
    std::string row;
    for (int j = 0; j < n; ++j) {
      const double v = i == j ? -1.0 - 0.125 * i : (j == i + 1 ? 0.1 / (1 + j) : 0.0);
      std::string entry = fmt::format("{}", v);
      if (i == n - 30 && j == 3 && !bad_entry.empty()) entry = bad_entry;
      row += (j ? ", " : "") + entry;
    }
    text += "  - [" + row + "]" + (i % 7 == 0 ? "  # a comment" : "") + "\n";
    flow += (i ? ", [" : "[") + row + "]";
  }
  if (!plain) {
    text = text.substr(0, text.find("A:  # the dynamics")) + flow + "]\n";
  }
  std::string b = "B:\n", c = "C:\n  - [";
  for (int i = 0; i < n; ++i) {
    b += fmt::format("  - [{}]\n", 1.0 / (i + 1));
    c += (i ? ", " : "") + fmt::format("{}", i % 3 == 0 ? 1.5 : 0.0);
  }
  return text + b + c + "]\n";
}

TEST(ModelFile, ALargeMatrixReadsTheSameInEitherLayout) {
  const Model quick = parse_model(large_model_text(100, true), "big.yaml");
  const Model located = parse_model(large_model_text(100, false), "big.yaml");
  ASSERT_EQ(quick.system.num_states(), 100);
  EXPECT_EQ(quick.system.a(), located.system.a());
  EXPECT_EQ(quick.system.b(), located.system.b());
  EXPECT_EQ(quick.system.c(), located.system.c());
  EXPECT_EQ(quick.system.a()(5, 6), 0.1 / 7);
  EXPECT_EQ(quick.system.b()(99, 0), 1.0 / 100);
}

TEST(ModelFile, ABadEntryOfALargeMatrixIsReportedAtItsLine) {
  // The row with the bad entry is the (n - 30)th row of A, on line 8 + n - 30.
  const int n = 100;
  const int line = 8 + n - 30;
  EXPECT_THROW(
      {
        try {
          parse_model(large_model_text(n, true, ".nan"), "big.yaml");
        } catch (const InputError& e) {
          EXPECT_EQ(std::string(e.what()),
                    fmt::format("big.yaml:{}: A: row {}, column 4: expected a finite number, got '.nan'",
                                line, n - 29));
          throw;
        }
      },
      InputError);
  EXPECT_THROW(
      {
        try {
          parse_model(large_model_text(n, true, "abc"), "big.yaml");
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), HasSubstr(fmt::format("big.yaml:{}: A: row {}, column 4", line, n - 29)));
          throw;
        }
      },
      InputError);
}

TEST(ModelFile, ALargeMatrixOfTheWrongSizeIsReportedByTheLocatedReader) {
  std::string text = large_model_text(100, true);
  // One state fewer named than A has rows.
  text.replace(text.find(", x99]"), 6, "]");
  EXPECT_THROW(
      {
        try {
          parse_model(text, "big.yaml");
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), HasSubstr("A: has 100 rows, expected 99 (one per state)"));
          throw;
        }
      },
      InputError);
}

}  // namespace
}  // namespace aerotune
