// aerotune report SPEC --gains G [-o report.html] [--sweep sweep.csv]
// [--simulation run.csv ...] [--fsf step.csv ...] [--json] [--svg-dir DIR]:
// the design seen, in one self-contained HTML file: the goal table and
// every goal's figure, the margins, the loop Bode plots, and the records
// given. The figures' data come from src/report; the analysis it carries is
// `analyze --json`'s, by the same function.
#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/core/text.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/report/design_figures.hpp"
#include "aerotune/report/record_figures.hpp"
#include "aerotune/report/report_page.hpp"
#include "aerotune/uncertainty/recorded_models.hpp"
#include "cli/analyze_report.hpp"
#include "cli/commands.hpp"
#include "cli/format.hpp"
#include "cli/goal_report.hpp"
#include "cli/output.hpp"

extern char** environ;

namespace aerotune::cli {

namespace {

namespace fs = std::filesystem;

struct ReportArgs {
  std::string spec, gains, output = "report.html", sweep, svg_dir;
  std::vector<std::string> simulations, fsfs;
  bool json = false;
};

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The headless browser for --svg-dir: $AEROTUNE_CHROMIUM, else `chromium`
// on PATH (Debian's package). "" when there is none.
std::string find_chromium() {
  if (const char* env = std::getenv("AEROTUNE_CHROMIUM"); env && *env) {
    return ::access(env, X_OK) == 0 ? std::string(env) : std::string();
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = (fs::path(dir.empty() ? "." : dir) / "chromium").string();
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

// Runs `argv` with stdout and stderr to files; its exit status, or -1 when
// it could not start or ran past `timeout` (then it is killed).
int run_process(const std::vector<std::string>& argv, const std::string& out, const std::string& err,
                std::chrono::seconds timeout) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (true) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (done < 0) return -1;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

// The page's figures as SVG, drawn by a headless Chromium: the page opened
// with #aerotune-svg-export puts Plotly.toImage(svg) of every figure into
// its DOM, which --dump-dom prints. Everything happens in a temporary
// directory; NumericalError (exit 1) when the browser fails.
std::vector<SvgFigure> render_svg(const std::string& chromium, const std::string& html) {
  std::string tmpl = (fs::temp_directory_path() / "aerotune-report-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) throw NumericalError("--svg-dir: cannot create a temporary directory");
  const fs::path dir(tmpl);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};
  const fs::path page = dir / "report.html";
  std::ofstream(page, std::ios::binary) << html;
  const std::vector<std::string> argv = {
      chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync",
      "--user-data-dir=" + (dir / "profile").string(), "--virtual-time-budget=60000", "--dump-dom",
      "file://" + page.string() + "#" + kSvgExportFragment};
  const std::string dom = (dir / "dom.html").string(), log = (dir / "chromium.log").string();
  const int status = run_process(argv, dom, log, std::chrono::seconds(180));
  if (status != 0) {
    std::string tail = read_bytes(log);
    if (tail.size() > 2000) tail = "..." + tail.substr(tail.size() - 2000);
    throw NumericalError(fmt::format("--svg-dir: {} failed ({}){}{}", chromium,
                                     status < 0 ? "did not finish" : fmt::format("exit {}", status),
                                     tail.empty() ? "" : ":\n", tail));
  }
  return extract_svg_figures(read_bytes(dom));
}

Json report_header(const TuningSpec& spec, const ReportArgs& a, const GainsFile& gains) {
  Json models = Json::array();
  for (const SpecModel& m : spec.models) models.push_back({{"name", m.name}, {"file", m.path}});
  Json provenance = {{"spec", gains.spec_path},    {"spec_hash", gains.spec_hash},
                     {"models", gains.models},     {"engine", gains.engine_version},
                     {"backend", gains.backend},   {"created", gains.created_utc}};
  provenance["seed"] = gains.seed ? Json(*gains.seed) : Json(nullptr);
  Json warnings = Json::array();
  if (!gains.spec_hash.empty() && gains.spec_hash != spec.hash) {
    warnings.push_back(fmt::format("The gains were tuned from a spec with other contents ({} recorded, {} "
                                   "now): the goals below are this spec's.",
                                   gains.spec_hash, spec.hash));
  }
  if (gains.feasible && !*gains.feasible) {
    warnings.push_back("The gains file says its design does not meet every hard goal (feasible: false).");
  }
  return {{"format", "aerotune-report/1"},
          {"spec", spec.path},
          {"spec_name", spec.name},
          {"description", spec.description},
          {"spec_hash", spec.hash},
          {"models", models},
          {"gains", {{"file", a.gains}, {"provenance", provenance}}},
          {"engine", std::string("aerotune ") + AEROTUNE_VERSION},
          {"charting_library", charting_library()},
          {"warnings", warnings}};
}

void run_report(const ReportArgs& a) {
  if (a.json && a.output == "-") {
    throw InputError("-o - and --json both write to stdout: give the report a file, or leave out --json");
  }
  check_output_directory(a.output, "report");
  std::string chromium;
  if (!a.svg_dir.empty()) {
    // An existing directory must take new files; a new one is made in an
    // existing directory.
    std::error_code ec;
    if (fs::is_directory(a.svg_dir, ec)) {
      check_output_directory((fs::path(a.svg_dir) / "figure.svg").string(), "SVG figures");
    } else if (fs::exists(a.svg_dir, ec)) {
      throw InputError(fmt::format("--svg-dir {}: not a directory", a.svg_dir));
    } else {
      check_output_directory(a.svg_dir, "SVG figures' directory");
    }
    chromium = find_chromium();
    if (chromium.empty()) {
      throw NumericalError(
          "--svg-dir: the figures are drawn as SVG by a headless Chromium, and there is none "
          "(no 'chromium' on PATH and AEROTUNE_CHROMIUM unset); install Debian's chromium "
          "package, or leave out --svg-dir: the HTML report needs no browser to be written");
    }
  }
  const GainsFile gains = load_gains_file(a.gains);
  // A worst-case design is reported on the models it was tuned on.
  const TuningSpec spec = with_recorded_models(load_tuning_spec(a.spec), gains, a.gains);
  Architecture arch = build_architecture(spec);
  apply_gains(gains, a.gains, arch);

  // The analysis and the goals exactly as `analyze --json` reports them.
  const ArchitectureAnalysis analysis = analyze_architecture(arch, analysis_options(spec));
  const GoalEvaluation goals = evaluate_spec_goals(spec, arch, make_spec_goals(spec, arch));
  Json analysis_data = analysis_json(spec, arch, analysis);
  add_goals_json(goals, analysis_data);

  Json figures = design_figures(spec, arch, goals, analysis);
  // Every record is read before anything is written.
  if (!a.sweep.empty()) figures.push_back(sweep_figure(a.sweep, arch, 0));
  for (std::size_t i = 0; i < a.simulations.size(); ++i) {
    figures.push_back(simulation_figure(a.simulations[i], arch, static_cast<int>(i)));
  }
  for (std::size_t i = 0; i < a.fsfs.size(); ++i) figures.push_back(fsf_figure(a.fsfs[i], static_cast<int>(i)));

  Json goal_indices = Json::array();
  for (const GoalReport& g : goals.goals) goal_indices.push_back(g.goal);
  Json data;
  data["report"] = report_header(spec, a, gains);
  data["analysis"] = std::move(analysis_data);
  data["goal_indices"] = std::move(goal_indices);
  data["figures"] = std::move(figures);
  const std::string html = report_page_html(data, fmt::format("aerotune report: {}", spec.name));

  std::vector<SvgFigure> svgs;
  if (!chromium.empty()) svgs = render_svg(chromium, html);
  // The page and its SVG figures as one set: all of them, or none changed.
  std::vector<std::pair<std::string, std::string>> files = {{a.output, html}};
  for (const SvgFigure& s : svgs) files.emplace_back((fs::path(a.svg_dir) / (s.id + ".svg")).string(), s.svg);
  std::error_code ec;
  const bool made_svg_dir = !a.svg_dir.empty() && fs::create_directory(a.svg_dir, ec);
  if (!a.svg_dir.empty() && !fs::is_directory(a.svg_dir, ec)) {
    throw OutputError(fmt::format("--svg-dir {}: cannot create the directory: {}", a.svg_dir, ec.message()));
  }
  try {
    write_files_atomically(files);
  } catch (...) {
    if (made_svg_dir) fs::remove(a.svg_dir, ec);
    throw;
  }
  if (a.json) {
    write_to_stdout(data.dump(2) + "\n");
    return;
  }
  // The summary goes where the report does not.
  std::FILE* summary = a.output == "-" ? stderr : stdout;
  fmt::print(summary, "wrote {} ({:.2f} MB, {} figures){}\n", a.output == "-" ? "the report" : a.output,
             static_cast<double>(html.size()) / 1e6, data["figures"].size(),
             svgs.empty() ? "" : fmt::format(", {} SVG in {}", svgs.size(), a.svg_dir));
  fmt::print(summary, "soft {}, hard {} ({})\n", short_number(goals.soft, 4), short_number(goals.hard, 4),
             goals.feasible ? "feasible" : "INFEASIBLE");
  for (const ModelAnalysis& m : analysis.models) {
    if (!m.stable) fmt::print(summary, "closed loop unstable on {}\n", arch.model_name(m.model));
  }
}

}  // namespace

void register_report_command(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  auto* cmd = app.add_subcommand("report", "The design seen: one self-contained HTML file with every goal's figure, the margins and Bode plots");
  cmd->add_option("SPEC", a->spec, "Tuning spec (YAML)")->required();
  cmd->add_option("--gains", a->gains, "Gains file of the design")->required();
  cmd->add_option("-o,--output", a->output, "The HTML report, written atomically (default report.html)");
  cmd->add_option("--sweep", a->sweep, "An `aerotune sweep -o` CSV to show (wn against t90, actuator, worst hard goal)");
  cmd->add_option("--simulation", a->simulations, "`aerotune simulate -o` CSVs to show (time histories); repeatable")
      ->take_all();
  cmd->add_option("--fsf", a->fsfs, "`aerotune fsf -o` CSVs to show (estimated step with its band); repeatable")
      ->take_all();
  cmd->add_flag("--json", a->json, "Print the report's data (the JSON the page carries) on stdout");
  cmd->add_option("--svg-dir", a->svg_dir,
                  "Also write each figure as a standalone SVG here (drawn by a headless Chromium)");
  cmd->callback([a] { run_report(*a); });
}

}  // namespace aerotune::cli
