#pragma once
/// Progress of a long step on stderr: on a terminal one line redrawn in place (bar, percent, rate
/// in the step's own unit, ETA); otherwise no redraws, only a plain line every ten seconds of a
/// long step so that a log shows life. Never on stdout (commands print JSON there).
#include <cstdint>
#include <functional>
#include <memory>
#include <streambuf>
#include <string>

#include "pipeline/core/progress_callback.hpp"

namespace spdlog {
class logger;
}

namespace cellmap {

/// Where a progress line goes and what time it is: stderr (stderrProgressOutput), or in a test a
/// string and a clock the test moves.
struct ProgressOutput {
  bool terminal = false;                          ///< redraw one line in place
  int width = 80;                                 ///< the terminal's columns
  double heartbeat_s = 10.0;                      ///< not a terminal: a line this often
  std::function<void(const std::string&)> write;  ///< the bytes, as they are
  std::function<double()> now;                    ///< seconds on a steady clock
};

/// stderr: a terminal if it is one (with its width), written through a descriptor kept from
/// before any SilenceStderr, so a library silenced while it writes a file does not hide the bar.
[[nodiscard]] ProgressOutput stderrProgressOutput();

class ProgressLine {
 public:
  /// On stderr; `enabled` false (--quiet) shows nothing.
  ProgressLine(std::string label, bool enabled);
  ProgressLine(std::string label, bool enabled, ProgressOutput output);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// On a terminal, shows the label at once: the console is on this step from its start.
  void start();
  /// fraction in [0, 1]: bar, percent and ETA, no rate.
  void update(double fraction);
  /// `done` of `total` `unit`s (total 0: unknown); see ProgressCallback. Redraws at most ten
  /// times a second.
  void update(std::uint64_t done, std::uint64_t total, const char* unit);
  /// update(done, total, unit) as a callback for the computations below the pipeline.
  [[nodiscard]] ProgressCallback callback();
  /// Clears the line (before anything else is printed); the caller logs the step's result.
  void finish();

  /// What the line shows after the label at `now`, with a bar of `bar_columns`.
  [[nodiscard]] std::string status(double now, int bar_columns = kBarColumns) const;
  static constexpr int kBarColumns = 20;

 private:
  friend class ProgressLogSink;
  void draw(double now);
  void clearLocked();
  void redrawLocked();

  std::string label_;
  bool enabled_;
  ProgressOutput out_;
  ProgressLine* previous_active_ = nullptr;
  bool drawn_ = false;
  bool active_ = false;
  double started_ = 0.0;
  double last_draw_ = -1.0;
  double last_line_ = 0.0;
  // The current step: its unit, where it began, how far it is.
  std::string unit_;
  bool has_step_ = false;
  bool counted_ = false;  // done/total given (else only a fraction)
  double step_started_ = 0.0;
  double step_done0_ = 0.0;
  double done_ = 0.0;
  double total_ = 0.0;
  std::string shown_;
};

/// "850", "12.3 k", "1.2 M", "3.4 G": a count or rate to three digits.
[[nodiscard]] std::string formatCount(double value);
/// "0.4 s", "3 s", "2 min 05 s", "1 h 02 min".
[[nodiscard]] std::string formatDuration(double seconds);

/// The logger every command logs through: stderr, coloured on a terminal, and any progress line
/// cleared before a message and redrawn after it, so a warning never lands inside a bar.
[[nodiscard]] std::shared_ptr<spdlog::logger> makeStderrLogger(const std::string& name);

/// A stream buffer that passes every byte to `target` and reports the bytes so far, every MiB, in
/// "bytes" of `expected_total` (0: unknown): the progress of a library that writes to a stream.
class CountingStreambuf final : public std::streambuf {
 public:
  CountingStreambuf(std::streambuf* target, const ProgressCallback& progress,
                    std::uint64_t expected_total);

 protected:
  int_type overflow(int_type c) override;
  std::streamsize xsputn(const char* s, std::streamsize n) override;
  int sync() override;

 private:
  void count(std::uint64_t n);
  std::streambuf* target_;
  const ProgressCallback& progress_;
  std::uint64_t total_;
  std::uint64_t done_ = 0;
  std::uint64_t reported_ = 0;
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
