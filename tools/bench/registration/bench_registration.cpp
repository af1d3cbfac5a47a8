// bench_registration [--dataset DIR]
//
// The shipped scan (datasets/box_on_pallet, whose recorded poses are the truth) with every pass
// moved by its own rigid error of 1 mm and 0.1 deg (seeded directions), registered to the first
// pass in two pass orders: the dataset's (the straight-down pass first) and the circle first.
// Side by side in one run, on the same 2 mm voxel-averaged inputs, the same correspondence
// distances (10 mm, then 2 mm) and iterations:
//   ours ICP    registerPasses, point-to-plane (cellmap::align)
//   ours GICP   registerPasses, plane-to-plane (cellmap::alignGicp)
//   PCL NDT     registerPasses, pcl::NormalDistributionsTransform (2 cm cells)
//   PCL ICP     pcl::IterativeClosestPoint<PointXYZ, PointXYZ>
//   PCL GICP    pcl::GeneralizedIterativeClosestPoint<PointXYZ, PointXYZ>
// Per pass: how far its points end from their true alignment (max over the pass's points, mm),
// and the wall time of the method; per method the total and the ratio of PCL ICP's time to its.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Warray-bounds"  // GCC 12 / Eigen umeyama, see bench_localize
#endif

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "stages/localization/alignment_support.hpp"
#include "stages/profiles/load.hpp"
#include "stages/registration/pass_registration.hpp"

namespace {

using cellmap::Pose;
using cellmap::SensorCloud;
using Points = std::vector<Eigen::Vector3d>;

Pose passError(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const auto direction = [&] { return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized(); };
  Pose E = Pose::Identity();
  E.translation() = 0.001 * direction();
  E.linear() = Eigen::AngleAxisd(0.1 * M_PI / 180.0, direction()).toRotationMatrix();
  return E;
}

std::vector<Points> pointsByPass(const SensorCloud& cloud) {
  std::vector<Points> out(cloud.passes.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    out[cloud.profiles[cloud.profile[i]].pass].push_back(cloud.points[i].cast<double>());
  return out;
}

/// Largest distance of a pass's points, corrected, from where its true alignment to the
/// reference puts them: |C E_p q - E_0 q| over the true points q.
double residualMm(const Points& truth, const Pose& E_pass, const Pose& E_reference,
                  const Pose& correction) {
  double worst = 0.0;
  for (const auto& q : truth)
    worst = std::max(worst, (correction * (E_pass * q) - E_reference * q).norm());
  return worst * 1e3;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const Points& points) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : points)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  return cloud;
}

template <class Registration>
Pose pclAlign(Registration& reg, const Points& source, const Points& target) {
  reg.setInputTarget(toPcl(target));
  reg.setInputSource(toPcl(source));
  reg.setMaximumIterations(30);
  reg.setTransformationEpsilon(1e-12);
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  pcl::PointCloud<pcl::PointXYZ> aligned;
  for (const double distance : {0.01, 0.002}) {
    reg.setMaxCorrespondenceDistance(distance);
    reg.align(aligned, T);
    T = reg.getFinalTransformation();
  }
  Pose C = Pose::Identity();
  C.matrix() = T.cast<double>();
  return C;
}

double seconds(const std::function<void()>& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  std::string dataset_dir = std::string(CELLMAP_SOURCE_DIR) + "/datasets/box_on_pallet";
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--dataset") == 0) dataset_dir = argv[i + 1];
  const cellmap::Dataset dataset = cellmap::readDataset(dataset_dir);

  for (const std::vector<std::string>& order :
       {std::vector<std::string>{},
        std::vector<std::string>{"pass_3", "pass_0", "pass_1", "pass_2"}}) {
    cellmap::LoadOptions load;
    load.passes = order;
    const SensorCloud truth = cellmap::loadDataset(dataset, load).cloud;
    std::vector<Pose> errors;
    SensorCloud recorded = truth;
    for (std::uint32_t p = 0; p < truth.passes.size(); ++p) {
      errors.push_back(passError(20261213u + p));
      cellmap::applyPassCorrection(recorded, p, errors[p]);
    }
    const std::vector<Points> true_points = pointsByPass(truth);
    const std::vector<Points> recorded_points = pointsByPass(recorded);
    std::printf("\n%s first (%zu points); per pass: points off by at most (mm), seconds\n",
                truth.passes[0].c_str(), truth.size());
    std::printf("%-10s", "method");
    for (std::size_t p = 1; p < truth.passes.size(); ++p)
      std::printf(" %18s", truth.passes[p].c_str());
    std::printf(" %9s %s\n", "total s", "PCL ICP time / this");

    struct Row {
      std::string name;
      std::vector<double> error_mm, secs;
      double total = 0.0;
    };
    std::vector<Row> rows;
    // Ours and NDT: registerPasses (the stage's algorithm), per-pass times as it reports them.
    for (const auto& [name, method] :
         std::vector<std::pair<std::string, cellmap::RegistrationMethod>>{
             {"ours ICP", cellmap::RegistrationMethod::Icp},
             {"ours GICP", cellmap::RegistrationMethod::Gicp},
             {"PCL NDT", cellmap::RegistrationMethod::Ndt}}) {
      cellmap::RegistrationOptions options;
      options.method = method;
      cellmap::RegistrationResult result;
      Row row{name, {}, {}, seconds([&] { result = cellmap::registerPasses(recorded, options); })};
      for (std::size_t p = 1; p < truth.passes.size(); ++p) {
        row.error_mm.push_back(
            residualMm(true_points[p], errors[p], errors[0], result.passes[p].T_correction));
        row.secs.push_back(result.passes[p].seconds);
      }
      rows.push_back(row);
    }
    // PCL's ICP and GICP on the same voxel-averaged inputs, to the first pass.
    const Points target = cellmap::alignment::voxelAverage(recorded_points[0], 0.002);
    for (const std::string name : {"PCL ICP", "PCL GICP"}) {
      Row row{name, {}, {}, 0.0};
      for (std::size_t p = 1; p < truth.passes.size(); ++p) {
        Pose C;
        const double s = seconds([&] {
          const Points source = cellmap::alignment::voxelAverage(recorded_points[p], 0.002);
          if (name == "PCL ICP") {
            pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
            C = pclAlign(icp, source, target);
          } else {
            pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
            C = pclAlign(gicp, source, target);
          }
        });
        row.error_mm.push_back(residualMm(true_points[p], errors[p], errors[0], C));
        row.secs.push_back(s);
        row.total += s;
      }
      rows.push_back(row);
    }
    const double pcl_icp_total = rows[3].total;
    for (const Row& row : rows) {
      std::printf("%-10s", row.name.c_str());
      for (std::size_t p = 0; p < row.error_mm.size(); ++p)
        std::printf("   %6.3f mm %5.2f s", row.error_mm[p], row.secs[p]);
      std::printf(" %9.2f %.2f\n", row.total, pcl_icp_total / row.total);
    }
  }
  return 0;
}
