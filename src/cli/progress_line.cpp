#include "cli/progress_line.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

namespace aerotune::cli {

namespace {

// Shown after this long; then redrawn this often.
constexpr std::chrono::milliseconds kFirstShown{1000};
constexpr std::chrono::milliseconds kRedraw{250};

}  // namespace

ProgressLine::ProgressLine(std::string command)
    : command_(std::move(command)), start_(std::chrono::steady_clock::now()) {
  if (isatty(fileno(stderr)) == 1) thread_ = std::thread([this] { run(); });
}

ProgressLine::~ProgressLine() { finish(); }

void ProgressLine::finish() {
  if (!thread_.joinable()) return;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void ProgressLine::stage(const std::string& what) {
  const std::lock_guard<std::mutex> lock(mutex_);
  stage_ = what;
}

void ProgressLine::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (wake_.wait_for(lock, kFirstShown, [this] { return done_; })) return;
  while (!done_) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    // \33[K clears what a longer previous line left.
    fmt::print(stderr, "\r  {}: {} ({:.0f} s)\33[K", command_, stage_, elapsed);
    std::fflush(stderr);
    shown_ = true;
    wake_.wait_for(lock, kRedraw, [this] { return done_; });
  }
  if (shown_) {
    fmt::print(stderr, "\r\33[K");
    std::fflush(stderr);
  }
}

}  // namespace aerotune::cli
