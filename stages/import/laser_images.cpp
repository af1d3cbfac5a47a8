// Raw laser-line camera frames: one profile per frame, triangulated on the laser plane; and the
// calibration of such a camera (intrinsics, laser plane, hand-eye) from checkerboard frames.
#include <opencv2/imgcodecs.hpp>

#include <cctype>
#include <cmath>
#include <limits>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/core/file_status.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/import/image_file.hpp"
#include "stages/import/poses_io.hpp"
#include "stages/import/readers.hpp"

#include <yaml-cpp/yaml.h>

namespace cellmap::import {

namespace fs = std::filesystem;

namespace {

/// A frame as 8-bit grey; every frame must have the first one's size.
cv::Mat readFrame(const fs::path& file, cv::Size& size, const fs::path& first) {
  const Location at{file.string(), {}, {}};
  cv::Mat grey;
  (void)readImageFile(file, cv::IMREAD_GRAYSCALE, kMaxFramePixels, "the frame limit", grey);
  if (grey.type() != CV_8UC1) grey.convertTo(grey, CV_8U);
  if (size.empty()) {
    size = grey.size();
  } else if (grey.size() != size) {
    throw InputError("the frame is " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                         " pixels but the first frame " + first.filename().string() + " is " +
                         std::to_string(size.width) + "x" + std::to_string(size.height),
                     at);
  }
  return grey;
}

std::vector<Eigen::Vector2d> stripeOf(const cv::Mat& grey, const fs::path& file,
                                      const StripeOptions& stripe) {
  auto points = detectStripe(grey, stripe);
  if (points.empty())
    throw InputError("no laser stripe found: no image " +
                         std::string(stripe.along_rows ? "row" : "column") + " has " +
                         std::to_string(stripe.min_width) + " or more pixels at or above " +
                         "the threshold " + std::to_string(static_cast<int>(stripe.threshold)) +
                         " (--threshold)",
                     Location{file.string(), {}, {}});
  return points;
}

/// The last run of digits in a file's stem ("frame0003" -> "0003"), or "".
std::string frameNumber(const fs::path& file) {
  const std::string stem = file.stem().string();
  std::size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  std::size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  return stem.substr(begin, end - begin);
}

/// Where a frame's own pose file lies: poseNNNN.txt in `poses` (a folder) or beside the frame.
fs::path framePoseFile(const fs::path& frame, const std::optional<fs::path>& poses) {
  return (poses ? *poses : frame.parent_path()) / ("pose" + frameNumber(frame) + ".txt");
}

void writeYaml(const fs::path& file, const std::string& text, std::vector<fs::path>& written) {
  writeTextAtomically(file, text);
  written.push_back(file);
}

}  // namespace

std::vector<Pose> readFramePoses(const std::vector<fs::path>& frames,
                                 const std::optional<fs::path>& poses,
                                 std::vector<fs::path>& files_read) {
  if (poses && isRegularFile(*poses)) {
    std::vector<Pose> list = readPoseList(*poses);
    if (list.size() != frames.size())
      throw InputError("holds " + std::to_string(list.size()) + " poses but " +
                           std::to_string(frames.size()) +
                           " frames were given (one pose per frame, in the frames' name order)",
                       Location{poses->string(), {}, {}});
    files_read.push_back(*poses);
    return list;
  }
  if (poses && !isDirectory(*poses))
    throw InputError("file does not exist", Location{poses->string(), {}, {}});
  std::vector<Pose> out;
  for (const auto& frame : frames) {
    const std::string number = frameNumber(frame);
    const fs::path file = framePoseFile(frame, poses);
    if (number.empty() || !isRegularFile(file))
      throw InputError("no robot pose for this frame: expected " + file.string() +
                           " (or give --poses: a folder of poseNNNN.txt files or one pose list)",
                       Location{frame.string(), {}, {}});
    out.push_back(readTuplePose(file));
    files_read.push_back(file);
  }
  return out;
}

VendorRecording readLaserImages(std::vector<fs::path> frames, const LaserImagesOptions& options) {
  if (!options.camera)
    throw ConfigError("give the camera intrinsics (camera.yaml: `mat`, `coef`)",
                      Location{{}, {}, "--camera"});
  if (!options.laser_plane)
    throw ConfigError(
        "give the laser plane (a laser_plane.yaml or etna's profile3d.yaml), or calibrate it "
        "from checkerboard frames with --calibrate DIR",
        Location{{}, {}, "--laser-plane"});
  sortNaturally(frames);
  const Camera camera = readCameraYaml(*options.camera);
  const Plane plane = readLaserPlane(*options.laser_plane);

  VendorPass pass;
  pass.name = "pass_0";
  // One frame at a time: only the first is held while the pass is sized from it.
  cv::Size size;
  for (std::size_t r = 0; r < frames.size(); ++r) {
    const cv::Mat image = readFrame(frames[r], size, frames.front());
    if (r == 0) {
      const std::size_t width =
          static_cast<std::size_t>(options.stripe.along_rows ? size.height : size.width);
      (void)checkedPointCount(frames.size(), width, options.max_points,
                              Location{frames.front().string(), {}, {}});
      pass.resize(frames.size(), width, true);
    }
    const auto stripe = stripeOf(image, frames[r], options.stripe);
    const auto rays = cameraRays(camera, stripe);
    for (std::size_t k = 0; k < stripe.size(); ++k) {
      const auto hit = intersect({rays[k]}, plane);
      if (hit.empty()) continue;
      const std::size_t column = static_cast<std::size_t>(
          std::lround(options.stripe.along_rows ? stripe[k].y() : stripe[k].x()));
      if (column >= pass.width) continue;
      const std::size_t i = pass.index(r, column);
      const Eigen::Vector3d p_mm = hit.front() * 1e3;
      pass.x[i] = static_cast<float>(p_mm.x());
      pass.y[i] = static_cast<float>(p_mm.y());
      pass.z[i] = static_cast<float>(p_mm.z());
      const int px = std::clamp(static_cast<int>(std::lround(stripe[k].x())), 0, size.width - 1);
      const int py = std::clamp(static_cast<int>(std::lround(stripe[k].y())), 0, size.height - 1);
      pass.intensity[i] = image.at<std::uint8_t>(py, px);
    }
  }
  pass.sources = frames;
  pass.T_world_flange = readFramePoses(frames, options.poses, pass.sources);

  VendorRecording rec;
  rec.vendor = "laser-line camera";
  rec.model = std::to_string(size.width) + "x" + std::to_string(size.height) + " frames";
  rec.z_direction = ZDirection::Range;
  try {
    rec.T_vendor_sensor = laserSensorFrame(plane);
  } catch (const Error& e) {
    throw InputError(e.message(), Location{options.laser_plane->string(), {}, {}});
  }
  rec.extra_sources = {*options.camera, *options.laser_plane};
  rec.passes.push_back(std::move(pass));
  const Eigen::Vector3d n = plane.n;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "laser plane (camera frame) n = (%.6f, %.6f, %.6f), d = %.3f mm from %s", n.x(),
                n.y(), n.z(), plane.d * 1e3, options.laser_plane->filename().string().c_str());
  rec.notes.push_back("Camera frames in name order, one profile each: per image " +
                      std::string(options.stripe.along_rows ? "row" : "column") +
                      " the stripe's thresholded centre of gravity (threshold " +
                      std::to_string(static_cast<int>(options.stripe.threshold)) +
                      (options.stripe.parabola ? ", refined by a parabola through the peak" : "") +
                      "), its ray (intrinsics and distortion from " +
                      options.camera->filename().string() + ") met with the " + buf +
                      "; intensity = the peak's grey value.");
  rec.notes.push_back(
      "The vendor frame is the camera (OpenCV: x right, y down, z along the optical axis); "
      "cellmap's sensor frame has its origin at the camera centre's foot on the laser plane, y "
      "the plane's normal, z the optical axis projected into the plane.");
  return rec;
}

namespace {
LaserCalibrationReport calibrateFrames(std::vector<fs::path> frames,
                                       const LaserImagesOptions& options, const fs::path& folder);
}  // namespace

LaserCalibrationReport calibrateLaserCamera(std::vector<fs::path> frames,
                                            const LaserImagesOptions& options,
                                            const fs::path& folder) {
  // What the frames cannot give (too few boards, no pose, OpenCV refusing them) is bad input.
  const Location at{frames.empty() ? std::string() : frames.front().string(), {}, "--calibrate"};
  try {
    return calibrateFrames(std::move(frames), options, folder);
  } catch (const InputError&) {
    throw;
  } catch (const OutputError&) {
    throw;
  } catch (const ConfigError&) {
    throw;
  } catch (const Error& e) {
    throw InputError(e.message(), at);
  } catch (const cv::Exception& e) {
    throw InputError("OpenCV could not calibrate from these frames: " + e.err, at);
  }
}

namespace {

LaserCalibrationReport calibrateFrames(std::vector<fs::path> frames,
                                       const LaserImagesOptions& options, const fs::path& folder) {
  sortNaturally(frames);
  LaserCalibrationReport report;
  report.frames = frames;
  // Every frame: its board and its stripe.
  cv::Size size;
  std::vector<std::vector<Eigen::Vector2d>> corners, stripes;
  for (const auto& f : frames) {
    const cv::Mat grey = readFrame(f, size, frames.front());
    auto found = findCheckerboard(grey, options.board);
    if (!found)
      throw InputError("no checkerboard of " + std::to_string(options.board.cols) + "x" +
                           std::to_string(options.board.rows) +
                           " inner corners found (--board COLSxROWS)",
                       Location{f.string(), {}, {}});
    corners.push_back(std::move(*found));
    stripes.push_back(stripeOf(grey, f, options.stripe));
  }
  Camera camera;
  if (options.camera) {
    camera = readCameraYaml(*options.camera);
  } else {
    report.camera = calibrateCamera(corners, options.board, size.width, size.height);
    camera = report.camera->camera;
  }
  std::vector<Pose> T_camera_board;
  std::vector<Plane> boards;
  std::vector<std::vector<Eigen::Vector3d>> rays;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const BoardPose pose = boardPose(corners[i], options.board, camera);
    T_camera_board.push_back(pose.T_camera_board);
    report.board_rms_px.push_back(pose.rms_px);
    boards.push_back(boardPlane(pose.T_camera_board));
    rays.push_back(cameraRays(camera, stripes[i]));
  }
  report.laser = fitLaserPlane(rays, boards);

  // The hand-eye when there are robot poses: asked for (--poses), or pose files beside the frames
  // (then every frame needs one).
  bool any_pose = options.poses.has_value();
  for (const auto& f : frames) any_pose = any_pose || isRegularFile(framePoseFile(f, {}));
  if (any_pose) {
    std::vector<fs::path> pose_files;
    report.hand_eye =
        calibrateHandEye(readFramePoses(frames, options.poses, pose_files), T_camera_board);
  }

  const std::string from = "calibrated by cellmap import laser-images --calibrate from " +
                           std::to_string(frames.size()) + " frames (" +
                           frames.front().filename().string() + " ...)";
  if (report.camera)
    writeYaml(folder / "camera.yaml", cameraYaml(*report.camera, from), report.written);
  writeYaml(folder / "laser_plane.yaml", laserPlaneYaml(report.laser.plane, from), report.written);
  if (report.hand_eye) {
    YAML::Emitter out;
    out.SetDoublePrecision(12);
    emitPose(out, report.hand_eye->T_flange_camera);
    writeYaml(folder / "hand_eye.yaml",
              "# " + from + "\n# T_flange_sensor of the camera (--hand-eye), m\nT_flange_sensor: " +
                  std::string(out.c_str()) + "\n",
              report.written);
  }
  return report;
}

}  // namespace

}  // namespace cellmap::import
