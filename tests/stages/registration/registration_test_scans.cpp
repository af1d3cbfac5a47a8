#include "tests/stages/registration/registration_test_scans.hpp"

#include <algorithm>
#include <random>

#include "stages/profiles/load.hpp"
#include "stages/registration/pass_registration.hpp"
#include "tests/support/test_support.hpp"
#include "tools/simulator/mesh.hpp"
#include "tools/simulator/mesh_gen.hpp"
#include "tools/simulator/simulate.hpp"

namespace cellmap::test {

Pose randomPassError(double translation_m, double rotation_rad, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const auto direction = [&] { return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized(); };
  Pose E = Pose::Identity();
  E.translation() = translation_m * direction();
  E.linear() = Eigen::AngleAxisd(rotation_rad, direction()).toRotationMatrix();
  return E;
}

namespace {

PerturbedScan perturb(SensorCloud truth, std::vector<Pose> errors) {
  PerturbedScan scan{std::move(truth), {}, std::move(errors)};
  scan.recorded = scan.truth;
  for (std::uint32_t p = 0; p < scan.errors.size(); ++p)
    applyPassCorrection(scan.recorded, p, scan.errors[p]);
  return scan;
}

}  // namespace

const PerturbedScan& boxOnPalletWithPoseErrors() {
  static const PerturbedScan scan = [] {
    const TempDir dir;
    sim::writeStl(dir / "floor.stl", sim::makeFloor(3.0));
    sim::writeStl(dir / "pallet.stl", sim::makeEurPallet());
    sim::writeStl(dir / "box.stl", sim::makeOpenBox());
    // The circle first: it sees every outer wall, so every pass has surfaces of all three
    // directions in common with it. The line passes look diagonally down, each at two walls.
    const auto scene = writeFile(dir / "scene.yaml", R"(
name: registration_box_on_pallet
seed: 11
meshes:
  floor: {file: floor.stl, units: m, T_world_floor: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}}
  pallet: {file: pallet.stl, units: m, T_world_pallet: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}}
  box: {file: box.stl, units: m, T_world_box: {position: [0.04, -0.03, 0.144], orientation: [0, 0, 0.0697565, 0.9975641]}}
sensor:
  points_per_profile: 300
  field_width: 500 mm
  standoff: 550 mm
  measuring_range: 500 mm
  triangulation_angle: 25 deg
  profile_rate_hz: 400
  range_noise: 0.15 mm
  outlier_rate: 0.0005
robot:
  T_flange_sensor: {position: [0.0, 0.05, 0.15], orientation: [0, 0, 0.7071068, 0.7071068]}
passes:
  - {name: circle, sweep: arc, start: [-0.46, -0.03, 0.75], center: [0.04, -0.03, 0.75],
     axis: [0, 0, 1], angle: 360 deg, speed_mm_s: 1500, sensor_z: [0.5735764, 0, -0.8191520],
     sensor_x: [1, 0, 0]}
  - {name: diagonal_a, sweep: line, start: [-0.55, -0.45, 0.75], end: [0.45, -0.45, 0.75],
     speed_mm_s: 1000, sensor_z: [0.35, 0.35, -0.87], sensor_x: [0, 1, 0]}
  - {name: diagonal_b, sweep: line, start: [0.6, 0.4, 0.75], end: [-0.4, 0.4, 0.75],
     speed_mm_s: 1000, sensor_z: [-0.35, -0.35, -0.87], sensor_x: [0, 1, 0]}
  - {name: diagonal_c, sweep: line, start: [0.5, -0.55, 0.75], end: [0.5, 0.45, 0.75],
     speed_mm_s: 1000, sensor_z: [-0.35, 0.35, -0.87], sensor_x: [1, 0, 0]}
)");
    (void)sim::simulate(scene, dir / "dataset");
    SensorCloud truth = loadDataset(readDataset(dir / "dataset")).cloud;
    std::vector<Pose> errors;
    for (unsigned p = 0; p < truth.passes.size(); ++p)
      errors.push_back(randomPassError(0.001, 0.1 * M_PI / 180.0, kSeed + p));
    return perturb(std::move(truth), std::move(errors));
  }();
  return scan;
}

PerturbedScan twoPassScene(const Pose& error, int profiles) {
  // Surfaces as (corner, edge u, edge v): floor, box top and four sides, a 30 deg wedge.
  struct Patch {
    Eigen::Vector3d corner, u, v;
  };
  const std::vector<Patch> patches = {
      {{0.0, 0.0, 0.0}, {0.3, 0.0, 0.0}, {0.0, 0.3, 0.0}},
      {{0.1, 0.1, 0.06}, {0.08, 0.0, 0.0}, {0.0, 0.1, 0.0}},
      {{0.1, 0.1, 0.0}, {0.08, 0.0, 0.0}, {0.0, 0.0, 0.06}},
      {{0.1, 0.2, 0.0}, {0.08, 0.0, 0.0}, {0.0, 0.0, 0.06}},
      {{0.1, 0.1, 0.0}, {0.0, 0.1, 0.0}, {0.0, 0.0, 0.06}},
      {{0.18, 0.1, 0.0}, {0.0, 0.1, 0.0}, {0.0, 0.0, 0.06}},
      {{0.22, 0.05, 0.0}, {0.05, 0.0, 0.0289}, {0.0, 0.08, 0.0}},
  };
  SensorCloud truth;
  truth.passes = {"a", "b"};
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.00005);
  for (std::uint32_t pass = 0; pass < 2; ++pass) {
    const auto first = static_cast<std::uint32_t>(truth.profiles.size());
    for (int k = 0; k < profiles; ++k) {
      ProfileInfo info;
      info.pass = pass;
      info.index = static_cast<std::uint32_t>(k);
      info.T_world_sensor.translation() =
          Eigen::Vector3d(0.3 * (k + 0.5) / profiles, 0.15, 0.4 + 0.05 * pass);
      truth.profiles.push_back(info);
    }
    for (const Patch& patch : patches) {
      const auto n = static_cast<int>(patch.u.cross(patch.v).norm() / (0.0015 * 0.0015));
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d q = patch.corner + unit(rng) * patch.u + unit(rng) * patch.v +
                                  Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        const int k = std::clamp(static_cast<int>(q.x() / 0.3 * profiles), 0, profiles - 1);
        truth.push(q.cast<float>(), first + static_cast<std::uint32_t>(k));
      }
    }
  }
  return perturb(std::move(truth), {Pose::Identity(), error});
}

PassResidual passResidual(const SensorCloud& truth, const SensorCloud& registered,
                          std::uint32_t pass, const Pose& frame) {
  PassResidual r;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const ProfileInfo& info = truth.profiles[truth.profile[i]];
    if (info.pass != pass) continue;
    const Eigen::Vector3d p_true = frame * truth.points[i].cast<double>();
    const Eigen::Vector3d p = registered.points[i].cast<double>();
    r.max_point_m = std::max(r.max_point_m, (p - p_true).norm());
    const Pose& T_after = registered.profiles[registered.profile[i]].T_world_sensor;
    const Eigen::Vector3d in_sensor_before =
        info.T_world_sensor.inverse() * truth.points[i].cast<double>();
    r.max_ray_change_m =
        std::max(r.max_ray_change_m, (T_after.inverse() * p - in_sensor_before).norm());
  }
  for (std::size_t k = 0; k < truth.profiles.size(); ++k) {
    if (truth.profiles[k].pass != pass) continue;
    const Pose T_true = frame * truth.profiles[k].T_world_sensor;
    const Pose& T = registered.profiles[k].T_world_sensor;
    r.max_origin_m = std::max(r.max_origin_m, translationDistance(T, T_true));
    r.max_rotation_rad = std::max(r.max_rotation_rad, rotationAngle(T, T_true));
  }
  return r;
}

}  // namespace cellmap::test
