// The progress line's text, on a terminal and in a log, with a clock the test moves: rates in
// the step's unit with k/M, the ETA only after half a second, redraws throttled, and in a log no
// carriage return and only a line every ten seconds.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "pipeline/progress.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

struct FakeStderr {
  std::string written;
  double now = 100.0;
  ProgressOutput output(bool terminal, int width = 120) {
    ProgressOutput out;
    out.terminal = terminal;
    out.width = width;
    out.write = [this](const std::string& s) { written += s; };
    out.now = [this] { return now; };
    return out;
  }
};

TEST(ProgressFormat, CountsAndRatesToThreeDigits) {
  EXPECT_EQ(formatCount(850), "850");
  EXPECT_EQ(formatCount(12345), "12 k");
  EXPECT_EQ(formatCount(1234), "1.2 k");
  EXPECT_EQ(formatCount(1.2e6), "1.2 M");
  EXPECT_EQ(formatCount(592706), "593 k");
  EXPECT_EQ(formatCount(3.4e9), "3.4 G");
}

TEST(ProgressFormat, Durations) {
  EXPECT_EQ(formatDuration(0.42), "0.4 s");
  EXPECT_EQ(formatDuration(2.7), "2.7 s");
  EXPECT_EQ(formatDuration(42.4), "42 s");
  EXPECT_EQ(formatDuration(125), "2 min 05 s");
  EXPECT_EQ(formatDuration(3725), "1 h 02 min");
}

TEST(ProgressLine, ShowsRateAndEtaInTheStepsUnitOnceHalfASecondHasPassed) {
  FakeStderr err;
  ProgressLine line("filter.statistical_outlier", true, err.output(true));
  line.start();
  EXPECT_EQ(err.written, "\rfilter.statistical_outlier\033[K");  // the label from the start
  line.update(0, 2000000, "points");
  err.now += 0.3;
  line.update(360000, 2000000, "points");
  EXPECT_THAT(line.status(err.now), Not(HasSubstr("ETA")));  // too early to estimate
  err.now += 0.7;                                            // 1 s: 1.2 M points/s
  line.update(1200000, 2000000, "points");
  EXPECT_EQ(line.status(err.now), "[############........]   60 %  1.2 M points/s  ETA 0.7 s");
  EXPECT_THAT(err.written, HasSubstr("\rfilter.statistical_outlier  [############........]   60 % "
                                     " 1.2 M points/s  ETA 0.7 s\033[K"));
}

TEST(ProgressLine, ANewUnitIsANewStepWithItsOwnRate) {
  FakeStderr err;
  ProgressLine line("localize.icp", true, err.output(true));
  line.update(0, 1000, "points");
  err.now += 1.0;
  line.update(1000, 1000, "points");
  line.update(0, 90, "iterations");
  err.now += 0.2;
  line.update(3, 90, "iterations");
  EXPECT_THAT(line.status(err.now), Not(HasSubstr("/s")));
  err.now += 0.8;
  line.update(15, 90, "iterations");
  EXPECT_THAT(line.status(err.now), HasSubstr("15 iterations/s  ETA 5.0 s"));
}

TEST(ProgressLine, RedrawsAtMostTenTimesASecond) {
  FakeStderr err;
  ProgressLine line("map.octomap", true, err.output(true));
  for (int i = 0; i < 1000; ++i) {
    err.now += 0.001;  // one second in all
    line.update(static_cast<std::uint64_t>(i), 1000, "profiles");
  }
  const auto redraws = std::count(err.written.begin(), err.written.end(), '\r');
  EXPECT_LE(redraws, 11);
  EXPECT_GE(redraws, 9);
}

TEST(ProgressLine, AnUnknownTotalShowsTheCountAndRate) {
  FakeStderr err;
  ProgressLine line("export.octree", true, err.output(true));
  line.update(0, 0, "bytes");
  err.now += 2.0;
  line.update(6000000, 0, "bytes");
  EXPECT_EQ(line.status(err.now), "6.0 M bytes  3.0 M bytes/s");
}

TEST(ProgressLine, FitsANarrowTerminalBarFirst) {
  FakeStderr err;
  ProgressLine line("filter.statistical_outlier", true, err.output(true, 76));
  line.update(0, 2000000, "points");
  err.now += 1.0;
  line.update(1000000, 2000000, "points");
  const std::string last = err.written.substr(err.written.rfind('\r') + 1);
  const std::string text = last.substr(0, last.find('\033'));
  EXPECT_LE(text.size(), 75u);
  EXPECT_THAT(text, HasSubstr("ETA 1.0 s"));  // the bar shrank, the numbers stayed
}

TEST(ProgressLine, FinishClearsTheLine) {
  FakeStderr err;
  {
    ProgressLine line("export.cloud", true, err.output(true));
    line.update(5, 10, "points");
  }
  EXPECT_EQ(err.written.substr(err.written.size() - 4), "\r\033[K");
}

TEST(ProgressLine, InALogNoRedrawsOnlyALineEveryTenSeconds) {
  FakeStderr err;
  ProgressLine line("map.octomap", true, err.output(false));
  line.start();
  for (int i = 0; i <= 250; ++i) {
    line.update(static_cast<std::uint64_t>(i), 250, "profiles");
    err.now += 0.1;  // 25 s in all
  }
  line.finish();
  EXPECT_EQ(err.written.find('\r'), std::string::npos);
  EXPECT_EQ(err.written.find('\033'), std::string::npos);
  EXPECT_EQ(std::count(err.written.begin(), err.written.end(), '\n'), 2);  // at 10 s and 20 s
  EXPECT_THAT(err.written, HasSubstr("map.octomap: [########............]   40 %  10 profiles/s  "
                                     "ETA 15 s, 10 s so far\n"));
}

TEST(ProgressLine, QuietShowsNothing) {
  FakeStderr err;
  ProgressLine line("map.octomap", false, err.output(true));
  line.start();
  line.update(5, 10, "profiles");
  line.finish();
  EXPECT_EQ(err.written, "");
}

TEST(ProgressLine, CountsBytesThroughAStream) {
  FakeStderr err;
  ProgressLine line("export.octree", true, err.output(true));
  const ProgressCallback progress = line.callback();
  std::string sink;
  struct StringBuf : std::streambuf {
    std::string& s;
    explicit StringBuf(std::string& t) : s(t) {}
    int_type overflow(int_type c) override {
      s.push_back(static_cast<char>(c));
      return c;
    }
    std::streamsize xsputn(const char* p, std::streamsize n) override {
      s.append(p, static_cast<std::size_t>(n));
      return n;
    }
  } target(sink);
  CountingStreambuf counted(&target, progress, 4u << 20);
  std::ostream out(&counted);
  const std::string mib(1u << 20, 'x');
  out << mib << mib;
  err.now += 1.0;
  out << mib;
  out.flush();
  EXPECT_EQ(sink.size(), 3u << 20);
  EXPECT_THAT(line.status(err.now), HasSubstr("75 %"));
}

}  // namespace
}  // namespace cellmap
