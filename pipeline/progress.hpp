#pragma once
/// A one-line progress bar on stderr, only when stderr is a terminal.
#include <chrono>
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

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

/// True if stderr is a terminal.
[[nodiscard]] bool stderrIsTerminal();

}  // namespace cellmap
