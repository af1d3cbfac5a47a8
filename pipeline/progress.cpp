#include "pipeline/progress.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>

namespace cellmap {

namespace {
std::ostream& nullStream() {
  static std::ofstream sink("/dev/null");
  return sink;
}
}  // namespace

SilenceStderr::SilenceStderr() {
#ifdef CELLMAP_FUZZING
  return;  // a fuzz target's crash report must reach the terminal
#endif
  std::fflush(stderr);
  std::cerr.flush();
  saved_cerr_ = std::cerr.rdbuf(nullStream().rdbuf());
  saved_fd_ = ::dup(STDERR_FILENO);
  const int devnull = ::open("/dev/null", O_WRONLY);
  if (devnull >= 0) {
    ::dup2(devnull, STDERR_FILENO);
    ::close(devnull);
  }
}

SilenceStderr::~SilenceStderr() {
  std::fflush(stderr);
  if (saved_cerr_ != nullptr) std::cerr.rdbuf(saved_cerr_);
  if (saved_fd_ >= 0) {
    ::dup2(saved_fd_, STDERR_FILENO);
    ::close(saved_fd_);
  }
}

bool stderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

ProgressLine::ProgressLine(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled && stderrIsTerminal()) {}

ProgressLine::~ProgressLine() { finish(); }

void ProgressLine::finish() {
  if (drawn_) std::fprintf(stderr, "\r\033[K");
  drawn_ = false;
  enabled_ = false;
}

void ProgressLine::update(double fraction) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_ < std::chrono::milliseconds(100) && fraction < 1.0) return;
  last_ = now;
  drawn_ = true;
  fraction = std::clamp(fraction, 0.0, 1.0);
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(kWidth - filled), ' ');
  std::fprintf(stderr, "\r  %-24s [%s] %3d%%", label_.c_str(), bar.c_str(),
               static_cast<int>(fraction * 100.0));
  std::fflush(stderr);
}

}  // namespace cellmap
