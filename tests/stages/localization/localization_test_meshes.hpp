#pragma once
/// Small geometry for the localization tests: an L-shaped prism (no rotational symmetry) written
/// as ASCII STL, a reader for the Stanford scans' vertices and their true poses, the 20 mm / 10
/// degree start the issue asks for.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "stages/localization/icp.hpp"
#include "stages/localization/model.hpp"
#include "tests/support/stanford_bunny.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::test {

/// An L profile (legs 80 mm and 50 mm, 20 mm thick) extruded 30 mm along z, outward winding.
inline std::vector<Eigen::Matrix3d> lShapeTriangles() {
  const double a = 0.08, b = 0.05, t = 0.02, h = 0.03;
  const std::vector<Eigen::Vector2d> profile = {{0, 0}, {a, 0}, {a, t}, {t, t}, {t, b}, {0, b}};
  std::vector<Eigen::Matrix3d> triangles;  // columns are the corners
  const auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                       const Eigen::Vector3d& r) {
    Eigen::Matrix3d m;
    m << p, q, r;
    triangles.push_back(m);
  };
  // Sides: the profile is counter-clockwise, so (edge x z) points outwards.
  for (std::size_t i = 0; i < profile.size(); ++i) {
    const Eigen::Vector2d& u = profile[i];
    const Eigen::Vector2d& v = profile[(i + 1) % profile.size()];
    add({u.x(), u.y(), 0}, {v.x(), v.y(), 0}, {v.x(), v.y(), h});
    add({u.x(), u.y(), 0}, {v.x(), v.y(), h}, {u.x(), u.y(), h});
  }
  // Top and bottom as two rectangles each.
  for (const auto& [x0, y0, x1, y1] : {std::array<double, 4>{0, 0, a, t}, {0, t, t, b}}) {
    add({x0, y0, h}, {x1, y0, h}, {x1, y1, h});
    add({x0, y0, h}, {x1, y1, h}, {x0, y1, h});
    add({x0, y0, 0}, {x1, y1, 0}, {x1, y0, 0});
    add({x0, y0, 0}, {x0, y1, 0}, {x1, y1, 0});
  }
  return triangles;
}

/// Writes triangles as ASCII STL, coordinates multiplied by scale.
inline void writeAsciiStl(const std::filesystem::path& path,
                          const std::vector<Eigen::Matrix3d>& triangles, double scale = 1.0) {
  std::ofstream out(path);
  out.precision(10);
  out << "solid part\n";
  for (const Eigen::Matrix3d& tri : triangles) {
    const Eigen::Vector3d n = (tri.col(1) - tri.col(0)).cross(tri.col(2) - tri.col(0)).normalized();
    out << " facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n  outer loop\n";
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d p = scale * tri.col(c);
      out << "   vertex " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    }
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid part\n";
}

/// The fixed start the issue asks for: 20 mm and 10 degrees off the truth.
inline Pose perturbed(const Pose& T_truth) {
  Pose delta = Pose::Identity();
  delta.linear() =
      Eigen::AngleAxisd(10.0 * (M_PI / 180.0), Eigen::Vector3d(1, -2, 1).normalized()).matrix();
  delta.translation() = 0.020 * Eigen::Vector3d(2, 1, -1).normalized();
  return T_truth * delta;
}

inline void report(const std::string& name, const Localization& r, const Pose& T_truth) {
  std::cout << name << ": " << translationDistance(r.T_world_part, T_truth) * 1e3 << " mm, "
            << rotationAngle(r.T_world_part, T_truth) / (M_PI / 180.0) << " deg, " << r.iterations
            << " iterations, fitness " << r.fitness << ", rmse " << r.inlier_rmse_m * 1e3
            << " mm, overlap " << r.overlap << ", " << r.seconds << " s\n";
}

/// The true pose of a Stanford scan (see stanford::bunnyTruth); a test failure if it is not listed.
inline Pose bunnyTruth(const std::filesystem::path& conf, const std::string& scan) {
  const std::optional<Pose> truth = stanford::bunnyTruth(conf, scan);
  if (!truth) ADD_FAILURE() << scan << " is not in " << conf;
  return truth.value_or(Pose::Identity());
}

/// A one-sided, noisy scan of the L-shaped part at a known pose, and the part's full model.
struct SyntheticScan {
  SampledModel model;                  ///< 1 mm samples of the whole surface (part frame)
  std::vector<Eigen::Vector3d> scene;  ///< other samples, seen from one side, 0.1 mm noise (world)
  Pose T_world_part = Pose::Identity();
};

/// Writes the L-shape as STL into `dir`, loads it back and makes the scan.
inline SyntheticScan syntheticLShapeScan(const std::filesystem::path& dir) {
  const auto path = dir / "l_shape.stl";
  writeAsciiStl(path, lShapeTriangles());
  const TriangleModel mesh = loadModel(path);
  SyntheticScan out;
  out.model = sampleSurface(mesh, {0.001, kSeed, std::nullopt});
  // The scan sees the part from one side only, with other samples than the model's.
  const SampledModel seen =
      sampleSurface(mesh, {0.0015, kSeed + 1, std::vector<Eigen::Vector3d>{{0.3, 0.4, -1.0}}});
  out.T_world_part.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 1, 0.3).normalized()).matrix();
  out.T_world_part.translation() = Eigen::Vector3d(0.4, -0.2, 0.9);
  std::mt19937 rng(kSeed);
  std::normal_distribution<double> noise(0.0, 0.0001);
  for (const Eigen::Vector3d& p : seen.points)
    out.scene.push_back(out.T_world_part * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  return out;
}

}  // namespace cellmap::test
