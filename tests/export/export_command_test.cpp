// `aerotune export` as a user runs it: the files it writes are the
// library's export of the spec with the gains applied; bad input gets a
// clear message, exit code 2, and writes nothing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "aerotune/export/c_export.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "cli/run_cli.hpp"
#include "export/export_test_helpers.hpp"

namespace aerotune {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

constexpr const char* kSpec = "specs/r50-inner-loop.yaml";

class ExportCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ::setenv("SOURCE_DATE_EPOCH", "86400", 1);  // the export's date: 1970-01-02
    dir_ = std::make_unique<TempDir>();
    const TuningSpec spec = load_tuning_spec(testing::source_path(kSpec));
    Architecture arch = build_architecture(spec);
    for (const auto& [name, v] : testing::feedforward_gains()) {
      if (arch.parameter(arch.parameter_index(name)).tunable) arch.set_parameter(arch.parameter_index(name), v);
    }
    GainsFile g = gains_from_architecture(arch);
    g.spec_path = kSpec;
    g.spec_hash = spec.hash;
    g.engine_version = "0.1.0";
    g.seed = 7;
    g.soft = 0.41;
    g.hard = 0.97;
    g.feasible = true;
    g.goals = {{"margins", "disk_margin", "nominal", true, 0.97}};
    gains_text_ = format_gains_file(g);
    gains_path_ = dir_->file("gains.yaml");
    testing::write_text(gains_path_, gains_text_);
  }
  static void TearDownTestSuite() { dir_.reset(); }

  // A gains file with `line` (e.g. "  roll.kP: 0.35") replaced by `replacement`.
  static std::string gains_with(const std::string& key, const std::string& replacement) {
    std::string text = gains_text_;
    const std::string needle = "\n  " + key + ": ";
    const auto at = text.find(needle);
    if (at == std::string::npos) throw std::runtime_error("no key " + key);
    const auto end = text.find('\n', at + 1);
    text.replace(at + 1, end - at - 1, replacement);
    return text;
  }

  static std::unique_ptr<TempDir> dir_;
  static std::string gains_text_, gains_path_;
};

std::unique_ptr<TempDir> ExportCommand::dir_;
std::string ExportCommand::gains_text_, ExportCommand::gains_path_;

TEST_F(ExportCommand, WritesTheLibrarysExportOfTheSpecWithTheGains) {
  const std::string header = dir_->file("out/r50_gains.h");
  const std::string src = dir_->file("src");
  const auto r = testing::run_cli({"export", gains_path_, "--spec", kSpec, "--c-header", header,
                                "--prefix", "r50", "--float", "--c-source", src});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("wrote " + header + " (float, 59 parameters)"), std::string::npos) << r.out;

  // The same export through the library.
  const TuningSpec spec = load_tuning_spec(testing::source_path(kSpec));
  Architecture arch = build_architecture(spec);
  ExportProvenance p;
  p.gains = load_gains_file(gains_path_);
  apply_gains(p.gains, gains_path_, arch);
  p.exported_utc = "1970-01-02T00:00:00Z";
  p.spec_path = kSpec;
  p.spec_hash = spec.hash;
  p.gains_path = gains_path_;
  // The variants are sample files of the nominal model: each is stamped with
  // the model it samples too.
  const std::string base = content_hash(testing::read_text(testing::source_path("models/r50-hover.yaml")));
  p.model_hashes.push_back(base);
  for (const char* file : {"models/r50-hover-soft-rotor.yaml", "models/r50-hover-stiff-rotor.yaml"}) {
    p.model_hashes.push_back(content_hash(testing::read_text(testing::source_path(file))) +
                             ", sample of r50-hover.yaml " + base);
  }
  CExportOptions options;
  options.prefix = "r50";
  options.precision = CPrecision::kFloat;
  options.header_file = "r50_gains.h";
  const CExport want = export_c(arch, p, options);
  EXPECT_EQ(testing::read_text(header), want.gains_header);
  EXPECT_EQ(testing::read_text(src + "/r50_controller.h"), want.controller_header);
  EXPECT_EQ(testing::read_text(src + "/r50_controller.c"), want.controller_source);
  // The gains made it in: a tuned value, and the provenance.
  const std::string h = want.gains_header;
  EXPECT_NE(h.find("#define R50_ROLL_KP "), std::string::npos);
  EXPECT_NE(h.find("(0.349999994f)"), std::string::npos);
  EXPECT_NE(h.find("seed 7"), std::string::npos);
  EXPECT_NE(h.find(" * Exported:    1970-01-02T00:00:00Z"), std::string::npos);
  EXPECT_NE(h.find(spec.hash), std::string::npos);
  EXPECT_NE(h.find(" * Models:      nominal (" + base + "), soft-rotor (fnv1a64:"), std::string::npos) << h;
  EXPECT_NE(h.find(", sample of r50-hover.yaml " + base + "), stiff-rotor ("), std::string::npos) << h;

  // Same inputs, same bytes.
  const std::string again = dir_->file("again/r50_gains.h");
  ASSERT_EQ(testing::run_cli({"export", gains_path_, "--spec", kSpec, "--c-header", again, "--prefix", "r50",
                           "--float"})
                .exit_code,
            0);
  EXPECT_TRUE(testing::read_text(again) == testing::read_text(header));
}

// The three files carry one export's stamp: a controller built against the
// headers of another export (a set left half replaced) does not compile,
// and builds with its own.
TEST_F(ExportCommand, FilesOfDifferentExportsDoNotBuildTogether) {
  const std::string other_gains = dir_->file("other.gains.yaml");
  testing::write_text(other_gains, gains_with("roll.kP", "  roll.kP: 0.36"));
  for (const auto& [gains, sub] : {std::pair{gains_path_, "one"}, std::pair{other_gains, "two"}}) {
    const auto r = testing::run_cli({"export", gains, "--spec", kSpec, "--prefix", "r50", "--c-header",
                                     dir_->file(std::string(sub) + "/r50_gains.h"), "--c-source",
                                     dir_->file(std::string(sub))});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto compile = [&](const std::string& controller_dir, const std::string& header_dir,
                           const std::string& log) {
    return testing::run_shell("gcc -std=c99 -c -I" + header_dir + " " + controller_dir +
                              "/r50_controller.c -o " + log + ".o 2>" + log);
  };
  const std::string one = dir_->file("one"), two = dir_->file("two");
  EXPECT_EQ(compile(one, one, dir_->file("same.log")), 0) << testing::read_text(dir_->file("same.log"));
  // The controller of "one" beside the gains header of "two".
  fs::create_directories(dir_->file("mixed"));
  fs::copy_file(two + "/r50_gains.h", dir_->file("mixed/r50_gains.h"));
  fs::copy_file(one + "/r50_controller.h", dir_->file("mixed/r50_controller.h"));
  fs::copy_file(one + "/r50_controller.c", dir_->file("mixed/r50_controller.c"));
  EXPECT_NE(compile(dir_->file("mixed"), dir_->file("mixed"), dir_->file("mixed.log")), 0);
  EXPECT_NE(testing::read_text(dir_->file("mixed.log"))
                .find("r50_gains.h and r50_controller.c come from different exports"),
            std::string::npos)
      << testing::read_text(dir_->file("mixed.log"));
  // Its own gains header, but the controller header of "two".
  fs::copy_file(one + "/r50_gains.h", dir_->file("mixed/r50_gains.h"),
                fs::copy_options::overwrite_existing);
  fs::copy_file(two + "/r50_controller.h", dir_->file("mixed/r50_controller.h"),
                fs::copy_options::overwrite_existing);
  EXPECT_NE(compile(dir_->file("mixed"), dir_->file("mixed"), dir_->file("mixed.log")), 0);
  EXPECT_NE(testing::read_text(dir_->file("mixed.log"))
                .find("r50_controller.h and r50_controller.c come from different exports"),
            std::string::npos)
      << testing::read_text(dir_->file("mixed.log"));
}

// Each bad input: exit 2, a message naming the problem, and no file written.
TEST_F(ExportCommand, BadInputWritesNothing) {
  struct Case {
    const char* what;
    std::string gains;               // gains file text ("" = the good one)
    std::vector<std::string> extra;  // more arguments
    std::string message;             // expected in stderr
  };
  const std::vector<Case> cases = {
      {"unknown parameter", gains_with("roll.kP", "  roll.kp: 0.35"), {},
       "parameters.roll.kp: the spec has no parameter 'roll.kp' (did you mean 'roll.kP'?)"},
      {"missing tunable parameter", gains_with("yaw.c", ""), {},
       "missing tunable parameter(s) yaw.c (the gains file does not match the spec)"},
      {"non-finite value", gains_with("pitch.kD", "  pitch.kD: .nan"), {}, "pitch.kD"},
      {"value beyond float", gains_with("yaw.c", "  yaw.c: 1e39"), {"--float"},
       "parameters.yaw.c = 1e+39 is beyond the float range; export with --double"},
      {"bad prefix", "", {"--prefix", "9lives"}, "--prefix '9lives': must be a C identifier"},
      {"both precisions", "", {"--float", "--double"}, "excludes"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const std::string gains = c.gains.empty() ? gains_path_ : dir_->file("bad" + std::to_string(i) + ".yaml");
    if (!c.gains.empty()) testing::write_text(gains, c.gains);
    const std::string header = dir_->file("bad" + std::to_string(i) + "/gains.h");
    const std::string src = dir_->file("bad" + std::to_string(i) + "-src");
    std::vector<std::string> args = {"export", gains, "--spec", kSpec, "--c-header", header, "--c-source", src};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const auto r = testing::run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.what << ": " << r.err;
    if (!c.gains.empty()) {
      EXPECT_NE(r.err.find(gains), std::string::npos) << c.what << ": names the file";
    }
    EXPECT_FALSE(fs::exists(header)) << c.what;
    EXPECT_FALSE(fs::exists(fs::path(header).parent_path())) << c.what;
    EXPECT_FALSE(fs::exists(src)) << c.what;
  }
}

}  // namespace
}  // namespace aerotune
