// laser-images: frames the test renders (a checkerboard plate fixed in the world, a laser plane
// fixed to the camera, the camera on a robot flange) are calibrated and imported, and land where
// the truth says; bad inputs name their file and write nothing; the real etna frames import.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "stages/import/laser_line.hpp"
#include "stages/import/poses_io.hpp"
#include "stages/import/readers.hpp"
#include "tests/stages/import/import_test_support.hpp"

namespace cellmap::import {
namespace {

using test::errorOf;
using test::TempDir;
using test::writeFile;

/// The rendered scene's truth.
struct Scene {
  Camera camera;
  Plane laser;                       ///< camera frame
  Pose T_flange_camera;              ///< hand-eye
  Pose T_world_board;                ///< the plate, fixed
  std::vector<Pose> T_world_flange;  ///< per frame
  Board board;
  int width = 640, height = 480;

  Scene() {
    camera.K << 900, 0, 320, 0, 900, 240, 0, 0, 1;
    camera.distortion = {0, 0, 0, 0, 0};
    // A plane through (0.09, 0, 0.3) tilted 30 deg about the camera's y: a near-vertical stripe.
    laser.n = Eigen::Vector3d(std::cos(M_PI / 6), 0.05, -std::sin(M_PI / 6)).normalized();
    laser.d = laser.n.dot(Eigen::Vector3d(0.09, 0.0, 0.3));
    T_flange_camera = Pose::Identity();
    T_flange_camera.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T_flange_camera.translation() = Eigen::Vector3d(0.05, -0.02, 0.1);
    board.square_m = 0.01;
    T_world_board = Pose::Identity();
    T_world_board.translation() = Eigen::Vector3d(1.0, 0.2, 0.0);
    // The flange looks down (camera z = world -z) from 0.4 m, turned by up to 25 deg about every
    // axis.
    const double turns[][3] = {{0, 0, 0},      {15, 0, 0},    {0, 15, 0},   {0, 0, 25},
                               {-12, 10, -15}, {10, -12, 20}, {-15, -8, 8}, {8, 15, -20}};
    for (int i = 0; i < 8; ++i) {
      const Eigen::Matrix3d look =
          Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
      const Eigen::Matrix3d turn =
          (Eigen::AngleAxisd(turns[i][2] * M_PI / 180, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(turns[i][1] * M_PI / 180, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(turns[i][0] * M_PI / 180, Eigen::Vector3d::UnitX()))
              .toRotationMatrix();
      Pose T_world_camera = Pose::Identity();
      T_world_camera.linear() = turn * look;
      // The board's centre 0.3 m in front of the camera, then shifted a little.
      const Eigen::Vector3d centre =
          T_world_board * Eigen::Vector3d(0.06, 0.05, 0.0) + Eigen::Vector3d(0.01 * (i % 3), 0, 0);
      T_world_camera.translation() =
          centre - T_world_camera.linear() * Eigen::Vector3d(0.03, 0, 0.3);
      T_world_flange.push_back(T_world_camera * T_flange_camera.inverse());
    }
  }

  [[nodiscard]] Pose T_camera_board(std::size_t i) const {
    return (T_world_flange[i] * T_flange_camera).inverse() * T_world_board;
  }

  /// Frame i: the plate (grey 100, the board's black squares 20) and the stripe (+150 at its
  /// centre, sigma 1 mm across the laser plane: about 3 px) where the rays meet the plate.
  [[nodiscard]] cv::Mat render(std::size_t i) const {
    const Pose T_camera_board = this->T_camera_board(i);
    const Plane plate = boardPlane(T_camera_board);
    cv::Mat image(height, width, CV_8UC1);
    const Eigen::Matrix3d Kinv = camera.K.inverse();
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        double sum = 0;
        // 2x2 samples per pixel (smooth square edges); pixel centres at integers, as in OpenCV.
        for (int s = 0; s < 4; ++s) {
          const Eigen::Vector3d ray =
              (Kinv * Eigen::Vector3d(u - 0.25 + 0.5 * (s % 2), v - 0.25 + 0.5 * (s / 2), 1))
                  .normalized();
          const Eigen::Vector3d p = ray * (plate.d / plate.n.dot(ray));
          const Eigen::Vector3d q = T_camera_board.inverse() * p;
          const int cx = static_cast<int>(std::floor(q.x() / board.square_m)) + 1;
          const int cy = static_cast<int>(std::floor(q.y() / board.square_m)) + 1;
          const bool on_board = cx >= 0 && cx <= board.cols && cy >= 0 && cy <= board.rows;
          double value = on_board && (cx + cy) % 2 == 0 ? 20 : 100;
          const double off = laser.distance(p) / 1e-3;
          value += 150 * std::exp(-0.5 * off * off);
          sum += value;
        }
        image.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(std::lround(sum / 4));
      }
    return image;
  }
};

/// Writes the scene's frames, etna pose files and camera.yaml into dir; returns the frames.
std::vector<std::filesystem::path> writeScene(const Scene& scene,
                                              const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> frames;
  for (std::size_t i = 0; i < scene.T_world_flange.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame%04zu.png", i + 1);
    frames.push_back(dir / name);
    std::filesystem::create_directories(dir);
    cv::imwrite(frames.back().string(), scene.render(i));
    const Pose& T = scene.T_world_flange[i];
    const Eigen::Quaterniond q(T.linear());
    char pose[256];
    std::snprintf(pose, sizeof pose, "((%.12f, %.12f, %.12f), (%.12f, %.12f, %.12f, %.12f))",
                  T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(),
                  q.z(), q.w());
    std::snprintf(name, sizeof name, "pose%04zu.txt", i + 1);
    writeFile(dir / name, pose);
  }
  writeFile(dir / "camera.yaml", cameraYaml({scene.camera, 0.0}, "the test's camera"));
  return frames;
}

std::string handEyeYaml(const Pose& T) {
  const Eigen::Quaterniond q(T.linear());
  char text[256];
  std::snprintf(text, sizeof text,
                "T_flange_sensor: {position: [%.12f, %.12f, %.12f], orientation: [%.12f, %.12f, "
                "%.12f, %.12f]}\n",
                T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(),
                q.w());
  return text;
}

TEST(LaserImages, CalibrationFindsThePlaneAndTheHandEyeOfRenderedFrames) {
  const Scene scene;
  const TempDir tmp;
  const auto frames = writeScene(scene, tmp / "frames");
  LaserImagesOptions options;
  options.camera = tmp / "frames" / "camera.yaml";
  options.board = scene.board;
  const LaserCalibrationReport report = calibrateLaserCamera(frames, options, tmp / "calib");
  ASSERT_EQ(report.board_rms_px.size(), 8u);
  for (const double rms : report.board_rms_px) EXPECT_LT(rms, 0.2);
  // The plane: within 0.1 deg and 0.1 mm (at the camera centre) of the truth.
  const Plane& fit = report.laser.plane;
  const double sign = fit.n.dot(scene.laser.n) < 0 ? -1.0 : 1.0;
  EXPECT_LT(std::acos(std::min(1.0, sign * fit.n.dot(scene.laser.n))) * 180 / M_PI, 0.1);
  EXPECT_NEAR(sign * fit.d, scene.laser.d, 1e-4);
  // The profiles triangulated with it: within 0.25 mm (median) of their boards (measured
  // 0.03-0.15 mm: the rendered boards' PnP poses are not exact).
  for (const double off : report.laser.median_off_m) EXPECT_LT(off, 0.25e-3);
  // The hand-eye: within 1.5 mm and 0.3 deg (measured 0.77 mm, 0.17 deg), and the boards on one
  // world pose (measured 0.23 mm apart).
  ASSERT_TRUE(report.hand_eye.has_value());
  const Pose error = scene.T_flange_camera.inverse() * report.hand_eye->T_flange_camera;
  std::cout << "rendered frames: hand-eye off by " << error.translation().norm() * 1e3 << " mm, "
            << Eigen::AngleAxisd(error.linear()).angle() * 180 / M_PI << " deg; boards "
            << report.hand_eye->board_spread_m * 1e3 << " mm apart\n";
  EXPECT_LT(error.translation().norm(), 1.5e-3);
  EXPECT_LT(Eigen::AngleAxisd(error.linear()).angle() * 180 / M_PI, 0.3);
  EXPECT_LT(report.hand_eye->board_spread_m, 0.5e-3);
  // What it wrote reads back.
  EXPECT_EQ(report.written.size(), 2u) << "laser_plane.yaml and hand_eye.yaml (camera.yaml given)";
  EXPECT_LT((readLaserPlane(tmp / "calib" / "laser_plane.yaml").n - fit.n).norm(), 1e-9);
  EXPECT_TRUE((readHandEye(tmp / "calib" / "hand_eye.yaml").matrix() -
               report.hand_eye->T_flange_camera.matrix())
                  .isZero(1e-9));
  // Without the camera it calibrates the intrinsics from the boards too, and writes camera.yaml.
  options.camera.reset();
  const LaserCalibrationReport own = calibrateLaserCamera(frames, options, tmp / "own");
  ASSERT_TRUE(own.camera.has_value());
  EXPECT_LT(own.camera->rms_px, 0.2);
  EXPECT_NEAR(own.camera->camera.K(0, 0), 900, 9);  // 1 %
  EXPECT_NEAR(own.camera->camera.K(1, 1), 900, 9);
  EXPECT_EQ(own.written.size(), 3u);
  EXPECT_NEAR(readCameraYaml(tmp / "own" / "camera.yaml").K(0, 0), own.camera->camera.K(0, 0),
              1e-6);
}

TEST(LaserImages, ImportedProfilesLieOnTheTruePlateInTheWorld) {
  const Scene scene;
  const TempDir tmp;
  const auto frames = writeScene(scene, tmp / "frames");
  writeFile(tmp / "laser_plane.yaml", laserPlaneYaml(scene.laser, "truth"));
  writeFile(tmp / "hand_eye.yaml", handEyeYaml(scene.T_flange_camera));
  ImportRequest r = test::requestFor(Format::LaserImages, frames, tmp / "out");
  r.laser.camera = tmp / "frames" / "camera.yaml";
  r.laser.laser_plane = tmp / "laser_plane.yaml";
  r.motion.hand_eye = tmp / "hand_eye.yaml";
  const ImportSummary summary = importRecording(r);
  EXPECT_EQ(summary.passes, 1u);
  EXPECT_EQ(summary.profiles, 8u);
  EXPECT_EQ(summary.points, 8u * 480u);
  const Dataset dataset = readDataset(r.output);
  const LoadResult loaded = loadDataset(dataset);
  // The stripe crosses every row of every frame.
  EXPECT_GT(loaded.cloud.size(), 8u * 470u);
  // In the world every point lies on the plate (z = 0 there) and on its frame's laser plane.
  double worst_plate = 0, worst_laser = 0;
  for (std::size_t k = 0; k < loaded.cloud.size(); ++k) {
    const Eigen::Vector3d p = loaded.cloud.points[k].cast<double>();
    worst_plate = std::max(worst_plate, std::abs((scene.T_world_board.inverse() * p).z()));
    const ProfileInfo& info = loaded.cloud.profiles[loaded.cloud.profile[k]];
    const Pose T_camera_world =
        (scene.T_world_flange[info.index] * scene.T_flange_camera).inverse();
    worst_laser = std::max(worst_laser, std::abs(scene.laser.distance(T_camera_world * p)));
  }
  std::cout << "rendered frames: worst " << worst_plate * 1e3 << " mm off the plate, "
            << worst_laser * 1e3 << " mm off the laser plane\n";
  EXPECT_LT(worst_plate, 0.1e-3);  // measured 0.063 mm; a pixel's footprint is 0.33 mm at 0.3 m
  EXPECT_LT(worst_laser, 1e-6);    // float mm in the PCD
  // The sensor frame is the laser plane's: y = 0 for every point of the PCD (as DESIGN.md says).
  const Pose T_camera_sensor = laserSensorFrame(scene.laser);
  EXPECT_NEAR(std::abs(T_camera_sensor.linear().col(1).dot(scene.laser.n)), 1.0, 1e-12);
  EXPECT_TRUE(std::filesystem::exists(r.output / "raw" / "frame0001.png"));
  EXPECT_TRUE(std::filesystem::exists(r.output / "raw" / "pose0008.txt"));
  EXPECT_TRUE(std::filesystem::exists(r.output / "raw" / "laser_plane.yaml"));
}

TEST(LaserImages, BadFramesNameTheirFileAndWriteNothing) {
  const Scene scene;
  const TempDir tmp;
  auto frames = writeScene(scene, tmp / "frames");
  frames.resize(3);
  writeFile(tmp / "laser_plane.yaml", laserPlaneYaml(scene.laser, "truth"));
  writeFile(tmp / "hand_eye.yaml", handEyeYaml(scene.T_flange_camera));
  const auto request = [&](std::vector<std::filesystem::path> inputs) {
    ImportRequest r = test::requestFor(Format::LaserImages, std::move(inputs), tmp / "out");
    r.laser.camera = tmp / "frames" / "camera.yaml";
    r.laser.laser_plane = tmp / "laser_plane.yaml";
    r.motion.hand_eye = tmp / "hand_eye.yaml";
    return r;
  };
  // A missing frame.
  auto inputs = frames;
  inputs.push_back(tmp / "frames" / "frame0099.png");
  EXPECT_NE(errorOf([&] {
              (void)importRecording(request(inputs));
            }).find("file does not exist (" + (tmp / "frames" / "frame0099.png").string()),
            std::string::npos);
  // A frame of another size.
  cv::imwrite((tmp / "frames" / "frame0004.png").string(), cv::Mat(100, 200, CV_8UC1, 0.0));
  inputs = frames;
  inputs.push_back(tmp / "frames" / "frame0004.png");
  const std::string size = errorOf([&] { (void)importRecording(request(inputs)); });
  EXPECT_NE(size.find("is 200x100 pixels but the first frame frame0001.png is 640x480"),
            std::string::npos)
      << size;
  EXPECT_NE(size.find("frame0004.png"), std::string::npos);
  // A frame without a stripe (all dark).
  cv::imwrite((tmp / "frames" / "frame0004.png").string(), cv::Mat(480, 640, CV_8UC1, 30.0));
  const std::string dark = errorOf([&] { (void)importRecording(request(inputs)); });
  EXPECT_NE(dark.find("no laser stripe found"), std::string::npos) << dark;
  EXPECT_NE(dark.find("frame0004.png"), std::string::npos) << dark;
  // Not an image.
  writeFile(tmp / "frames" / "frame0005.png", "not a png");
  inputs = frames;
  inputs.push_back(tmp / "frames" / "frame0005.png");
  const std::string junk = errorOf([&] { (void)importRecording(request(inputs)); });
  EXPECT_NE(junk.find("not a PNG, TIFF or PGM image"), std::string::npos) << junk;
  // A frame without its pose file.
  std::filesystem::remove(tmp / "frames" / "pose0002.txt");
  const std::string pose = errorOf([&] { (void)importRecording(request(frames)); });
  EXPECT_NE(pose.find("no robot pose for this frame"), std::string::npos) << pose;
  EXPECT_NE(pose.find("frame0002.png"), std::string::npos) << pose;
  // A malformed pose file.
  writeFile(tmp / "frames" / "pose0002.txt", "((1, 2, 3), (0, 0, 1))");
  const std::string tuple = errorOf([&] { (void)importRecording(request(frames)); });
  EXPECT_NE(tuple.find("expected one pose ((x, y, z), (qx, qy, qz, qw))"), std::string::npos)
      << tuple;
  // Without a laser plane.
  ImportRequest no_plane = request(frames);
  no_plane.laser.laser_plane.reset();
  EXPECT_NE(errorOf([&] { (void)importRecording(no_plane); }).find("--laser-plane"),
            std::string::npos);
  // A bad laser plane file.
  writeFile(tmp / "bad_plane.yaml", "laser_plane: {normal: [0, 0, 0], d: 0.1}\n");
  ImportRequest bad_plane = request(frames);
  bad_plane.laser.laser_plane = tmp / "bad_plane.yaml";
  EXPECT_NE(errorOf([&] { (void)importRecording(bad_plane); }).find("the normal must not be zero"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(tmp / "out"));
}

TEST(LaserImages, EtnaProfile3dPoseIsTheLaserPlane) {
  const TempDir tmp;
  // etna's profile3d.yaml: pose R, t of the plane; the plane's normal is R's third column.
  writeFile(tmp / "profile3d.yaml",
            "homo:\n- [1, 0, 0]\n- [0, 1, 0]\n- [0, 0, 1]\npose:\n  R:\n  - [0.6, 0.0, 0.8]\n"
            "  - [0.0, 1.0, 0.0]\n  - [-0.8, 0.0, 0.6]\n  t: [0.0, 0.0, 0.3]\n");
  const Plane plane = readLaserPlane(tmp / "profile3d.yaml");
  EXPECT_LT((plane.n - Eigen::Vector3d(0.8, 0, 0.6)).norm(), 1e-12);
  EXPECT_NEAR(plane.d, 0.18, 1e-12);
}

/// The etna calib1 frames: stripe and board in every frame (tests/stages/import/
/// test_laser_line.cpp checks the stripe's straightness on the board).
TEST(LaserImagesReal, EtnaCalib1CalibratesAndImports) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "etna_lasercam_calib");
  std::vector<std::filesystem::path> frames;
  for (int i = 1; i <= 8; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame%04d.png", i);
    frames.push_back(data / "calib1" / name);
  }
  const TempDir tmp;
  LaserImagesOptions options;  // 7x6 inner corners, 10 mm, threshold 180 (etna's calib.py)
  const LaserCalibrationReport report = calibrateLaserCamera(frames, options, tmp / "calib");
  ASSERT_TRUE(report.camera.has_value());
  std::printf("etna calib1: own intrinsics RMS %.3f px, fx %.1f fy %.1f cx %.1f cy %.1f\n",
              report.camera->rms_px, report.camera->camera.K(0, 0), report.camera->camera.K(1, 1),
              report.camera->camera.K(0, 2), report.camera->camera.K(1, 2));
  // Measured 0.43 px (camera.yaml's intrinsics reproject these corners at 2.5 px RMS).
  EXPECT_LT(report.camera->rms_px, 0.6);
  std::printf("laser plane: %zu points, RMS %.3f mm\n", report.laser.points,
              report.laser.rms_m * 1e3);
  // Measured 0.79 mm: each frame's board plane is extrapolated 50-100 mm from its small pattern
  // to the stripe, and the boards' orientations disagree by about 1 deg (see the hand-eye below).
  EXPECT_LT(report.laser.rms_m, 1e-3);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    std::printf("%s: board %.3f px, profile %.2f mm (median) off its board\n",
                frames[i].filename().string().c_str(), report.board_rms_px[i],
                report.laser.median_off_m[i] * 1e3);
    EXPECT_LT(report.laser.median_off_m[i], 3e-3) << frames[i];  // measured 0.38-2.51 mm
  }
  ASSERT_TRUE(report.hand_eye.has_value());
  std::printf("hand-eye: boards within %.2f mm and %.3f deg in the world\n",
              report.hand_eye->board_spread_m * 1e3, report.hand_eye->board_spread_deg);
  // Measured 1.14 mm and 1.31 deg (camera.yaml's intrinsics: 28-31 mm and 9-11 deg).
  EXPECT_LT(report.hand_eye->board_spread_m, 2e-3);
  EXPECT_LT(report.hand_eye->board_spread_deg, 2.0);

  // The import with that calibration: 8 profiles, the world points on the plate's world plane.
  ImportRequest r = test::requestFor(Format::LaserImages, frames, tmp / "etna");
  r.laser.camera = tmp / "calib" / "camera.yaml";
  r.laser.laser_plane = tmp / "calib" / "laser_plane.yaml";
  r.motion.hand_eye = tmp / "calib" / "hand_eye.yaml";
  const ImportSummary summary = importRecording(r);
  EXPECT_EQ(summary.profiles, 8u);
  const LoadResult loaded = loadDataset(readDataset(r.output));
  ASSERT_GT(loaded.cloud.size(), 7000u);
  std::vector<Eigen::Vector3d> world;
  for (const auto& p : loaded.cloud.points) world.push_back(p.cast<double>());
  const Plane plate = fitPlane(world);
  std::vector<double> off;
  for (const auto& p : world) off.push_back(std::abs(plate.distance(p)));
  std::sort(off.begin(), off.end());
  std::printf("etna world profiles: %zu points, median %.2f mm, 90 %% %.2f mm off one plane\n",
              world.size(), off[off.size() / 2] * 1e3, off[off.size() * 9 / 10] * 1e3);
  EXPECT_LT(off[off.size() / 2], 2e-3);  // measured 1.44 mm (90 %: 2.85 mm)
}

/// Why the shipped etna camera.yaml fails on calib1 (issue 5): it reprojects the frames' own
/// corners several pixels off, and with it the hand-eye cannot put the fixed board at one world
/// pose; the frames' own calibration does both (the test above).
TEST(LaserImagesReal, EtnaShippedCameraDoesNotBelongToCalib1) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "etna_lasercam_calib");
  const Camera shipped = readCameraYaml(data / "config" / "camera.yaml");
  const Board board;  // 7x6 inner corners, 10 mm
  std::vector<Pose> T_camera_board, T_world_flange;
  double sq = 0;
  for (int i = 1; i <= 8; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "calib1/frame%04d.png", i);
    const cv::Mat grey = cv::imread((data / name).string(), cv::IMREAD_GRAYSCALE);
    const auto corners = findCheckerboard(grey, board);
    ASSERT_TRUE(corners.has_value()) << name;
    const BoardPose pose = boardPose(*corners, board, shipped);
    sq += pose.rms_px * pose.rms_px;
    T_camera_board.push_back(pose.T_camera_board);
    std::snprintf(name, sizeof name, "calib1/pose%04d.txt", i);
    T_world_flange.push_back(readTuplePose(data / name));
  }
  const double rms = std::sqrt(sq / 8);
  const HandEyeFit hand_eye = calibrateHandEye(T_world_flange, T_camera_board);
  std::printf(
      "shipped camera.yaml on calib1: corners %.2f px RMS; boards %.1f mm and %.1f deg "
      "apart in the world\n",
      rms, hand_eye.board_spread_m * 1e3, hand_eye.board_spread_deg);
  EXPECT_GT(rms, 1.5);                        // measured 2.45 px (own intrinsics: 0.43 px)
  EXPECT_GT(hand_eye.board_spread_m, 10e-3);  // measured 27.9 mm, 11.6 deg (own: 1.1 mm)
}

}  // namespace
}  // namespace cellmap::import
