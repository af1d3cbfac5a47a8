// Fuzzes the calibration files of `cellmap import`: a hand-eye calibration as YAML and as
// RobCalibrator's calibration.sec (readHandEye), camera intrinsics (readCameraYaml) and a laser
// plane (readLaserPlane, also etna's profile3d.yaml).
#include "stages/import/laser_line.hpp"
#include "stages/import/poses_io.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = cellmap::fuzz::bytes(data, size);
  using cellmap::fuzz::refusalsAllowed;
  const auto yaml = cellmap::fuzz::asFile(bytes, "calibration.yaml");
  refusalsAllowed([&] { (void)cellmap::import::readHandEye(yaml); });
  refusalsAllowed([&] { (void)cellmap::import::readCameraYaml(yaml); });
  refusalsAllowed([&] { (void)cellmap::import::readLaserPlane(yaml); });
  const auto sec = cellmap::fuzz::asFile(bytes, "calibration.sec");
  refusalsAllowed([&] { (void)cellmap::import::readHandEye(sec); });
  return 0;
}
