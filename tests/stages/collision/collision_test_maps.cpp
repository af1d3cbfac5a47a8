#include "tests/stages/collision/collision_test_maps.hpp"

#include "pipeline/process_path_io.hpp"
#include "stages/filtering/crop_box.hpp"
#include "stages/filtering/outlier_removal.hpp"
#include "stages/filtering/voxel_grid.hpp"
#include "stages/mapping/octomap_insert.hpp"
#include "stages/profiles/dataset.hpp"
#include "stages/profiles/load.hpp"

namespace cellmap::collision::test {

std::unique_ptr<octomap::OcTree> boxOnPalletMap(const std::filesystem::path& source_dir,
                                                const Eigen::Vector3d& min,
                                                const Eigen::Vector3d& max, bool remove_outliers) {
  const Dataset dataset = readDataset(source_dir / "datasets" / "box_on_pallet");
  CropBoxOptions crop;
  crop.min = min;
  crop.max = max;
  const SensorCloud cropped = cropBox(loadDataset(dataset).cloud, crop).cloud;
  VoxelGridOptions grid;
  grid.leaf_size_m = 0.001;
  OctomapOptions map;
  map.resolution_m = 0.0032;
  SensorCloud cloud = voxelGrid(cropped, grid).cloud;
  if (remove_outliers) {
    RadiusOutlierOptions outliers;
    outliers.radius_m = 0.005;
    outliers.min_neighbours = 3;
    cloud = radiusOutlierRemoval(cloud, outliers).cloud;
  }
  return buildOctree(cloud, map).tree;
}

ProcessPath boxOnPalletCase1(const std::filesystem::path& source_dir) {
  return readProcessPath(source_dir / "datasets" / "box_on_pallet" / "paths" /
                         "case1_edge_world.yaml");
}

}  // namespace cellmap::collision::test
