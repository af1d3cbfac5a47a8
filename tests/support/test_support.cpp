#include "tests/support/test_support.hpp"

#include <fstream>
#include <random>
#include <sstream>

namespace cellmap::test {

namespace fs = std::filesystem;

TempDir::TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "cellmap";
  for (auto& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_') c = '_';
  std::random_device rd;
  path_ = fs::temp_directory_path() / ("cellmap_test_" + name + "_" + std::to_string(rd()));
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  if (std::getenv("CELLMAP_KEEP_TEST_DIRS") == nullptr) fs::remove_all(path_, ec);
}

fs::path writeFile(const fs::path& path, const std::string& text) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path sourceDir() { return fs::path(CELLMAP_SOURCE_DIR); }

fs::path sharedData(const std::string& name) {
  const fs::path p = fs::path(CELLMAP_SHARED_DATA) / name;
  return fs::exists(p) ? p : fs::path();
}

::testing::AssertionResult poseNear(const Pose& estimate, const Pose& truth, double max_m,
                                    double max_rad) {
  const double dt = translationDistance(estimate, truth);
  const double dr = rotationAngle(estimate, truth);
  if (dt <= max_m && dr <= max_rad) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "pose off by " << dt * 1e3 << " mm (allowed " << max_m * 1e3 << ") and "
         << dr * 180.0 / M_PI << " deg (allowed " << max_rad * 180.0 / M_PI << ")";
}

}  // namespace cellmap::test
