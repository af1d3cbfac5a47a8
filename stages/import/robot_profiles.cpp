// RobCalibrator-style profiles: OpenCV FileStorage YAML per profile (scan_line: x, y, z, ...),
// read by cellmap itself, and one robot flange pose per profile.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <optional>
#include <string_view>

#include "pipeline/core/error.hpp"
#include "pipeline/io/file_bytes.hpp"
#include "pipeline/io/text_scan.hpp"
#include "stages/import/poses_io.hpp"
#include "stages/import/readers.hpp"

namespace cellmap::import {

namespace fs = std::filesystem;

namespace {

/// Name order with digit runs compared as numbers.
bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
    const bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
    if (da && db) {
      std::size_t ei = i, ej = j;
      while (ei < a.size() && std::isdigit(static_cast<unsigned char>(a[ei]))) ++ei;
      while (ej < b.size() && std::isdigit(static_cast<unsigned char>(b[ej]))) ++ej;
      const std::string na = a.substr(i, ei - i), nb = b.substr(j, ej - j);
      const std::size_t za = na.find_first_not_of('0'), zb = nb.find_first_not_of('0');
      const std::string ta = za == std::string::npos ? "" : na.substr(za);
      const std::string tb = zb == std::string::npos ? "" : nb.substr(zb);
      if (ta.size() != tb.size()) return ta.size() < tb.size();
      if (ta != tb) return ta < tb;
      i = ei;
      j = ej;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

/// A scan_line element: a number, .Nan / nan (no return) or OpenCV's .Inf (refused by the caller);
/// nullopt for anything else.
std::optional<float> scanValue(std::string_view token) {
  if (token == ".Nan" || token == ".NaN" || token == ".nan" || token == "nan" || token == "NaN")
    return std::numeric_limits<float>::quiet_NaN();
  std::string_view unsigned_token = token;
  if (!token.empty() && (token[0] == '-' || token[0] == '+')) unsigned_token.remove_prefix(1);
  if (unsigned_token == ".Inf" || unsigned_token == ".inf" || unsigned_token == "inf")
    return std::numeric_limits<float>::infinity();
  const auto v = io::parseNumber(token);
  if (!v || std::isnan(*v)) return std::nullopt;
  return static_cast<float>(*v);
}

}  // namespace

std::vector<Eigen::Vector3f> parseScanLine(const std::string& text, const std::string& file) {
  const auto fail = [&file](int line, const std::string& message) {
    throw InputError(message, Location{file, line, "scan_line"});
  };
  std::vector<float> values;
  bool seen = false;  // scan_line read
  std::size_t i = 0;
  int line = 1;
  const auto atLineEnd = [&] { return i >= text.size() || text[i] == '\n'; };
  while (i < text.size()) {
    // One top-level line: blank, a comment, a directive, the document marker, or `scan_line: [`.
    const std::size_t eol = std::min(text.find('\n', i), text.size());
    const std::string_view l(text.data() + i, eol - i);
    for (const char c : l)
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r')
        throw InputError("holds a control character (byte " +
                             std::to_string(static_cast<unsigned char>(c)) +
                             "): expected a profile file (OpenCV YAML text)",
                         Location{file, line, {}});
    const std::size_t first = l.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || l[first] == '#' || (first == 0 && l[0] == '%') ||
        l.substr(0, 3) == "---") {
      i = eol + 1;
      ++line;
      continue;
    }
    const std::string_view key = l.substr(0, l.find(':'));
    if (first != 0 || key != "scan_line" || key.size() == l.size())
      fail(line,
           "expected `scan_line: [x, y, z, ...]` (mm), the only key of a profile file, got '" +
               std::string(l.substr(0, 40)) + "'");
    if (seen) fail(line, "the key appears twice");
    seen = true;
    i += key.size() + 1;
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
    if (i >= text.size() || text[i] != '[')
      fail(line, "expected a flow list `[x, y, z, ...]` of numbers (mm) after `scan_line:`");
    ++i;
    // The list: numbers separated by commas, over any number of lines, up to `]`.
    bool closed = false;
    while (!closed) {
      while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r' ||
                                 text[i] == '\n' || text[i] == ',')) {
        if (text[i] == '\n') ++line;
        ++i;
      }
      if (i >= text.size()) fail(line, "the list `[` is not closed by `]`");
      if (text[i] == ']') {
        closed = true;
        ++i;
        break;
      }
      const std::size_t begin = i;
      while (i < text.size() && text[i] != ',' && text[i] != ']' && text[i] != ' ' &&
             text[i] != '\t' && text[i] != '\r' && text[i] != '\n')
        ++i;
      const std::string_view token(text.data() + begin, i - begin);
      const auto v = scanValue(token);
      if (!v)
        fail(line, "element " + std::to_string(values.size()) +
                       " is not a number (mm, or .Nan for no return): " + io::quoted(token));
      if (std::isinf(*v))
        fail(line, "point " + std::to_string(values.size() / 3) + " is infinite (" +
                       io::quoted(token) + ")");
      values.push_back(*v);
    }
    // Nothing but blanks or a comment after `]` on its line.
    while (!atLineEnd() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r')) ++i;
    if (!atLineEnd() && text[i] != '#') fail(line, "unexpected text after the list's `]`");
  }
  if (!seen) throw InputError("missing key 'scan_line'", Location{file, {}, {}});
  if (values.empty() || values.size() % 3 != 0)
    throw InputError("expected x, y, z triplets, got " + std::to_string(values.size()) + " values",
                     Location{file, {}, "scan_line"});
  std::vector<Eigen::Vector3f> points;
  points.reserve(values.size() / 3);
  for (std::size_t k = 0; k < values.size(); k += 3)
    points.emplace_back(values[k], values[k + 1], values[k + 2]);
  return points;
}

namespace {

/// The x, y, z triplets of one profile file (mm).
std::vector<Eigen::Vector3f> readScanLine(const fs::path& file) {
  return parseScanLine(io::readFileBytes(file, "profile file", kMaxProfileFileBytes),
                       file.string());
}

}  // namespace

void sortNaturally(std::vector<fs::path>& files) {
  std::stable_sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return naturalLess(a.filename().string(), b.filename().string());
  });
}

VendorPass readRobotProfiles(std::vector<fs::path> files, const fs::path& poses,
                             std::size_t max_points) {
  sortNaturally(files);
  const std::vector<Pose> flange = readPoseList(poses);
  if (flange.size() != files.size())
    throw InputError("holds " + std::to_string(flange.size()) + " poses but " +
                         std::to_string(files.size()) +
                         " profile files were given (one pose per "
                         "profile, in the profiles' name order)",
                     Location{poses.string(), {}, {}});
  std::vector<std::vector<Eigen::Vector3f>> profiles;
  std::size_t width = 0;
  for (const auto& f : files) {
    profiles.push_back(readScanLine(f));
    width = std::max(width, profiles.back().size());
    (void)checkedPointCount(profiles.size(), width, max_points, Location{f.string(), {}, {}});
  }
  VendorPass pass;
  pass.resize(files.size(), width, false);
  for (std::size_t r = 0; r < profiles.size(); ++r) {
    for (std::size_t c = 0; c < profiles[r].size(); ++c) {
      const Eigen::Vector3f& p = profiles[r][c];
      if (!p.allFinite()) continue;
      const std::size_t i = pass.index(r, c);
      pass.x[i] = p.x();
      pass.y[i] = p.y();
      pass.z[i] = p.z();
    }
  }
  pass.T_world_flange = flange;
  pass.sources = files;
  pass.sources.push_back(poses);
  return pass;
}

}  // namespace cellmap::import
