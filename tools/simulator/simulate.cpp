#include "tools/simulator/simulate.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <random>
#include <thread>

#include "pipeline/core/error.hpp"
#include "tools/simulator/line_laser_sensor.hpp"
#include "tools/simulator/robot_pass.hpp"
#include "tools/simulator/scene.hpp"

namespace cellmap::sim {

namespace {

/// Times are written with 6 decimals: keep them on the microsecond grid, so the files say
/// exactly what was simulated.
double toMicroseconds(double t) { return std::round(t * 1e6) / 1e6; }

unsigned derivedSeed(unsigned seed, unsigned a, unsigned b) {
  std::seed_seq seq{seed, a, b};
  unsigned out = 0;
  seq.generate(&out, &out + 1);
  return out;
}

/// Runs job(i) for i in [0, n) on `threads` threads; the calling thread takes part and reports
/// progress. The first exception of any job is rethrown.
void parallelFor(std::size_t n, unsigned threads, const std::function<void(std::size_t)>& job,
                 const std::function<void(std::size_t done)>& on_done) {
  std::atomic<std::size_t> next{0}, done{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&](bool report) {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        job(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = n;
      }
      const std::size_t d = ++done;
      if (report && on_done) on_done(d);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, false);
  work(true);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace

SimulatedDataset runSimulation(const SceneConfig& scene,
                               const std::function<void(double fraction)>& progress,
                               unsigned threads) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  const LineLaserSensor sensor(scene.sensor);
  const RobotConfig& robot = scene.robot;
  SimulatedDataset data;

  // The cell: every mesh placed in the world, one BVH.
  Scene world;
  for (const auto& m : scene.meshes) {
    TriangleMesh mesh = loadMesh(m.file, m.scale);
    if (scene.part && scene.part->mesh == m.name) {
      data.part_mesh = mesh;
      data.T_world_part = m.T_world_mesh;
      data.T_world_part_nominal = scene.part->T_world_part_nominal.value_or(m.T_world_mesh);
    }
    world.addMesh(m.name, mesh, m.T_world_mesh);
  }
  world.commit();

  // The timeline: passes one after another on the sensor clock, the robot on its own.
  const double time_offset = toMicroseconds(robot.time_offset);
  const double profile_period = 1.0 / scene.sensor.profile_rate_hz;
  std::vector<RobotPass> sweeps;
  std::size_t total_profiles = 0;
  for (std::size_t i = 0; i < scene.passes.size(); ++i) {
    sweeps.emplace_back(scene.passes[i], robot.T_flange_sensor,
                        "passes[" + std::to_string(i) + "]");
    total_profiles +=
        static_cast<std::size_t>(std::floor(sweeps.back().duration() / profile_period + 1e-9)) + 1;
  }

  std::size_t profiles_before = 0;
  double t_first = robot.sensor_clock_start;
  if (progress) progress(0.0);
  for (std::size_t i = 0; i < sweeps.size(); ++i) {
    const RobotPass& sweep = sweeps[i];
    SimulatedPass pass;
    pass.name = sweep.sweep().name;
    pass.flange_error =
        randomRigidError(robot.pose_error_translation, robot.pose_error_rotation,
                         derivedSeed(scene.seed, 0x5eed0001u, static_cast<unsigned>(i)));
    const auto n =
        static_cast<std::size_t>(std::floor(sweep.duration() / profile_period + 1e-9)) + 1;
    t_first = toMicroseconds(t_first);
    const double robot_start = t_first + time_offset;  // robot time at which the sweep starts
    for (std::size_t k = 0; k < n; ++k)
      pass.stamps.push_back(toMicroseconds(t_first + static_cast<double>(k) * profile_period));

    // The robot's log: its own rate and clock grid, starting before the first profile and
    // ending after the last, as the robot reports it (without its error).
    const double log_begin = robot_start - robot.pose_log_margin;
    const double log_end = pass.stamps.back() + time_offset + robot.pose_log_margin;
    const auto n0 = static_cast<long long>(std::floor(log_begin * robot.pose_rate_hz));
    const auto n1 = static_cast<long long>(std::ceil(log_end * robot.pose_rate_hz));
    for (long long j = n0; j <= n1; ++j) {
      const double t = static_cast<double>(j) / robot.pose_rate_hz;
      pass.robot_log.push_back({t, sweep.T_world_flange(t - robot_start)});
    }

    // Where the sensor really was at each profile: the reported flange moved by the pass's error.
    for (std::size_t k = 0; k < n; ++k) {
      const double tau = pass.stamps[k] + time_offset - robot_start;
      const Pose T_world_flange = sweep.T_world_flange(tau) * pass.flange_error;
      pass.true_sensor_poses.push_back({pass.stamps[k], T_world_flange * robot.T_flange_sensor});
    }

    pass.profiles.resize(n);
    parallelFor(
        n, threads,
        [&](std::size_t k) {
          std::mt19937 rng(
              derivedSeed(scene.seed, static_cast<unsigned>(i), static_cast<unsigned>(k)));
          pass.profiles[k] = sensor.scan(world, pass.true_sensor_poses[k].T, rng);
        },
        [&](std::size_t done) {
          if (progress && (done % 64 == 0 || done == n))
            progress(static_cast<double>(profiles_before + done) /
                     static_cast<double>(total_profiles));
        });
    profiles_before += n;
    if (progress)
      progress(static_cast<double>(profiles_before) / static_cast<double>(total_profiles));
    t_first = pass.stamps.back() + robot.pass_gap;
    data.passes.push_back(std::move(pass));
  }
  return data;
}

SimulationSummary summarize(const SimulatedDataset& data) {
  SimulationSummary s;
  s.passes = data.passes.size();
  for (const auto& p : data.passes)
    for (const auto& pr : p.profiles) {
      ++s.profiles;
      s.points += pr.valid;
      s.dropouts += pr.dropouts;
      s.outliers += pr.outliers;
    }
  return s;
}

SimulationSummary simulate(const std::filesystem::path& scene_yaml,
                           const std::filesystem::path& out_dir,
                           const std::function<void(double fraction)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  const SceneConfig scene = loadSceneConfig(scene_yaml);
  const SimulatedDataset data = runSimulation(scene, progress);
  writeDataset(scene, data, out_dir);
  SimulationSummary summary = summarize(data);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace cellmap::sim
