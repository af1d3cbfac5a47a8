// RobCalibrator-style profiles: OpenCV FileStorage YAML per profile (scan_line: x, y, z, ...) and
// one robot flange pose per profile.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "pipeline/core/error.hpp"
#include "stages/import/poses_io.hpp"
#include "stages/import/readers.hpp"
#include "stages/import/text_table.hpp"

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

/// OpenCV's parser reports "<file>(<line>): <what>" (in `func` on OpenCV 4.6, in `err` on
/// others): the error names the line.
InputError parseError(const cv::Exception& e, const fs::path& file) {
  for (const std::string& text : {e.func, e.err}) {
    const auto close = text.rfind("): ");
    const auto open = close == std::string::npos ? close : text.rfind('(', close);
    if (open == std::string::npos) continue;
    std::int64_t line = 0;
    if (!parseInteger(std::string_view(text).substr(open + 1, close - open - 1), line)) continue;
    return InputError("not valid OpenCV YAML: " + text.substr(close + 3),
                      Location{file.string(), static_cast<int>(line), {}});
  }
  return InputError(std::string("OpenCV could not parse the file: ") + e.what(),
                    Location{file.string(), {}, {}});
}

/// The x, y, z triplets of one profile file (mm).
std::vector<Eigen::Vector3f> readScanLine(const fs::path& file) {
  const Location at{file.string(), {}, "scan_line"};
  if (!fs::is_regular_file(file))
    throw InputError("file does not exist", Location{file.string(), {}, {}});
  std::vector<double> values;
  try {
    cv::FileStorage storage(file.string(), cv::FileStorage::READ);
    if (!storage.isOpened())
      throw InputError("not an OpenCV FileStorage file", Location{file.string(), {}, {}});
    const cv::FileNode node = storage["scan_line"];
    if (node.empty()) throw InputError("missing key 'scan_line'", Location{file.string(), {}, {}});
    if (!node.isSeq()) throw InputError("expected a list of x, y, z values (mm)", at);
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!(*it).isReal() && !(*it).isInt())
        throw InputError("element " + std::to_string(values.size()) + " is not a number", at);
      values.push_back(static_cast<double>(*it));
    }
  } catch (const cv::Exception& e) {
    throw parseError(e, file);
  }
  if (values.empty() || values.size() % 3 != 0)
    throw InputError("expected x, y, z triplets, got " + std::to_string(values.size()) + " values",
                     at);
  std::vector<Eigen::Vector3f> points;
  for (std::size_t i = 0; i < values.size(); i += 3) {
    const Eigen::Vector3d p(values[i], values[i + 1], values[i + 2]);
    if (std::isinf(p.x()) || std::isinf(p.y()) || std::isinf(p.z()))
      throw InputError("point " + std::to_string(i / 3) + " is infinite", at);
    points.push_back(p.cast<float>());
  }
  return points;
}

}  // namespace

void sortNaturally(std::vector<fs::path>& files) {
  std::stable_sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return naturalLess(a.filename().string(), b.filename().string());
  });
}

VendorPass readRobotProfiles(std::vector<fs::path> files, const fs::path& poses) {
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
