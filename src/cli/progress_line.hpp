// One line on stderr that says what a long command is doing: shown only
// when stderr is a terminal and the command has run for more than a second
// (a quick command prints nothing, a pipe or a log never gets it), redrawn
// in place with the elapsed time, erased when the command ends.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace aerotune::cli {

class ProgressLine {
 public:
  // Starts the clock. `command` names the command on the line.
  explicit ProgressLine(std::string command);
  ~ProgressLine();  // finish()
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // What the command does now ("eigenvalues", "frequency response").
  void stage(const std::string& what);
  // Erases the line and stops: before the command writes to the terminal.
  void finish();

 private:
  void run();

  std::string command_;
  std::string stage_;
  bool done_ = false;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread thread_;  // only when stderr is a terminal
};

}  // namespace aerotune::cli
