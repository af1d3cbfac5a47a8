// The depth plan against the paper's numbers, and the config's errors naming their keys.
#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/core/error.hpp"
#include "stages/multimap/depth_plan.hpp"
#include "stages/multimap/multimap_config.hpp"

namespace cellmap::multimap {
namespace {

constexpr double kPaperRes = 0.0032;

TEST(DepthPlan, VoxelSizesOfThePaper) {
  EXPECT_EQ(depthForVoxelSize(0.040, kPaperRes), 13);
  EXPECT_EQ(depthForVoxelSize(0.300, kPaperRes), 10);
  EXPECT_EQ(depthForVoxelSize(0.150, kPaperRes), 11);
  EXPECT_NEAR(voxelSizeAtDepth(kPaperRes, 13), 0.0256, 1e-12);
  EXPECT_NEAR(voxelSizeAtDepth(kPaperRes, 10), 0.2048, 1e-12);
  EXPECT_NEAR(voxelSizeAtDepth(kPaperRes, 11), 0.1024, 1e-12);
}

TEST(DepthPlan, ExactPowersOfTwoLandOnTheirDepth) {
  EXPECT_EQ(depthForVoxelSize(0.0256, kPaperRes), 13);  // 8 × res despite log2 rounding
  EXPECT_EQ(depthForVoxelSize(8 * 0.1, 0.1), 13);
  EXPECT_EQ(depthForVoxelSize(0.0255, kPaperRes), 14);
  for (int d = 0; d <= 16; ++d) {
    for (const double res : {0.0032, 0.01, 0.05, 0.08, 0.1, 0.3}) {
      EXPECT_EQ(depthForVoxelSize(voxelSizeAtDepth(res, d), res), d) << res << " " << d;
    }
  }
  EXPECT_EQ(depthForVoxelSize(kPaperRes, kPaperRes), 16);
  EXPECT_EQ(depthForVoxelSize(kPaperRes / 3, kPaperRes), 16);  // finer than res: clamped
  EXPECT_EQ(depthForVoxelSize(1e9, kPaperRes), 0);
}

TEST(DepthPlan, Multimap1ThreeAreas) {
  const DepthPlan p = planDepths(kPaperRes, 0.040, 0.300, 3);
  EXPECT_EQ(p.d_min, 13);
  EXPECT_EQ(p.d_out, 10);
  EXPECT_EQ(p.area_depths, (std::vector<int>{13, 12, 11}));
  EXPECT_NEAR(p.voxelSize(p.d_min), 0.0256, 1e-12);
  EXPECT_NEAR(p.voxelSize(p.d_out), 0.2048, 1e-12);
}

TEST(DepthPlan, Multimap2OneArea) {
  const DepthPlan p = planDepths(kPaperRes, 0.040, 0.300, 1);
  EXPECT_EQ(p.d_out, 10);
  EXPECT_EQ(p.area_depths, (std::vector<int>{13}));
}

TEST(DepthPlan, Multimap3TwoAreasCoarsest150mm) {
  const DepthPlan p = planDepths(kPaperRes, 0.040, 0.150, 2);
  EXPECT_EQ(p.d_out, 11);
  EXPECT_EQ(p.area_depths, (std::vector<int>{13, 12}));
  EXPECT_NEAR(p.voxelSize(p.d_out), 0.1024, 1e-12);
}

TEST(DepthPlan, HalvesGoToTheFinerDepthAndNeverCoarserThanOutside) {
  // d_min 13, d_out 10, k = 2: 13, 11.5 -> 12.
  EXPECT_EQ(planDepths(kPaperRes, 0.040, 0.300, 2).area_depths, (std::vector<int>{13, 12}));
  // d_min = d_out: every area at d_out.
  EXPECT_EQ(planDepths(kPaperRes, 0.040, 0.050, 3).area_depths, (std::vector<int>{13, 13, 13}));
  // Many areas over few depths: non-increasing, within [d_out, d_min].
  const DepthPlan p = planDepths(kPaperRes, 0.040, 0.300, 7);
  for (std::size_t i = 0; i < p.area_depths.size(); ++i) {
    EXPECT_LE(p.area_depths[i], 13);
    EXPECT_GE(p.area_depths[i], 10);
    if (i > 0) {
      EXPECT_LE(p.area_depths[i], p.area_depths[i - 1]);
    }
  }
}

TEST(DepthPlan, ExplicitVoxelSizes) {
  const DepthPlan p = planDepths(kPaperRes, 0.040, 0.300, 3, {std::nullopt, 0.0256, 0.2});
  EXPECT_EQ(p.area_depths, (std::vector<int>{13, 13, 11}));
}

// The key named by the ConfigError `config.validate()` throws, or "" for none.
std::string failingKey(const MultimapConfig& config) {
  try {
    config.validate();
  } catch (const ConfigError& e) {
    return e.where().key;
  }
  return "";
}

TEST(MultimapConfig, ErrorsNameTheirKey) {
  MultimapConfig c;
  EXPECT_EQ(failingKey(c), "");
  c.radii_m = {};
  EXPECT_EQ(failingKey(c), "radii");
  c.radii_m = {0.1, 0.1};
  EXPECT_EQ(failingKey(c), "radii");
  c.radii_m = {0.2, 0.1};
  EXPECT_EQ(failingKey(c), "radii");
  c.radii_m = {-0.1, 0.1};
  EXPECT_EQ(failingKey(c), "radii");
  c.radii_m = {0.1, std::nan("")};
  EXPECT_EQ(failingKey(c), "radii");
  c = MultimapConfig{};
  c.min_voxel_m = 0;
  EXPECT_EQ(failingKey(c), "min_voxel");
  c = MultimapConfig{};
  c.max_voxel_m = -1;
  EXPECT_EQ(failingKey(c), "max_voxel");
  c = MultimapConfig{};
  c.max_voxel_m = 0.01;  // < min_voxel
  EXPECT_EQ(failingKey(c), "max_voxel");
  c = MultimapConfig{};
  c.voxel_m = {0.1, 0.05};  // finer outward
  EXPECT_EQ(failingKey(c), "voxels");
  c.voxel_m = {0.1, 0.5};  // above max_voxel
  EXPECT_EQ(failingKey(c), "voxels");
  c.voxel_m = {0.1, 0.1, 0.2, 0.3};  // more than radii
  EXPECT_EQ(failingKey(c), "voxels");
  c.voxel_m = {std::nullopt, 0.1};
  EXPECT_EQ(failingKey(c), "");
}

}  // namespace
}  // namespace cellmap::multimap
