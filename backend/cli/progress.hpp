#pragma once
// A progress bar on stderr for the CLI's long commands: drawn only when stderr is a terminal
// and only once a run has lasted a second (IK6R_PROGRESS_AFTER_MS overrides that, for tests),
// redrawn at most ten times a second; a line printed meanwhile first clears it (lineStart()).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace ik6r::cli {

class Progress {
 public:
  Progress(const char* what, std::size_t total, const char* unit = "poses")
      : what_(what), unit_(unit), total_(total), tty_(isatty(2) == 1), t0_(std::chrono::steady_clock::now()) {
    if (const char* v = std::getenv("IK6R_PROGRESS_AFTER_MS")) after_ = std::strtod(v, nullptr) / 1000.0;
  }
  ~Progress() { finish(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void update(std::size_t done) {
    if (!tty_) return;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    if (t < after_ || (drawn_ && t - last_ < 0.1 && done != total_)) return;
    last_ = t;
    drawn_ = true;
    if (total_ > 0) {
      const double f = static_cast<double>(done) / static_cast<double>(total_);
      std::string bar(30, ' ');
      for (std::size_t i = 0; i < static_cast<std::size_t>(f * 30 + 0.5) && i < 30; ++i) bar[i] = '#';
      std::fprintf(stderr, "\r%s [%s] %3.0f%% %zu/%zu %s, %.1f s", what_, bar.c_str(), 100 * f, done, total_, unit_, t);
    } else {
      std::fprintf(stderr, "\r%s %zu %s, %.1f s", what_, done, unit_, t);
    }
    std::fflush(stderr);
  }
  // Where a line of its own starts: after the bar is cleared, if one is drawn.
  const char* lineStart() noexcept { return drawn_ ? "\r\033[K" : ""; }
  void finish() {
    if (!drawn_) return;
    std::fputc('\n', stderr);
    drawn_ = false;
  }

 private:
  const char* what_;
  const char* unit_;
  std::size_t total_;
  bool tty_;
  bool drawn_ = false;
  double after_ = 1.0, last_ = 0.0;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace ik6r::cli
