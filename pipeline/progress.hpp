#pragma once
/// A one-line progress bar on stderr, only when stderr is a terminal.
#include <chrono>
#include <streambuf>
#include <string>

namespace cellmap {

class ProgressLine {
 public:
  ProgressLine(std::string label, bool enabled);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  /// fraction in [0, 1]; redraws at most ten times a second.
  void update(double fraction);
  /// Clears the line (before anything else is printed).
  void finish();

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

/// Silences stderr while it lives: the libraries below (OctoMap's file I/O, PCL's readers) print
/// debug chatter there that would bury cellmap's one message. Their failures are still caught
/// through return values and stream states. Not for use while other threads log.
class SilenceStderr {
 public:
  SilenceStderr();
  ~SilenceStderr();
  SilenceStderr(const SilenceStderr&) = delete;
  SilenceStderr& operator=(const SilenceStderr&) = delete;

 private:
  int saved_fd_ = -1;
  std::streambuf* saved_cerr_ = nullptr;
};

/// True if stderr is a terminal.
[[nodiscard]] bool stderrIsTerminal();

}  // namespace cellmap
