// Fuzzes cellmap's PCD reader (pipeline/io/pcd.hpp) through the two paths commands use:
// readPointFile() (render and localize read a scan with it) and the loader (profiles.load: the
// header check before any point is read, then the read of the points into the cloud), with a
// dataset made around the input so that its points get that far.
#include <algorithm>
#include <fstream>
#include <string>

#include "pipeline/io/pcd.hpp"
#include "stages/profiles/load.hpp"
#include "stages/profiles/point_file.hpp"
#include "tools/fuzz/fuzz_support.hpp"

namespace {

namespace fs = std::filesystem;
using cellmap::fuzz::refusalsAllowed;

/// Rows of a PCD that the dataset around it gets stamps for; taller ones are refused by the
/// stamps check, which is fine, just not deep.
constexpr std::uint32_t kMaxRows = 2048;
/// Inputs are cut here: the shipped and shared PCDs are megabytes, and a megabyte of points
/// takes a second under the sanitizers; the bytes past a header and a few thousand points reach
/// no code that the first ones do not.
constexpr std::size_t kMaxBytes = 64 * 1024;

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

/// dataset.yaml, stamps.csv and poses.tum for a PCD of this width and height (1 ms per row,
/// the sensor at rest in the world): only the PCD decides what the loader does.
void writeDatasetAround(const fs::path& dir, std::uint32_t width, std::uint32_t height) {
  static std::uint32_t written_width = 0, written_height = 0;
  static bool written = false;
  if (written && width == written_width && height == written_height) return;
  std::string stamps = "index,time,encoder\n";
  for (std::uint32_t r = 0; r < height; ++r)
    stamps += std::to_string(r) + "," + std::to_string(0.001 * (r + 1)) + ",0\n";
  writeText(dir / "pass_0" / "stamps.csv", stamps);
  writeText(dir / "pass_0" / "poses.tum",
            "0 0 0 0 0 0 0 1\n" + std::to_string(0.001 * (height + 2)) + " 0 0 0 0 0 0 1\n");
  writeText(dir / "dataset.yaml",
            "format: cellmap-dataset/1\nsensor:\n  points_per_profile: " +
                std::to_string(std::max<std::uint32_t>(width, 1)) +
                "\n  units: mm\ncalibration:\n  poses: sensor\npasses:\n  - name: pass_0\n"
                "    profiles: pass_0/profiles.pcd\n    stamps: pass_0/stamps.csv\n"
                "    poses: pass_0/poses.tum\n");
  written = true;
  written_width = width;
  written_height = height;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  size = std::min(size, kMaxBytes);
  const std::string bytes = cellmap::fuzz::bytes(data, size);

  // render, localize: the scan's points.
  const auto scan = cellmap::fuzz::asFile(bytes, "scan.pcd");
  refusalsAllowed([&] { (void)cellmap::readPointFile(scan, 1e-3); });

  // profiles.load: the same bytes as a pass's profiles.pcd.
  static const fs::path dir = [] {
    const fs::path d = cellmap::fuzz::scratch() / "dataset";
    fs::create_directories(d / "pass_0");
    return d;
  }();
  const fs::path pcd = dir / "pass_0" / "profiles.pcd";
  writeText(pcd, bytes);
  std::uint32_t width = 1, height = 1;
  try {
    const cellmap::io::PcdHeader header = cellmap::io::readPcdHeader(pcd);
    width = header.width;
    height = std::min(header.height, kMaxRows);
  } catch (const cellmap::Error&) {
    // The loader refuses it in its header check: keep whatever dataset is there.
  }
  writeDatasetAround(dir, width, height);
  cellmap::LoadOptions options;
  options.implausible_rays = size % 3 == 0   ? cellmap::ImplausibleRays::Refuse
                             : size % 3 == 1 ? cellmap::ImplausibleRays::Drop
                                             : cellmap::ImplausibleRays::Keep;
  refusalsAllowed(
      [&] { (void)cellmap::loadDataset(cellmap::readDataset(dir / "dataset.yaml"), options); });
  return 0;
}
