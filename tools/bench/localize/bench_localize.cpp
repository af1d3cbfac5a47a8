// bench_localize [--runs N] [--threads T]
//
// Side by side in one run, on the same scene, model and start (20 mm and 10 degrees off the truth)
// and with the same coarse-to-fine correspondence distances (the IcpOptions default schedule,
// the scene voxel-averaged per level the same way for every method):
//   ours ICP   cellmap::align (point-to-plane), ICP alone
//   ours stage cellmap::localizePart, the localize.icp stage's work around the same ICP: the mesh
//              sampled (1 mm), the scene cropped around the start, then the ICP
//   ours GICP  cellmap::alignGicp (plane-to-plane)
//   PCL ICP    pcl::IterativeClosestPoint<PointXYZ, PointXYZ>
//   PCL GICP   pcl::GeneralizedIterativeClosestPoint<PointXYZ, PointXYZ>
// The model is the sampled surface (1 mm) of the Stanford bunny mesh
// (../shared/data/stanford_bunny/reconstruction/bun_zipper.ply; a generated bumpy sphere when
// absent). Scenes: one-sided dense samples of the mesh with 0.1 mm noise, ~0.1 M and ~1 M
// points, and the real bunny scans where present. Per method: median wall time of the whole call
// (model kd-tree and covariances included), translation and rotation error against the truth,
// and for our methods the ratio of the faster PCL method's time to ours. Ours run on every
// hardware thread by default (as the stage does), PCL's ICP and GICP on one; --threads 1 runs
// ours on one too.
// GCC 12 reports a false -Warray-bounds inside Eigen's SSE loads when PCL's SVD transformation
// estimation instantiates Eigen::umeyama for float (a known GCC/Eigen issue); the state must be set
// before Eigen is first included, as the warning is located in the inlined header code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "stages/localization/alignment_support.hpp"
#include "stages/localization/gicp.hpp"
#include "stages/localization/icp.hpp"
#include "stages/localization/model.hpp"
#include "stages/localization/stage/localization_stages.hpp"
#include "tests/support/stanford_bunny.hpp"

namespace {

using cellmap::Localization;
using cellmap::Pose;
using cellmap::SampledModel;
using Points = std::vector<Eigen::Vector3d>;
constexpr double kDeg = M_PI / 180.0;

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const Points& points) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (const Eigen::Vector3d& p : points)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  return cloud;
}

Pose perturbed(const Pose& T_truth) {
  Pose delta = Pose::Identity();
  delta.linear() = Eigen::AngleAxisd(10.0 * kDeg, Eigen::Vector3d(1, -2, 1).normalized()).matrix();
  delta.translation() = 0.020 * Eigen::Vector3d(2, 1, -1).normalized();
  return T_truth * delta;
}

/// A bumpy sphere of radius ~5 cm, for checkouts without the bunny.
cellmap::TriangleModel generatedMesh() {
  cellmap::TriangleModel mesh;
  const int rings = 60, segments = 120;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double theta = M_PI * i / rings, phi = 2.0 * M_PI * j / segments;
      const double r = 0.05 * (1.0 + 0.1 * std::sin(5 * theta) * std::cos(3 * phi));
      mesh.vertices.emplace_back(r * std::sin(theta) * std::cos(phi),
                                 r * std::sin(theta) * std::sin(phi), r * std::cos(theta));
    }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const int a = i * segments + j, b = i * segments + (j + 1) % segments;
      const int c = a + segments, d = b + segments;
      mesh.triangles.emplace_back(a, c, b);
      mesh.triangles.emplace_back(b, c, d);
    }
  return mesh;
}

struct Scene {
  std::string name;
  Points points;
  Pose T_world_part;
};

/// One-sided samples of the mesh, about `count` of them, with 0.1 mm noise, in the world.
Scene syntheticScene(const cellmap::TriangleModel& mesh, std::size_t count, const Pose& T) {
  const Eigen::Vector3d view(0.3, 0.4, -1.0);
  const double probe = 0.002;
  const std::size_t probe_count =
      cellmap::sampleSurface(mesh, {probe, 7, std::vector<Eigen::Vector3d>{view}}).points.size();
  const double spacing = probe * std::sqrt(static_cast<double>(probe_count) / count);
  const SampledModel seen =
      cellmap::sampleSurface(mesh, {spacing, 11, std::vector<Eigen::Vector3d>{view}});
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.0001);
  Scene scene{"", {}, T};
  scene.points.reserve(seen.points.size());
  for (const Eigen::Vector3d& p : seen.points)
    scene.points.push_back(T * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  char name[64];
  std::snprintf(name, sizeof name, "synthetic %.2f M", scene.points.size() / 1e6);
  scene.name = name;
  return scene;
}

/// PCL's registration on our schedule: voxel-averaged scene per level, that level's
/// correspondence distance, the previous level's result as the guess.
template <typename Registration>
Pose pclAlign(Registration& registration, const Points& scene, const Points& model,
              const Pose& T_world_part_initial, const cellmap::IcpOptions& options) {
  registration.setInputTarget(toPcl(model));
  registration.setMaximumIterations(options.max_iterations);
  Eigen::Matrix4f T_part_world = T_world_part_initial.inverse().matrix().cast<float>();
  pcl::PointCloud<pcl::PointXYZ> aligned;
  for (const cellmap::IcpLevel& level : options.schedule) {
    registration.setInputSource(toPcl(cellmap::alignment::voxelAverage(scene, level.voxel_m)));
    registration.setMaxCorrespondenceDistance(level.max_correspondence_m);
    registration.align(aligned, T_part_world);
    T_part_world = registration.getFinalTransformation();
  }
  Pose T = Pose::Identity();
  T.matrix() = T_part_world.cast<double>();
  return T.inverse();
}

struct Row {
  std::string method;
  double seconds = 0.0;
  double translation_mm = 0.0;
  double rotation_deg = 0.0;
};

Row timed(const std::string& method, int runs, const Pose& T_truth,
          const std::function<Pose()>& run) {
  std::vector<double> times;
  Pose T = Pose::Identity();
  for (int r = 0; r < runs; ++r) {
    const auto start = std::chrono::steady_clock::now();
    T = run();
    times.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(times.begin(), times.end());
  return {method, times[times.size() / 2], cellmap::translationDistance(T, T_truth) * 1e3,
          cellmap::rotationAngle(T, T_truth) / kDeg};
}

void benchmark(const Scene& scene, const cellmap::TriangleModel& mesh, const SampledModel& model,
               int runs, int threads) {
  const Pose start = perturbed(scene.T_world_part);
  cellmap::IcpOptions icp_options;
  icp_options.threads = threads;
  cellmap::GicpOptions gicp_options;
  gicp_options.threads = threads;
  std::vector<Row> rows;
  rows.push_back(timed("ours ICP", runs, scene.T_world_part, [&] {
    return cellmap::align(scene.points, model, start, icp_options).T_world_part;
  }));
  // The whole stage around the same ICP: the mesh sampled, the scene cropped around the start.
  rows.push_back(timed("ours stage", runs, scene.T_world_part, [&] {
    cellmap::LocalizeIcpConfig config;
    config.icp = icp_options;
    config.visible_only = false;
    config.remove_plane = false;
    cellmap::LocalizationScan scan;
    scan.points = scene.points;
    return cellmap::localizePart(scan, mesh, start, config).result.T_world_part;
  }));
  rows.push_back(timed("ours GICP", runs, scene.T_world_part, [&] {
    return cellmap::alignGicp(scene.points, model, start, gicp_options).T_world_part;
  }));
  rows.push_back(timed("PCL ICP", runs, scene.T_world_part, [&] {
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
    icp.setTransformationEpsilon(1e-12);  // squared translation: 1 um, as ours
    return pclAlign(icp, scene.points, model.points, start, icp_options);
  }));
  rows.push_back(timed("PCL GICP", runs, scene.T_world_part, [&] {
    pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
    gicp.setTransformationEpsilon(1e-6);  // translation (m) and rotation, as ours
    gicp.setRotationEpsilon(1e-6);
    return pclAlign(gicp, scene.points, model.points, start, icp_options);
  }));
  const double fastest_pcl = std::min(rows[3].seconds, rows[4].seconds);
  std::printf("\n%s: %zu scene points, %zu model samples, median of %d runs\n", scene.name.c_str(),
              scene.points.size(), model.points.size(), runs);
  std::printf("  %-10s %10s %10s %10s %14s\n", "method", "time [s]", "dt [mm]", "dR [deg]",
              "fastest PCL/x");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::printf("  %-10s %10.4f %10.4f %10.4f", rows[i].method.c_str(), rows[i].seconds,
                rows[i].translation_mm, rows[i].rotation_deg);
    if (i < 3)
      std::printf(" %13.1fx\n", fastest_pcl / rows[i].seconds);
    else
      std::printf(" %14s\n", "");
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  int threads = 0;  // ours: 0 = every hardware thread (the default); PCL's ICP and GICP use one
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--runs") runs = std::max(1, std::atoi(argv[i + 1]));
    if (std::string(argv[i]) == "--threads") threads = std::max(0, std::atoi(argv[i + 1]));
  }
  std::printf("our threads: %d (%s)\n", cellmap::alignment::threadCount(threads),
              threads == 0 ? "every hardware thread, the default" : "--threads");

  const std::filesystem::path bunny = std::filesystem::path(CELLMAP_SHARED_DATA) / "stanford_bunny";
  const std::filesystem::path mesh_path = bunny / "reconstruction" / "bun_zipper.ply";
  const bool have_bunny = std::filesystem::exists(mesh_path);
  const cellmap::TriangleModel mesh = have_bunny ? cellmap::loadModel(mesh_path) : generatedMesh();
  std::printf("model: %s\n", have_bunny ? mesh_path.c_str() : "generated bumpy sphere");
  const SampledModel model = cellmap::sampleSurface(mesh, {0.001, 1, std::nullopt});

  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 1, 0.3).normalized()).matrix();
  T.translation() = Eigen::Vector3d(0.4, -0.2, 0.9);
  for (const std::size_t count : {std::size_t{100000}, std::size_t{1000000}})
    benchmark(syntheticScene(mesh, count, T), mesh, model, runs, threads);

  if (have_bunny)
    for (const std::string scan : {"bun000", "bun045", "bun090", "bun315"}) {
      const std::optional<Pose> truth =
          cellmap::stanford::bunnyTruth(bunny / "data" / "bun.conf", scan + ".ply");
      Scene scene{scan, cellmap::stanford::readAsciiPlyVertices(bunny / "data" / (scan + ".ply")),
                  truth.value_or(Pose::Identity())};
      if (scene.points.empty() || !truth) continue;
      benchmark(scene, mesh, model, runs, threads);
    }
  return 0;
}
