// The localize.icp stage's work on the real Stanford bunny scans (../shared/data/stanford_bunny,
// true poses from bun.conf) from the start 20 mm and 10 deg off, called exactly as
// tools/bench/localize's "ours stage" row calls it: the error the README states is this run's.
// (The benchmark's times and speed-ups are its own, recorded in tools/bench/localize/RESULTS.md.)
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "stages/localization/stage/localization_stages.hpp"
#include "tests/stages/localization/localization_test_meshes.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/stanford_bunny.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(LocalizeBunny, TheStageEndsWithinTheErrorTheReadmeStates) {
  CELLMAP_REQUIRE_SHARED_DATA(bunny, "stanford_bunny");
  const TriangleModel mesh = loadModel(bunny / "reconstruction" / "bun_zipper.ply");
  const test::Doc readme("README.md");
  const std::string claim =
      "Stanford bunny scans \\(from ([0-9]+) mm and ([0-9]+) deg off\\): within ([0-9.]+) mm and "
      "([0-9.]+) deg";
  double worst_mm = 0.0, worst_deg = 0.0;
  for (const std::string name : {"bun000", "bun045", "bun090", "bun315"}) {
    const Pose T_world_part = test::bunnyTruth(bunny / "data" / "bun.conf", name + ".ply");
    const Pose start = test::perturbed(T_world_part);
    if (name == "bun000") {
      readme.expect(claim, translationDistance(start, T_world_part) * 1e3, 1);
      readme.expect(claim, rotationAngle(start, T_world_part) / kDeg, 2);
    }
    LocalizeIcpConfig config;  // as bench_localize's "ours stage"
    config.visible_only = false;
    config.remove_plane = false;
    LocalizationScan scan;
    scan.points = stanford::readAsciiPlyVertices(bunny / "data" / (name + ".ply"));
    const Localization r = localizePart(scan, mesh, start, config).result;
    test::report(name, r, T_world_part);
    EXPECT_TRUE(r.converged) << name;
    worst_mm = std::max(worst_mm, translationDistance(r.T_world_part, T_world_part) * 1e3);
    worst_deg = std::max(worst_deg, rotationAngle(r.T_world_part, T_world_part) / kDeg);
    // The one error of ours above PCL's in the benchmark (PCL's own stays its result).
    if (name == "bun090")
      readme.expect("but bun090's rotation: ([0-9.]+) against",
                    rotationAngle(r.T_world_part, T_world_part) / kDeg);
  }
  std::cout << "worst of the four: " << worst_mm << " mm, " << worst_deg << " deg\n";
  readme.expect(claim, worst_mm, 3);
  readme.expect(claim, worst_deg, 4);
}

}  // namespace
}  // namespace cellmap
