#pragma once
/// Tile folders for tests: a cloud whose map has tiles full of equal leaves (pruned away above
/// the tile depth) and the folder of its tiles as the tiled insertion grows them.
#include <filesystem>
#include <random>
#include <vector>

#include "stages/mapping/octomap_insert.hpp"
#include "stages/mapping/tile_folder.hpp"
#include "stages/mapping/tiled_insert.hpp"

namespace cellmap::test {

/// Profiles from origins around a box of points, with a wall of points (so that some tiles are
/// full of equal leaves and pruned away above the tile depth).
inline SensorCloud wallCloud(unsigned seed, int profiles) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  SensorCloud cloud;
  cloud.passes = {"p"};
  for (int k = 0; k < profiles; ++k) {
    ProfileInfo info;
    info.index = static_cast<std::uint32_t>(k);
    info.T_world_sensor.translation() = Eigen::Vector3d(0.1 * unit(rng), 0.1 * unit(rng), 0.6);
    cloud.profiles.push_back(info);
    for (int i = 0; i < 80; ++i) {
      const float z = (i % 2 == 0) ? 0.0f : 0.2f * unit(rng);
      cloud.push(Eigen::Vector3f(0.25f * unit(rng), 0.25f * unit(rng), z),
                 static_cast<std::uint32_t>(k));
    }
  }
  return cloud;
}

/// The folder of `cloud`'s tiles under `options` (tiled), written by `writers` writers.
inline tiles::FolderTree writeTiles(const SensorCloud& cloud, const OctomapOptions& options,
                                    const std::filesystem::path& dir, unsigned writers = 1) {
  const ProfileGroups groups = checkedGroups(cloud, options.resolution_m);
  const auto model = emptyTree(options);
  OctomapInsertStats stats;
  tiles::TileSet set =
      insertTiledTiles(cloud, groups, options, options.max_range_m, *model, stats, {});
  const bool prune = options.prune || !options.lazy_eval;
  std::vector<tiles::TileSet> parts(writers);
  for (std::size_t i = 0; i < set.tiles.size(); ++i) {
    parts[i % writers].tiles.push_back(set.tiles[i]);
    set.tiles[i].root = nullptr;
  }
  for (unsigned w = 0; w < writers; ++w)
    tiles::writeTileFolder(*model, parts[w], static_cast<unsigned>(stats.tile_depth), prune, dir, w,
                           writers);
  return tiles::TileFolder::open(dir).tree();
}

}  // namespace cellmap::test
