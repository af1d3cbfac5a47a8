// Fuzzes the robot pose files `cellmap import` reads (poses_io.hpp): a timed pose log in each of
// its layouts (TUM, KUKA, ABB, xyzwpr), a per-profile pose list as text and as RobCalibrator's
// JSON (RobPoses.rob), and one etna poseNNNN.txt tuple.
#include <algorithm>

#include "stages/import/poses_io.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = cellmap::fuzz::bytes(data, std::min<std::size_t>(size, 256 * 1024));
  using cellmap::fuzz::refusalsAllowed;
  using cellmap::import::PoseFormat;
  const auto log = cellmap::fuzz::asFile(bytes, "robot.log");
  for (const PoseFormat f :
       {PoseFormat::Tum, PoseFormat::Kuka, PoseFormat::Abb, PoseFormat::Xyzwpr})
    refusalsAllowed([&] { (void)cellmap::import::readPoseLog(log, f); });
  refusalsAllowed([&] { (void)cellmap::import::readPoseList(log); });
  const auto rob = cellmap::fuzz::asFile(bytes, "RobPoses.rob");
  refusalsAllowed([&] { (void)cellmap::import::readPoseList(rob); });
  const auto tuple = cellmap::fuzz::asFile(bytes, "pose0001.txt");
  refusalsAllowed([&] { (void)cellmap::import::readTuplePose(tuple); });
  return 0;
}
