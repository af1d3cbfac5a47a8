#pragma once
/// The scan simulator: a scene YAML in, a dataset folder out (datasets/README.md).
///
///   scene.yaml ──► meshes in an Embree BVH ──► per pass: robot sweep → true sensor poses
///              ──► line-laser profiles (occlusion, noise, dropouts, outliers) ──► dataset folder
#include <cstddef>
#include <filesystem>
#include <functional>

#include "tools/simulator/dataset_writer.hpp"
#include "tools/simulator/scene_config.hpp"

namespace cellmap::sim {

/// What a simulation produced.
struct SimulationSummary {
  std::size_t passes = 0, profiles = 0, points = 0 /*valid returns*/, dropouts = 0, outliers = 0;
  double seconds = 0;
};

/// Reads a scene YAML (paths in it relative to the YAML's folder), simulates, writes the dataset
/// folder atomically per file. progress(fraction) is called from the calling thread with values
/// rising from 0 to 1. Throws cellmap::Error (InputError, ConfigError) on bad input.
[[nodiscard]] SimulationSummary simulate(const std::filesystem::path& scene_yaml,
                                         const std::filesystem::path& out_dir,
                                         const std::function<void(double fraction)>& progress = {});

/// The simulation without the files: loads the meshes, moves the robot, records every profile.
/// Deterministic for a seed whatever the number of threads (each profile has its own RNG seeded
/// by seed, pass and profile index). threads = 0: one per hardware thread.
[[nodiscard]] SimulatedDataset runSimulation(
    const SceneConfig& scene, const std::function<void(double fraction)>& progress = {},
    unsigned threads = 0);

/// Counts of a simulated dataset (seconds left 0).
[[nodiscard]] SimulationSummary summarize(const SimulatedDataset& data);

}  // namespace cellmap::sim
