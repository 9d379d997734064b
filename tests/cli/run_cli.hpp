// Runs the built aerotune executable (AEROTUNE_EXE) the way a user would:
// in the source directory, output captured from files. For tests/cli/*.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace aerotune::testing {

struct CliResult {
  int exit_code = -1;  // the process's exit status; -1 if it did not exit normally
  std::string out;     // stdout
  std::string err;     // stderr
};

// Single-quoted for /bin/sh.
inline std::string shell_quote(const std::string& arg) {
  std::string out = "'";
  for (const char c : arg) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

inline std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A fresh, empty path for the test's own files (not created).
inline std::string temp_path(const std::string& suffix) {
  const char* dir = std::getenv("TMPDIR");
  std::string tmpl = std::string(dir && *dir ? dir : "/tmp") + "/aerotune-test-XXXXXX";
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) throw std::runtime_error("mkstemp failed");
  ::close(fd);
  std::remove(tmpl.c_str());
  return tmpl + suffix;
}

// Writes `content` to a new temporary file named ...`suffix`; returns its path.
inline std::string write_temp_file(const std::string& content, const std::string& suffix) {
  const std::string path = temp_path(suffix);
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

// `aerotune args...`, run from the source directory so relative paths such as
// models/r50-hover.yaml resolve as in the README.
inline CliResult run_cli(const std::vector<std::string>& args) {
  const std::string out_path = temp_path(".out");
  const std::string err_path = temp_path(".err");
  std::string command = "cd " + shell_quote(AEROTUNE_SOURCE_DIR) + " && " + shell_quote(AEROTUNE_EXE);
  for (const auto& arg : args) command += " " + shell_quote(arg);
  command += " </dev/null >" + shell_quote(out_path) + " 2>" + shell_quote(err_path);
  const int status = std::system(command.c_str());
  CliResult result;
  result.exit_code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  result.out = read_text_file(out_path);
  result.err = read_text_file(err_path);
  std::remove(out_path.c_str());
  std::remove(err_path.c_str());
  return result;
}

// The lines of `text` (without their '\n').
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace aerotune::testing
