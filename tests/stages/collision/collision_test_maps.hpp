#pragma once
/// The box_on_pallet map, built from the shipped recording as config/paper_case1.yaml builds it
/// (load, crop, 1 mm voxel grid, OctoMap at 3.2 mm), for the collision tests and benchmark.
#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <filesystem>
#include <memory>

#include "pipeline/core/process_path.hpp"

namespace cellmap::collision::test {

/// The map of datasets/box_on_pallet (under `source_dir`) from the points inside [min, max]
/// (world, m); the default pipeline crops to [-0.9, -0.7, -0.05]..[0.9, 0.7, 1.0]. With
/// `remove_outliers`, the recording's stray returns (multiple reflections, anywhere in the range)
/// are dropped after the voxel grid by a radius outlier filter (5 mm, 3 neighbours), as
/// filter.outlier_removal would.
[[nodiscard]] std::unique_ptr<octomap::OcTree> boxOnPalletMap(
    const std::filesystem::path& source_dir, const Eigen::Vector3d& min, const Eigen::Vector3d& max,
    bool remove_outliers = false);

/// The paper's test case 1 in the world (paths/case1_edge_world.yaml: the box's true pose).
[[nodiscard]] ProcessPath boxOnPalletCase1(const std::filesystem::path& source_dir);

}  // namespace cellmap::collision::test
