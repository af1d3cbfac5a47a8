// Malformed inputs and unsafe outputs: one message naming the file and line (or key), and
// nothing written.
#include <gtest/gtest.h>

#include <set>

#include "tests/stages/import/import_test_support.hpp"

namespace cellmap::import {
namespace {

namespace fs = std::filesystem;
using test::errorOf;
using test::has;
using test::requestFor;
using test::TempDir;
using test::writeFile;

/// Nothing but the inputs: no output folder and no temporary one beside it.
void expectNothingWritten(const TempDir& dir) {
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_TRUE(e.is_regular_file()) << "left behind: " << e.path();
}

ImportRequest xzRequest(const TempDir& dir, const std::string& csv) {
  ImportRequest r = requestFor(Format::XzCsv, {writeFile(dir / "scan.csv", csv)}, dir / "out");
  r.motion.row_pitch_mm = 1.0;
  r.frame.standoff_mm = 100.0;  // the tests' z of a few mm are then ranges of ~100 mm
  return r;
}

TEST(ImportErrors, XzCsvNamesFileLineAndColumn) {
  TempDir dir;
  const std::string bad_number = errorOf(
      [&] { (void)importRecording(xzRequest(dir, "profile,point,x,z\n0,0,1,2\n0,1,1,two\n")); });
  EXPECT_TRUE(has(bad_number, "scan.csv:3")) << bad_number;
  EXPECT_TRUE(has(bad_number, "column 4 (z)")) << bad_number;
  EXPECT_TRUE(has(bad_number, "'two'")) << bad_number;
  const std::string no_z =
      errorOf([&] { (void)importRecording(xzRequest(dir, "profile,point,x,height\n0,0,1,2\n")); });
  EXPECT_TRUE(has(no_z, "scan.csv:1")) << no_z;
  EXPECT_TRUE(has(no_z, "no column 'z'")) << no_z;
  const std::string apart = errorOf([&] {
    (void)importRecording(xzRequest(dir, "profile,point,x,z\n0,0,1,2\n1,0,1,2\n0,1,1,2\n"));
  });
  EXPECT_TRUE(has(apart, "scan.csv:4")) << apart;
  EXPECT_TRUE(has(apart, "stay together")) << apart;
  expectNothingWritten(dir);
}

TEST(ImportErrors, SickJsonNamesTheKey) {
  TempDir dir;
  ImportRequest r;
  r.format = Format::SickJson;
  r.output = dir / "out";
  r.inputs = {writeFile(dir / "map.json",
                        R"([{"class":"Image","data":{"PixelSize":{"x":1,"y":1,"z":1},)"
                        R"("Origin":{"x":0,"y":0,"z":0},"Data":{"ImageType":"uint16",)"
                        R"("Height":1,"Pixels":{}}}}])")};
  const std::string missing = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(missing, "[0].data.Data")) << missing;
  EXPECT_TRUE(has(missing, "missing key 'Width'")) << missing;
  EXPECT_TRUE(has(missing, "map.json")) << missing;
  writeFile(dir / "map.json", "[{\"class\": \"Image\",\n \"data\": }]");
  const std::string syntax = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(syntax, "map.json:2")) << syntax;
  expectNothingWritten(dir);
}

TEST(ImportErrors, GocatorFrameCountMustMatch) {
  TempDir dir;
  ImportRequest r;
  r.format = Format::GocatorCsv;
  r.output = dir / "out";
  r.motion.row_pitch_mm = 1.0;
  r.inputs = {writeFile(dir / "g.csv",
                        "Profile\nFrame Count,Column Count,X Offset,Y Offset,Z Offset\n2,2,0,0,0\n"
                        "Frame,Source,Time,Encoder,Z Encoder,Inputs,Exposure,Y,Axis,0,1\n"
                        "0,0,0,0,0,0,0,0,Z,1,2\nEnd\n")};
  const std::string e = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(e, "g.csv:3")) << e;
  EXPECT_TRUE(has(e, "Frame Count is 2 but 1 frames")) << e;
  writeFile(dir / "g.csv", "Profile\nFrame Count,Column Count\n1,2\n");
  const std::string no_end = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(no_end, "has no 'End'")) << no_end;
  expectNothingWritten(dir);
}

TEST(ImportErrors, RobotProfilesNeedOnePosePerProfile) {
  TempDir dir;
  writeFile(dir / "scans" / "p1.yml", "%YAML:1.0\n---\nscan_line: [ 1., 0., 2. ]\n");
  writeFile(dir / "scans" / "p2.yml", "%YAML:1.0\n---\nscan_line: [ 1., 0. ]\n");
  writeFile(dir / "scans" / "RobPoses.rob", R"({"RobPoses": [[0, 0, 0, 0, 0, 0]]})");
  writeFile(dir / "scans" / "calibration.sec",
            R"({"Solution": {"HTM": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}})");
  ImportRequest r = requestFor(Format::RobotProfiles, {dir / "scans"}, dir / "out");
  const std::string count = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(count, "RobPoses.rob")) << count;
  EXPECT_TRUE(has(count, "1 poses but 2 profile files")) << count;
  writeFile(dir / "scans" / "RobPoses.rob", R"({"RobPoses": [[0,0,0,0,0,0], [0,0,0,0,0,0]]})");
  const std::string triplets = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(triplets, "p2.yml")) << triplets;
  EXPECT_TRUE(has(triplets, "scan_line: expected x, y, z triplets, got 2 values")) << triplets;
  writeFile(dir / "scans" / "p2.yml", "%YAML:1.0\n---\nscan_line: [ 1., 0.,\n  3., [0.\n");
  const std::string syntax = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(syntax, "p2.yml:4")) << syntax;
  EXPECT_TRUE(has(syntax, "scan_line: element 3 is not a number")) << syntax;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(ImportErrors, AProfileOutsideThePoseLogNamesTheLog) {
  TempDir dir;
  ImportRequest r = xzRequest(dir, "profile,point,x,z,time\n0,0,1,2,0.5\n1,0,1,2,1.5\n");
  r.motion.row_pitch_mm.reset();
  r.motion.pose_log = writeFile(dir / "robot.tum", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  r.motion.pose_frame = PoseFrame::Sensor;
  const std::string e = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(e, "robot.tum")) << e;
  EXPECT_TRUE(has(e, "profile 1")) << e;
  EXPECT_TRUE(has(e, "never extrapolated")) << e;
  // Flange poses without a hand-eye calibration are refused by name.
  r.motion.pose_frame = PoseFrame::Flange;
  const std::string he = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(he, "--hand-eye")) << he;
  expectNothingWritten(dir);
}

TEST(ImportErrors, NoPositionsAtAllIsAnErrorNamingTheOptions) {
  TempDir dir;
  ImportRequest r = xzRequest(dir, "profile,point,x,z\n0,0,1,2\n");
  r.motion.row_pitch_mm.reset();
  const std::string e = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(e, "--mm-per-tick")) << e;
  EXPECT_TRUE(has(e, "--row-pitch")) << e;
}

TEST(ImportOutput, ANonEmptyFolderIsReplacedOnlyWithForce) {
  TempDir dir;
  ImportRequest r = xzRequest(dir, "profile,point,x,z\n0,0,1,2\n1,0,1,3\n");
  writeFile(dir / "out" / "precious.txt", "keep me");
  const std::string e = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(e, "not empty")) << e;
  EXPECT_TRUE(has(e, "--force")) << e;
  EXPECT_EQ(cellmap::test::readFile(dir / "out" / "precious.txt"), "keep me");

  r.folder.force = true;
  const ImportSummary s = importRecording(r);
  EXPECT_EQ(s.profiles, 2u);
  EXPECT_FALSE(fs::exists(dir / "out" / "precious.txt"));
  EXPECT_TRUE(fs::exists(dir / "out" / "dataset.yaml"));
  // Only the input, the output and its lock remain: no temporary or old folder beside them.
  std::set<std::string> entries;
  for (const auto& entry : fs::directory_iterator(dir.path()))
    entries.insert(entry.path().filename().string());
  EXPECT_EQ(entries, (std::set<std::string>{"scan.csv", "out", ".out.lock"}));

  // An empty folder is fine without force.
  fs::create_directories(dir / "empty");
  r.output = dir / "empty";
  r.folder.force = false;
  EXPECT_NO_THROW((void)importRecording(r));
}

TEST(ImportOutput, AFailedImportKeepsThePreviousDataset) {
  TempDir dir;
  ImportRequest r = xzRequest(dir, "profile,point,x,z\n0,0,1,2\n");
  (void)importRecording(r);
  const std::string before = cellmap::test::readFile(dir / "out" / "dataset.yaml");
  writeFile(dir / "scan.csv", "profile,point,x,z\n0,0,1,oops\n");
  r.folder.force = true;
  EXPECT_FALSE(errorOf([&] { (void)importRecording(r); }).empty());
  EXPECT_EQ(cellmap::test::readFile(dir / "out" / "dataset.yaml"), before);
}

TEST(ImportOutput, AnInputInsideTheOutputIsRefusedEvenWithForce) {
  TempDir dir;
  ImportRequest r = requestFor(
      Format::XzCsv, {writeFile(dir / "out" / "scan.csv", "profile,point,x,z\n0,0,1,2\n")},
      dir / "out");
  r.folder.force = true;
  r.motion.row_pitch_mm = 1.0;
  const std::string e = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(e, "inside the output folder")) << e;
  EXPECT_TRUE(fs::exists(dir / "out" / "scan.csv"));
}

}  // namespace
}  // namespace cellmap::import
