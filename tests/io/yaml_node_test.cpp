// YamlNode: every message names source, line and key path; YAML and JSON
// read alike.
#include "aerotune/io/yaml_node.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "aerotune/core/error.hpp"

namespace aerotune {
namespace {

using io::YamlNode;

using ::testing::HasSubstr;
using ::testing::StartsWith;

// The InputError message `f` throws, or a marker that it threw none.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

YamlNode load(const std::string& text) { return YamlNode::load_string(text, "t.yaml"); }

TEST(YamlReader, KeyPathsAndLinesOfNestedValues) {
  const YamlNode root = load(
      "# comment\n"
      "a:\n"
      "  b:\n"
      "    - x: 1\n"
      "    - x: two\n");
  const YamlNode x = root.required("a").required("b").at(1).required("x");
  EXPECT_EQ(x.key_path(), "a.b[1].x");
  EXPECT_EQ(x.line(), 5);
  EXPECT_EQ(x.column(), 10);
  EXPECT_EQ(root.required("a").required("b").at(0).required("x").as_double(), 1.0);
  EXPECT_EQ(error_of([&] { x.as_double(); }), "t.yaml:5: a.b[1].x: expected a number, got 'two'");
  EXPECT_EQ(x.where(), "t.yaml:5: a.b[1].x");
}

TEST(YamlReader, MissingKeyNamesTheMapAndItsLine) {
  const YamlNode root = load("top: 1\nsection:\n  key: 2\n");
  EXPECT_EQ(error_of([&] { root.required("section").required("other"); }),
            "t.yaml:3: section: missing key 'other'");
  EXPECT_EQ(error_of([&] { root.required("nothere"); }), "t.yaml:1: missing key 'nothere'");
  EXPECT_TRUE(root.has("top"));
  EXPECT_FALSE(root.has("nothere"));
  EXPECT_FALSE(root.optional("nothere").has_value());
}

TEST(YamlReader, NullValueReportsItsKeysLine) {
  // yaml-cpp marks an empty value at the next token; the key's line is the useful one.
  const YamlNode root = load("a: 1\nb:\nc: 2\n");
  EXPECT_TRUE(root.required("b").is_null());
  EXPECT_EQ(error_of([&] { root.required("b").as_string(); }),
            "t.yaml:2: b: expected a string, got nothing (null)");
  EXPECT_FALSE(root.optional("b").has_value());  // null counts as absent
  EXPECT_EQ(root.get_string("b", "fallback"), "fallback");
}

TEST(YamlReader, UnknownKeySuggestsTheNearestOrListsTheValidOnes) {
  const YamlNode root = load("name: x\n\nsampel_time: 0\n");
  EXPECT_EQ(error_of([&] { root.check_keys({"name", "sample_time"}); }),
            "t.yaml:3: unknown key 'sampel_time' (did you mean 'sample_time'?)");
  const YamlNode nested = load("meta:\n  name: x\n  zzzzzz: 1\n");
  EXPECT_EQ(error_of([&] { nested.required("meta").check_keys({"name", "vehicle"}); }),
            "t.yaml:3: meta: unknown key 'zzzzzz'; expected one of: name, vehicle");
  EXPECT_EQ(error_of([&] { root.check_keys({"name", "sampel_time"}); }), "<no InputError>");
}

TEST(YamlReader, DuplicateKeysAreErrors) {
  const YamlNode root = load("a: 1\nb: 2\na: 3\n");
  EXPECT_EQ(error_of([&] { root.check_keys({"a", "b"}); }),
            "t.yaml:3: duplicate key 'a' (first at line 1)");
  EXPECT_EQ(error_of([&] { root.required("a"); }), "t.yaml:3: duplicate key 'a' (first at line 1)");
  EXPECT_EQ(error_of([&] { root.entries(); }), "t.yaml:3: duplicate key 'a' (first at line 1)");
  // JSON too.
  const YamlNode json = YamlNode::load_string("{\"a\": 1,\n \"a\": 2}", "t.json");
  EXPECT_EQ(error_of([&] { json.check_keys({"a"}); }),
            "t.json:2: duplicate key 'a' (first at line 1)");
}

TEST(YamlReader, EntriesKeepFileOrder) {
  const auto entries = load("z: 1\na: 2\nm: 3\n").entries();
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[0].first, "z");
  EXPECT_EQ(entries[1].first, "a");
  EXPECT_EQ(entries[2].first, "m");
  EXPECT_EQ(entries[2].second.line(), 3);
  EXPECT_EQ(entries[2].second.key_path(), "m");
}

TEST(YamlReader, NumbersFollowYamlCoreAndJson) {
  const YamlNode root = load(
      "a: 1e-3\nb: +2\nc: .5\nd: -0\ne: .inf\nf: -.Inf\ng: .nan\nh: 17\n"
      "i: 0x10\nj: 1_000\nk: 1e\nl: \"1.5\"\nm: 1e400\nn: [1]\no: 3.5\n");
  EXPECT_EQ(root.required("a").as_double(), 1e-3);
  EXPECT_EQ(root.required("b").as_double(), 2.0);
  EXPECT_EQ(root.required("c").as_double(), 0.5);
  EXPECT_EQ(root.required("d").as_double(), 0.0);
  EXPECT_EQ(root.required("e").as_double(), INFINITY);
  EXPECT_EQ(root.required("f").as_double(), -INFINITY);
  EXPECT_TRUE(std::isnan(root.required("g").as_double()));
  EXPECT_EQ(root.required("h").as_int(), 17);
  EXPECT_EQ(root.required("b").as_int(), 2);
  EXPECT_EQ(error_of([&] { root.required("e").as_finite_double(); }),
            "t.yaml:5: e: expected a finite number, got '.inf'");
  EXPECT_EQ(error_of([&] { root.required("g").as_finite_double(); }),
            "t.yaml:7: g: expected a finite number, got '.nan'");
  EXPECT_EQ(error_of([&] { root.required("i").as_double(); }),
            "t.yaml:9: i: expected a number, got '0x10'");
  EXPECT_EQ(error_of([&] { root.required("j").as_double(); }),
            "t.yaml:10: j: expected a number, got '1_000'");
  EXPECT_EQ(error_of([&] { root.required("k").as_double(); }),
            "t.yaml:11: k: expected a number, got '1e'");
  EXPECT_EQ(error_of([&] { root.required("l").as_double(); }),
            "t.yaml:12: l: expected a number, got the string \"1.5\" (numbers are written "
            "without quotes)");
  EXPECT_EQ(error_of([&] { root.required("m").as_double(); }),
            "t.yaml:13: m: number '1e400' is out of the range of a double");
  EXPECT_EQ(error_of([&] { root.required("n").as_double(); }),
            "t.yaml:14: n: expected a number, got a list");
  EXPECT_EQ(error_of([&] { root.required("o").as_int(); }),
            "t.yaml:15: o: expected an integer, got '3.5'");
  EXPECT_EQ(root.get_double("missing", 4.25), 4.25);
  EXPECT_EQ(root.get_finite_double("a", 0.0), 1e-3);
  EXPECT_EQ(root.get_int("h", 0), 17);
}

TEST(YamlReader, BooleansAreTrueOrFalseOnly) {
  const YamlNode root = load("a: true\nb: False\nc: yes\nd: \"true\"\n");
  EXPECT_TRUE(root.required("a").as_bool());
  EXPECT_FALSE(root.required("b").as_bool());
  EXPECT_EQ(error_of([&] { root.required("c").as_bool(); }),
            "t.yaml:3: c: expected true or false, got 'yes'");
  EXPECT_EQ(error_of([&] { root.required("d").as_bool(); }),
            "t.yaml:4: d: expected true or false, got the string \"true\"");
  EXPECT_TRUE(root.get_bool("missing", true));
}

TEST(YamlReader, StringsAndStringLists) {
  const YamlNode root = load("a: hello\nb: [x, \"y z\", 3]\nc: {k: v}\nd: [x, [y]]\n");
  EXPECT_EQ(root.required("a").as_string(), "hello");
  EXPECT_EQ(root.required("b").as_string_vector(), (std::vector<std::string>{"x", "y z", "3"}));
  EXPECT_EQ(error_of([&] { root.required("c").as_string(); }),
            "t.yaml:3: c: expected a string, got a map");
  EXPECT_EQ(error_of([&] { root.required("d").as_string_vector(); }),
            "t.yaml:4: d[1]: expected a string, got a list");
  EXPECT_EQ(error_of([&] { root.required("a").as_string_vector(); }),
            "t.yaml:1: a: expected a list of strings, got 'hello'");
}

TEST(YamlReader, SequenceAccess) {
  const YamlNode root = load("list:\n  - 1\n  - 2.5\nmap: {a: 1}\n");
  const YamlNode list = root.required("list");
  EXPECT_EQ(list.size(), 2u);
  EXPECT_EQ(list.at(1).key_path(), "list[1]");
  EXPECT_EQ(list.at(1).line(), 3);
  EXPECT_EQ(list.as_finite_double_vector(), (std::vector<double>{1.0, 2.5}));
  EXPECT_EQ(error_of([&] { list.at(2); }), "t.yaml:2: list: has 2 entries, no index 2");
  EXPECT_EQ(error_of([&] { root.required("map").elements(); }),
            "t.yaml:4: map: expected a list, got a map");
  EXPECT_EQ(error_of([&] { list.required("a"); }), "t.yaml:2: list: expected a map, got a list");
  EXPECT_EQ(error_of([&] { list.check_keys({}); }), "t.yaml:2: list: expected a map, got a list");
}

TEST(YamlReader, MatrixShapesAndEntries) {
  const YamlNode root = load(
      "good:\n"
      "  - [1, 2]\n"
      "  - [3, 4.5]\n"
      "ragged:\n"
      "  - [1, 2]\n"
      "  - [3]\n"
      "bad_entry:\n"
      "  - [1, 2]\n"
      "  - [3, .nan]\n"
      "text_entry: [[1, x]]\n"
      "flat: [1, 2]\n"
      "empty: []\n"
      "scalar: 3\n");
  const Eigen::MatrixXd good = root.required("good").as_matrix(2, 2);
  EXPECT_EQ(good(0, 1), 2.0);
  EXPECT_EQ(good(1, 1), 4.5);
  EXPECT_EQ(root.required("good").as_matrix().rows(), 2);
  EXPECT_EQ(error_of([&] { root.required("good").as_matrix(3, 2, "one per state"); }),
            "t.yaml:2: good: has 2 rows, expected 3 (one per state)");
  EXPECT_EQ(error_of([&] { root.required("good").as_matrix(2, 3); }),
            "t.yaml:2: good: row 1 has 2 columns, expected 3");
  EXPECT_EQ(error_of([&] { root.required("ragged").as_matrix(); }),
            "t.yaml:6: ragged: row 2 has 1 column, expected 2 (as row 1)");
  EXPECT_EQ(error_of([&] { root.required("bad_entry").as_matrix(2, 2); }),
            "t.yaml:9: bad_entry: row 2, column 2: expected a finite number, got '.nan'");
  EXPECT_EQ(error_of([&] { root.required("text_entry").as_matrix(); }),
            "t.yaml:10: text_entry: row 1, column 2: expected a finite number, got 'x'");
  EXPECT_EQ(error_of([&] { root.required("flat").as_matrix(); }),
            "t.yaml:11: flat: row 1: expected a list of numbers, got '1'");
  EXPECT_EQ(error_of([&] { root.required("scalar").as_matrix(); }),
            "t.yaml:13: scalar: expected a list of rows, got '3'");
  const Eigen::MatrixXd empty = root.required("empty").as_matrix(0, 4);
  EXPECT_EQ(empty.rows(), 0);
  EXPECT_EQ(empty.cols(), 4);
}

TEST(YamlReader, MalformedInputNamesFileAndLine) {
  EXPECT_THAT(error_of([] { YamlNode::load_string("a: [1, 2\nb: 3\n", "bad.yaml"); }),
              StartsWith("bad.yaml:2: malformed YAML: "));
  EXPECT_THAT(error_of([] { YamlNode::load_string("a: 1\n b: 2\n", "bad.yaml"); }),
              StartsWith("bad.yaml:2: malformed YAML: "));
  EXPECT_THAT(error_of([] { YamlNode::load_string("{\"a\": [1,\n 2}", "bad.json"); }),
              StartsWith("bad.json:2: malformed JSON: "));
  EXPECT_EQ(error_of([] { YamlNode::load_string("a: 1\n---\nb: 2\n", "two.yaml"); }),
            "two.yaml:2: more than one document in one file; expected one");
  // A closing brace too many, then more text: found by the parser fuzz
  // targets, where yaml-cpp's LoadAll reads documents without end.
  EXPECT_THAT(error_of([] {
                YamlNode::load_string("{\"a\": 1,\n \"b\": 2\n },\n \"c\": 3\n}\n", "extra.json");
              }),
              StartsWith("extra.json:"));
  const YamlNode empty = YamlNode::load_string("# only a comment\n", "empty.yaml");
  EXPECT_TRUE(empty.is_null());
  EXPECT_EQ(error_of([&] { empty.expect_map(); }), "empty.yaml:1: expected a map, got nothing (null)");
}

TEST(YamlReader, UnreadableFile) {
  EXPECT_EQ(error_of([] { YamlNode::load_file("no/such/file.yaml"); }),
            "no/such/file.yaml: cannot read the file: No such file or directory");
  EXPECT_EQ(error_of([] { YamlNode::load_file(AEROTUNE_SOURCE_DIR); }),
            std::string(AEROTUNE_SOURCE_DIR) + ": cannot read the file: it is a directory");
}

TEST(YamlReader, JsonReadsLikeTheSameYaml) {
  // Tabs, escapes and multi-line layout, as JSON writers produce them.
  const YamlNode json = YamlNode::load_string(
      "{\n\t\"name\": \"x\\/y\\u00e9\",\n\t\"m\": [[1, -2.5e-3],\n\t      [3, 4]],\n\t\"t\": true,"
      "\n\t\"n\": null\n}\n",
      "t.json");
  const YamlNode yaml = load("name: \"x/y\\u00e9\"\nm: [[1, -2.5e-3], [3, 4]]\nt: true\nn: null\n");
  EXPECT_EQ(json.required("name").as_string(), yaml.required("name").as_string());
  EXPECT_EQ(json.required("m").as_matrix(2, 2), yaml.required("m").as_matrix(2, 2));
  EXPECT_EQ(json.required("t").as_bool(), true);
  EXPECT_TRUE(json.required("n").is_null());
  EXPECT_EQ(json.required("m").line(), 3);
  EXPECT_EQ(error_of([&] { json.required("m").as_matrix(2, 3); }),
            "t.json:3: m: row 1 has 2 columns, expected 3");
  EXPECT_EQ(error_of([&] { json.required("m").as_matrix(3, 2); }),
            "t.json:3: m: has 2 rows, expected 3");
}

TEST(YamlReader, AssignmentRebindsWithoutTouchingTheDocument) {
  // YAML::Node's operator= writes through to the node it refers to; ours must not.
  const YamlNode root = load("a: {name: x}\nb: 2\n");
  YamlNode handle = root.required("a");
  handle = root.required("a").required("name");
  EXPECT_EQ(handle.as_string(), "x");
  EXPECT_EQ(handle.key_path(), "a.name");
  EXPECT_TRUE(root.required("a").is_map());
  EXPECT_EQ(root.required("a").required("name").as_string(), "x");
  std::optional<YamlNode> slot = root.required("b");
  slot = root.required("a");
  EXPECT_EQ(root.required("b").as_double(), 2.0);
  EXPECT_TRUE(slot->is_map());
}

TEST(YamlReader, Describe) {
  const YamlNode root = load("a: {}\nb: []\nc: ~\nd: word\ne: \"quoted\"\n");
  EXPECT_EQ(root.required("a").describe(), "a map");
  EXPECT_EQ(root.required("b").describe(), "a list");
  EXPECT_EQ(root.required("c").describe(), "nothing (null)");
  EXPECT_EQ(root.required("d").describe(), "'word'");
  EXPECT_EQ(root.required("e").describe(), "the string \"quoted\"");
  EXPECT_TRUE(root.required("e").is_quoted());
  EXPECT_FALSE(root.required("d").is_quoted());
  EXPECT_EQ(root.size(), 5u);
}

}  // namespace
}  // namespace aerotune
