#include "pipeline/progress.hpp"

#include <fcntl.h>
#include <spdlog/sinks/sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>

namespace cellmap {

namespace {

std::ostream& nullStream() {
  static std::ofstream sink("/dev/null");
  return sink;
}

/// stderr as it was at the first progress line or silencing, kept open beside fd 2.
int progressFd() {
  static const int fd = [] {
    const int d = ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 3);
    return d >= 0 ? d : STDERR_FILENO;
  }();
  return fd;
}

void writeAll(int fd, const std::string& text) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n <= 0) return;  // a closed or full stderr loses the bar, nothing else
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Guards the line on the terminal: drawing, and a log message that clears and redraws it.
std::mutex& progressMutex() {
  static std::mutex m;
  return m;
}
ProgressLine* g_active = nullptr;  // the line on the terminal now, under progressMutex()

constexpr double kRedrawS = 0.1;    // at most ten redraws a second
constexpr double kEstimateS = 0.5;  // rate and ETA only after this much of a step
constexpr std::size_t kLabelColumns = 22;
constexpr int kMinBarColumns = 8;

std::string printf1(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace

std::string formatCount(double value) {
  static const char* const kSuffix[] = {"", " k", " M", " G", " T"};
  std::size_t s = 0;
  while (std::abs(value) >= 999.5 && s + 1 < std::size(kSuffix)) {
    value /= 1000.0;
    ++s;
  }
  if (s == 0) return printf1("%.0f", value);
  return printf1(std::abs(value) < 9.95 ? "%.1f" : "%.0f", value) + kSuffix[s];
}

std::string formatDuration(double seconds) {
  seconds = std::max(0.0, seconds);
  if (seconds < 9.95) return printf1("%.1f s", seconds);
  const long total = std::lround(seconds);
  if (total < 60) return std::to_string(total) + " s";
  char buf[64];
  if (total < 3600)
    std::snprintf(buf, sizeof buf, "%ld min %02ld s", total / 60, total % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld h %02ld min", total / 3600, total / 60 % 60);
  return buf;
}

ProgressOutput stderrProgressOutput() {
  ProgressOutput out;
  const int fd = progressFd();
  out.terminal = ::isatty(fd) == 1;
  winsize ws{};
  if (out.terminal && ::ioctl(fd, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) out.width = ws.ws_col;
  out.write = [fd](const std::string& text) { writeAll(fd, text); };
  out.now = steadySeconds;
  return out;
}

ProgressLine::ProgressLine(std::string label, bool enabled)
    : ProgressLine(std::move(label), enabled, stderrProgressOutput()) {}

ProgressLine::ProgressLine(std::string label, bool enabled, ProgressOutput output)
    : label_(std::move(label)), enabled_(enabled), out_(std::move(output)) {
  if (!enabled_) return;
  started_ = last_line_ = out_.now();
  if (!out_.terminal) return;
  const std::lock_guard<std::mutex> lock(progressMutex());
  previous_active_ = g_active;
  g_active = this;
  active_ = true;
}

ProgressLine::~ProgressLine() { finish(); }

void ProgressLine::start() {
  if (!enabled_ || !out_.terminal) return;
  const std::lock_guard<std::mutex> lock(progressMutex());
  draw(out_.now());
}

void ProgressLine::finish() {
  const std::lock_guard<std::mutex> lock(progressMutex());
  clearLocked();
  if (active_) {
    if (g_active == this) g_active = previous_active_;
    active_ = false;
    if (g_active != nullptr) g_active->redrawLocked();
  }
  enabled_ = false;
}

void ProgressLine::update(double fraction) {
  if (!enabled_) return;
  const std::lock_guard<std::mutex> lock(progressMutex());
  const double now = out_.now();
  fraction = std::clamp(fraction, 0.0, 1.0);
  if (counted_ || !has_step_) {
    has_step_ = true;
    counted_ = false;
    unit_.clear();
    step_started_ = now;
    step_done0_ = fraction;
  }
  done_ = fraction;
  total_ = 1.0;
  if (out_.terminal && drawn_ && now - last_draw_ < kRedrawS && fraction < 1.0) return;
  draw(now);
}

void ProgressLine::update(std::uint64_t done, std::uint64_t total, const char* unit) {
  if (!enabled_) return;
  const std::lock_guard<std::mutex> lock(progressMutex());
  const double now = out_.now();
  if (!counted_ || !has_step_ || unit_ != unit) {
    has_step_ = true;
    counted_ = true;
    unit_ = unit;
    step_started_ = now;
    step_done0_ = static_cast<double>(done);
  }
  done_ = static_cast<double>(done);
  total_ = static_cast<double>(total);
  const bool complete = total > 0 && done >= total;
  if (out_.terminal && drawn_ && now - last_draw_ < kRedrawS && !complete) return;
  draw(now);
}

ProgressCallback ProgressLine::callback() {
  return [this](std::uint64_t done, std::uint64_t total, const char* unit) {
    update(done, total, unit);
  };
}

std::string ProgressLine::status(double now, int bar_columns) const {
  std::string text;
  const auto add = [&text](const std::string& part) {
    if (part.empty()) return;
    if (!text.empty()) text += "  ";
    text += part;
  };
  if (total_ > 0.0) {
    const double f = std::clamp(done_ / total_, 0.0, 1.0);
    const int filled = static_cast<int>(f * bar_columns);
    add("[" + std::string(static_cast<std::size_t>(filled), '#') +
        std::string(static_cast<std::size_t>(bar_columns - filled), '.') + "]");
    add(printf1("%3.0f %%", std::floor(f * 100.0)));
  } else if (counted_) {
    add(formatCount(done_) + " " + unit_);
  }
  const double step_s = now - step_started_;
  const double rate = step_s > 0.0 ? (done_ - step_done0_) / step_s : 0.0;
  if (step_s >= kEstimateS && rate > 0.0) {
    if (counted_) add(formatCount(rate) + " " + unit_ + "/s");
    if (total_ > done_) add("ETA " + formatDuration((total_ - done_) / rate));
  }
  return text;
}

void ProgressLine::draw(double now) {
  last_draw_ = now;
  if (!out_.terminal) {
    // A log: a plain line now and then while a long step runs, never a redraw.
    if (now - last_line_ < out_.heartbeat_s) return;
    last_line_ = now;
    const std::string s = status(now);
    out_.write(label_ + ": " + (s.empty() ? "" : s + ", ") + formatDuration(now - started_) +
               " so far\n");
    return;
  }
  std::string label = label_;
  if (label.size() < kLabelColumns) label.resize(kLabelColumns, ' ');
  std::string text = label + "  " + status(now);
  // Longer than the terminal, \r would return to a wrapped line's second row: the bar gives way
  // first, then the end is cut.
  const std::size_t max = static_cast<std::size_t>(std::max(out_.width - 1, 10));
  if (text.size() > max && total_ > 0.0) {
    const int excess = static_cast<int>(text.size() - max);
    text = label + "  " + status(now, std::max(kMinBarColumns, kBarColumns - excess));
  }
  if (text.size() > max) text.resize(max);
  while (!text.empty() && text.back() == ' ') text.pop_back();
  shown_ = text;
  drawn_ = true;
  out_.write("\r" + text + "\033[K");
}

void ProgressLine::clearLocked() {
  if (!drawn_) return;
  out_.write("\r\033[K");
  drawn_ = false;
}

void ProgressLine::redrawLocked() {
  if (!enabled_ || !out_.terminal || shown_.empty()) return;
  out_.write("\r" + shown_ + "\033[K");
  drawn_ = true;
}

/// Forwards to the coloured stderr sink, with the progress line out of the way.
class ProgressLogSink final : public spdlog::sinks::sink {
 public:
  explicit ProgressLogSink(std::shared_ptr<spdlog::sinks::sink> inner) : inner_(std::move(inner)) {}
  void log(const spdlog::details::log_msg& msg) override {
    const std::lock_guard<std::mutex> lock(progressMutex());
    ProgressLine* line = g_active;
    if (line != nullptr) line->clearLocked();
    inner_->log(msg);
    inner_->flush();
    if (line != nullptr) line->redrawLocked();
  }
  void flush() override { inner_->flush(); }
  void set_pattern(const std::string& pattern) override { inner_->set_pattern(pattern); }
  void set_formatter(std::unique_ptr<spdlog::formatter> formatter) override {
    inner_->set_formatter(std::move(formatter));
  }

 private:
  std::shared_ptr<spdlog::sinks::sink> inner_;
};

std::shared_ptr<spdlog::logger> makeStderrLogger(const std::string& name) {
  auto sink =
      std::make_shared<ProgressLogSink>(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  auto logger = std::make_shared<spdlog::logger>(name, std::move(sink));
  spdlog::register_logger(logger);
  return logger;
}

CountingStreambuf::CountingStreambuf(std::streambuf* target, const ProgressCallback& progress,
                                     std::uint64_t expected_total)
    : target_(target), progress_(progress), total_(expected_total) {
  if (progress_) progress_(0, total_, "bytes");
}

void CountingStreambuf::count(std::uint64_t n) {
  done_ += n;
  if (progress_ && done_ - reported_ >= (1u << 20)) {
    reported_ = done_;
    progress_(done_, std::max(total_, done_), "bytes");
  }
}

CountingStreambuf::int_type CountingStreambuf::overflow(int_type c) {
  if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
  const int_type r = target_->sputc(traits_type::to_char_type(c));
  if (!traits_type::eq_int_type(r, traits_type::eof())) count(1);
  return r;
}

std::streamsize CountingStreambuf::xsputn(const char* s, std::streamsize n) {
  const std::streamsize written = target_->sputn(s, n);
  if (written > 0) count(static_cast<std::uint64_t>(written));
  return written;
}

int CountingStreambuf::sync() { return target_->pubsync(); }

SilenceStderr::SilenceStderr() {
#ifdef CELLMAP_FUZZING
  return;  // a fuzz target's crash report must reach the terminal
#endif
  (void)progressFd();  // the progress line keeps the real stderr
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

}  // namespace cellmap
