// The real recordings beside the checkout: the five SICK height maps and the RobCalibrator sphere
// profiles, imported and loaded back; geometry checked against what their PROVENANCE.txt states.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

#include "tests/stages/import/import_test_support.hpp"

namespace cellmap::import {
namespace {

using test::importAndLoad;
using test::requestFor;
using test::TempDir;

struct SickCase {
  const char* file;
  std::size_t width, height;
  double pixel_x_mm, pixel_y_mm;
  std::int64_t encoder_first, encoder_last;  ///< 0, 0: none
  double z_min_mm, z_max_mm;                 ///< NaN: not stated
};

struct Extent {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(1e9), max = Eigen::Vector3d::Constant(-1e9);
};

Extent extentMm(const LoadResult& r) {
  Extent e;
  for (const auto& p : r.cloud.points) {
    e.min = e.min.cwiseMin(p.cast<double>() * 1e3);
    e.max = e.max.cwiseMax(p.cast<double>() * 1e3);
  }
  return e;
}

LoadResult importSick(const std::filesystem::path& file, const TempDir& dir) {
  ImportRequest r = requestFor(Format::SickJson, {file}, dir / "out");
  return importAndLoad(r);
}

TEST(ImportSickReal, AllFiveHeightMapsComeOutAsTheProvenanceStates) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "sick_heightmaps");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // PROVENANCE.txt: sizes, pixel sizes, encoder ranges, z ranges (rounded to 0.1 mm).
  const SickCase cases[] = {
      {"StripGroove_image_9.json", 648, 550, 0.10119, 0.1, 47934, 50679, 38.8, 76.2},
      {"HighLowPoint_image_4.json", 648, 500, 0.10119, 0.1, 18728, 21223, 48.2, 56.6},
      {"OCR_3D_image_42.json", 648, 500, 0.10119, 0.1, 205043, 207538, nan, nan},
      {"OCR_3D_image_34.json", 648, 989, 0.10119, 0.1, 269984, 274924, nan, nan},
      {"EdgeMatcher3D_teachImages.json", 800, 808, 0.2156, 0.21, 0, 0, nan, nan},
  };
  for (const SickCase& c : cases) {
    SCOPED_TRACE(c.file);
    TempDir dir;
    const LoadResult r = importSick(data / c.file, dir);
    const Dataset d = readDataset(dir / "out");
    EXPECT_EQ(d.sensor.points_per_profile, c.width);
    ASSERT_EQ(r.cloud.profiles.size(), c.height);
    EXPECT_GT(r.cloud.size(), c.width * c.height / 2);
    EXPECT_EQ(r.stats.points_read, c.width * c.height);
    // Rows are PixelSize.y apart along +y; the sensor looks straight down.
    const auto& first = r.cloud.profiles.front().T_world_sensor;
    const auto& last = r.cloud.profiles.back().T_world_sensor;
    EXPECT_NEAR((last.translation() - first.translation()).y() * 1e3,
                c.pixel_y_mm * static_cast<double>(c.height - 1), 1e-3 * c.height);
    EXPECT_LT((first.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
    // x across the profile: adjacent columns PixelSize.x apart.
    const Extent e = extentMm(r);
    EXPECT_LE(e.max.x() - e.min.x(), c.pixel_x_mm * static_cast<double>(c.width - 1) + 1e-3);
    const auto stamps = readStamps(d.passes.front().stamps);
    EXPECT_EQ(stamps.front().encoder, c.encoder_first);
    EXPECT_EQ(stamps.back().encoder, c.encoder_last);
    if (!std::isnan(c.z_min_mm)) {
      EXPECT_NEAR(e.min.z(), c.z_min_mm, 0.05);
      EXPECT_NEAR(e.max.z(), c.z_max_mm, 0.05);
    }
  }
}

/// Median world height (mm) per 0.5 mm bin of x, over the cloud's central rows.
std::map<int, double> heightProfile(const LoadResult& r) {
  std::map<int, std::vector<double>> bins;
  for (const auto& p : r.cloud.points)
    bins[static_cast<int>(std::floor(p.x() * 2e3))].push_back(p.z() * 1e3);
  std::map<int, double> out;
  for (auto& [bin, v] : bins) {
    if (v.size() < 100) continue;  // edges and stray returns
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    out[bin] = v[v.size() / 2];
  }
  return out;
}

TEST(ImportSickReal, TheGrooveOfTheStripIsMillimetresDeepAndWide) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "sick_heightmaps");
  TempDir dir;
  const LoadResult r = importSick(data / "StripGroove_image_9.json", dir);
  const auto profile = heightProfile(r);
  ASSERT_GT(profile.size(), 50u);
  double top = 0;
  for (const auto& [bin, z] : profile) top = std::max(top, z);
  // The groove: the bins well below the top, between bins at the top on both sides.
  int first = 0, last = 0, count = 0;
  double floor = 1e9;
  for (const auto& [bin, z] : profile)
    if (z < top - 5.0) {
      if (count++ == 0) first = bin;
      last = bin;
      floor = std::min(floor, z);
    }
  const double width = (last - first + 1) * 0.5, depth = top - floor;
  std::cout << "strip top " << top << " mm, groove " << depth << " mm deep, " << width
            << " mm wide, at x " << first * 0.5 << " .. " << (last + 1) * 0.5 << " mm\n";
  EXPECT_EQ(count, last - first + 1) << "the low bins are not one groove";
  EXPECT_NEAR(top, 75.3, 0.5);  // the strip's top: PROVENANCE's z range tops out at 76.2
  EXPECT_GT(depth, 10.0);
  EXPECT_LT(depth, 15.0);
  EXPECT_GT(width, 6.0);
  EXPECT_LT(width, 10.0);
  EXPECT_GT(profile.begin()->second, top - 1.0);   // the strip left of the groove
  EXPECT_GT(profile.rbegin()->second, top - 1.0);  // and right of it
}

/// Least-squares sphere (geometric distance, Gauss-Newton from the algebraic fit).
struct Sphere {
  Eigen::Vector3d centre;
  double radius = 0, rms = 0;
};

Sphere fitSphere(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::MatrixXd A(pts.size(), 4);
  Eigen::VectorXd b(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    A.row(i) << 2 * pts[i].transpose(), 1.0;
    b[i] = pts[i].squaredNorm();
  }
  const Eigen::Vector4d s = A.colPivHouseholderQr().solve(b);
  Sphere sp{s.head<3>(), std::sqrt(s[3] + s.head<3>().squaredNorm()), 0};
  for (int it = 0; it < 20; ++it) {
    Eigen::MatrixXd J(pts.size(), 4);
    Eigen::VectorXd res(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector3d d = pts[i] - sp.centre;
      const double n = d.norm();
      res[i] = n - sp.radius;
      J.row(i) << -d.transpose() / n, -1.0;
    }
    const Eigen::Vector4d step = J.colPivHouseholderQr().solve(-res);
    sp.centre += step.head<3>();
    sp.radius += step[3];
    sp.rms = std::sqrt(res.squaredNorm() / static_cast<double>(pts.size()));
    if (step.norm() < 1e-12) break;
  }
  return sp;
}

Sphere importSphere(const std::filesystem::path& folder, const TempDir& dir) {
  ImportRequest r = requestFor(Format::RobotProfiles, {folder}, dir / "out");
  // The emitter's standoff is in none of these files; 200 mm puts every ray in front of the
  // sensor within its range (the world points do not depend on it, only the rays' origins).
  r.frame.standoff_mm = 200.0;
  const LoadResult result = importAndLoad(r);
  EXPECT_EQ(result.cloud.profiles.size(), 15u);
  std::vector<Eigen::Vector3d> mm;
  for (const auto& p : result.cloud.points) mm.push_back(p.cast<double>() * 1e3);
  const Sphere s = fitSphere(mm);
  std::cout << folder.string() << ": " << mm.size() << " points, sphere r = " << s.radius
            << " mm, RMS " << s.rms << " mm, centre " << s.centre.transpose() << " mm\n";
  return s;
}

TEST(ImportRobotProfilesReal, TheFifteenProfilesLieOnTheFortyMillimetreSphere) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "robcal_line_profiles");
  TempDir dir;
  // T_world_point = T_base_flange(x y z W P R, R = Rz·Ry·Rx) * HTM (sensor -> flange) * p.
  const Sphere s = importSphere(data / "ScanData", dir);
  EXPECT_NEAR(s.radius, 40.0, 0.1);
  EXPECT_LE(s.rms, 0.15);
}

TEST(ImportRobotProfilesReal, TheSecondSessionLiesOnItToo) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "robcal_line_profiles");
  TempDir dir;
  // PROVENANCE: this session's own calibration gives r = 39.975 mm, RMS 0.202 mm.
  const Sphere s = importSphere(data / "ScanData" / "tmp" / "10.30", dir);
  EXPECT_NEAR(s.radius, 40.0, 0.1);
  EXPECT_LE(s.rms, 0.25);
}

}  // namespace
}  // namespace cellmap::import
