// cellmap's PCD reader: it reads exactly what PCL reads on every PCD that PCL and cellmap write
// (and the shipped and shared recordings), and refuses inconsistent files with a message that
// names the file, the line and the keyword.
#include "pipeline/io/pcd.hpp"

#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "pipeline/core/error.hpp"
#include "stages/export/cloud_writer.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;
using io::PcdCloud;
using io::PcdEncoding;
using io::PcdType;
using test::TempDir;
using test::writeFile;

std::size_t pclSize(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::BOOL:
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32:
      return 4;
    default:
      return 8;
  }
}

/// PCL's type of a field as cellmap names it.
PcdType pclType(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::BOOL:
      return PcdType::Bool;
    case pcl::PCLPointField::INT8:
      return PcdType::Int8;
    case pcl::PCLPointField::UINT8:
      return PcdType::UInt8;
    case pcl::PCLPointField::INT16:
      return PcdType::Int16;
    case pcl::PCLPointField::UINT16:
      return PcdType::UInt16;
    case pcl::PCLPointField::INT32:
      return PcdType::Int32;
    case pcl::PCLPointField::UINT32:
      return PcdType::UInt32;
    case pcl::PCLPointField::INT64:
      return PcdType::Int64;
    case pcl::PCLPointField::UINT64:
      return PcdType::UInt64;
    case pcl::PCLPointField::FLOAT32:
      return PcdType::Float32;
    default:
      return PcdType::Float64;
  }
}

/// A value of a PCL field as a double.
double pclValue(std::uint8_t datatype, const std::uint8_t* p) {
  const auto as = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  switch (datatype) {
    case pcl::PCLPointField::FLOAT32:
      return as(float{});
    case pcl::PCLPointField::FLOAT64:
      return as(double{});
    case pcl::PCLPointField::INT8:
      return as(std::int8_t{});
    case pcl::PCLPointField::BOOL:
    case pcl::PCLPointField::UINT8:
      return as(std::uint8_t{});
    case pcl::PCLPointField::INT16:
      return as(std::int16_t{});
    case pcl::PCLPointField::UINT16:
      return as(std::uint16_t{});
    case pcl::PCLPointField::INT32:
      return as(std::int32_t{});
    case pcl::PCLPointField::UINT32:
      return as(std::uint32_t{});
    case pcl::PCLPointField::INT64:
      return as(std::int64_t{});
    default:
      return as(std::uint64_t{});
  }
}

/// Reads the file with PCL and with cellmap and expects the same cloud: size, fields, and every
/// value of every point bit for bit (NaN included).
void expectSameAsPcl(const fs::path& file) {
  SCOPED_TRACE(file.string());
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PCLPointCloud2 theirs;
  ASSERT_EQ(pcl::io::loadPCDFile(file.string(), theirs), 0);
  const PcdCloud ours = io::readPcd(file);
  const io::PcdHeader& h = ours.header();
  EXPECT_EQ(h.width, theirs.width);
  EXPECT_EQ(h.height, theirs.height);
  ASSERT_EQ(ours.size(), static_cast<std::uint64_t>(theirs.width) * theirs.height);
  std::size_t compared_fields = 0;
  for (const auto& f : theirs.fields) {
    if (f.name == "_") continue;
    ++compared_fields;
    const io::PcdField* mine = h.field(f.name);
    ASSERT_NE(mine, nullptr) << f.name;
    EXPECT_EQ(mine->type, pclType(f.datatype)) << f.name;
    ASSERT_EQ(mine->count, f.count) << f.name;
    const std::size_t size = pclSize(f.datatype);
    for (std::uint32_t e = 0; e < f.count; ++e) {
      const auto column = ours.column(f.name, e);
      ASSERT_TRUE(column.has_value());
      for (std::size_t i = 0; i < ours.size(); ++i) {
        const std::uint8_t* p = theirs.data.data() + i * theirs.point_step + f.offset + e * size;
        const double expected = pclValue(f.datatype, p);
        if (f.datatype == pcl::PCLPointField::FLOAT32) {
          const float got = column->float32(i);
          ASSERT_EQ(std::memcmp(&got, p, 4), 0) << f.name << "[" << e << "] of point " << i;
        }
        const double got = (*column)[i];
        if (std::isnan(expected))
          ASSERT_TRUE(std::isnan(got)) << f.name << "[" << e << "] of point " << i;
        else
          ASSERT_EQ(got, expected) << f.name << "[" << e << "] of point " << i;
      }
    }
  }
  EXPECT_GT(compared_fields, 0u);
}

/// A cloud with values of every kind a sensor gives: ordinary, NaN (no return), negative,
/// tiny and large.
template <typename Point, typename Fill>
pcl::PointCloud<Point> makeCloud(std::uint32_t width, std::uint32_t height, Fill fill) {
  pcl::PointCloud<Point> cloud(width, height);
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (std::uint32_t r = 0; r < height; ++r)
    for (std::uint32_t c = 0; c < width; ++c) fill(cloud[r * width + c], r * width + c, u(rng));
  cloud.is_dense = false;
  return cloud;
}

template <typename Point>
void expectAllEncodingsSameAsPcl(const pcl::PointCloud<Point>& cloud, const TempDir& dir,
                                 const std::string& name) {
  const auto ascii = dir / (name + "_ascii.pcd");
  const auto binary = dir / (name + "_binary.pcd");
  const auto compressed = dir / (name + "_compressed.pcd");
  ASSERT_EQ(pcl::io::savePCDFileASCII(ascii.string(), cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinary(binary.string(), cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(compressed.string(), cloud), 0);
  expectSameAsPcl(ascii);
  expectSameAsPcl(binary);
  expectSameAsPcl(compressed);
  EXPECT_EQ(io::readPcdHeader(ascii).encoding, PcdEncoding::Ascii);
  EXPECT_EQ(io::readPcdHeader(binary).encoding, PcdEncoding::Binary);
  EXPECT_EQ(io::readPcdHeader(compressed).encoding, PcdEncoding::BinaryCompressed);
}

TEST(ReadPcd, SameAsPclOnEveryEncodingPclWrites) {
  TempDir dir;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  expectAllEncodingsSameAsPcl(
      makeCloud<pcl::PointXYZ>(13, 7,
                               [&](pcl::PointXYZ& p, std::size_t i, float v) {
                                 p = {v, 0.5f * v, 1e-30f * v};
                                 if (i % 5 == 0) p.x = p.y = p.z = nan;
                               }),
      dir, "xyz");
  expectAllEncodingsSameAsPcl(
      makeCloud<pcl::PointXYZI>(64, 3,
                                [&](pcl::PointXYZI& p, std::size_t i, float v) {
                                  p.x = v;
                                  p.y = -v;
                                  p.z = 3e7f * v;
                                  p.intensity = static_cast<float>(i);
                                  if (i % 7 == 0) p.x = p.y = p.z = nan;
                                }),
      dir, "xyzi");
  expectAllEncodingsSameAsPcl(
      makeCloud<pcl::PointWithViewpoint>(5, 5,
                                         [&](pcl::PointWithViewpoint& p, std::size_t, float v) {
                                           p.x = v;
                                           p.y = v * v;
                                           p.z = 1.0f;
                                           p.vp_x = 0.1f;
                                           p.vp_y = -v;
                                           p.vp_z = 2.0f;
                                         }),
      dir, "viewpoint");
  expectAllEncodingsSameAsPcl(
      makeCloud<pcl::PointXYZRGB>(9, 2,
                                  [&](pcl::PointXYZRGB& p, std::size_t i, float v) {
                                    p.x = p.y = p.z = v;
                                    p.r = static_cast<std::uint8_t>(i * 17);
                                    p.g = 255;
                                    p.b = static_cast<std::uint8_t>(i);
                                  }),
      dir, "rgb");
  expectAllEncodingsSameAsPcl(
      makeCloud<pcl::PointNormal>(4, 4,
                                  [&](pcl::PointNormal& p, std::size_t, float v) {
                                    p.x = p.y = p.z = v;
                                    p.normal_x = 1.0f;
                                    p.normal_y = p.normal_z = 0.0f;
                                    p.curvature = v * 0.01f;
                                  }),
      dir, "normal");
  expectAllEncodingsSameAsPcl(
      makeCloud<pcl::FPFHSignature33>(6, 1,
                                      [&](pcl::FPFHSignature33& p, std::size_t i, float v) {
                                        for (int k = 0; k < 33; ++k) p.histogram[k] = v * k + i;
                                      }),
      dir, "fpfh");  // one field of COUNT 33
}

TEST(ReadPcd, SameAsPclOnEveryFieldType) {
  // A PCLPointCloud2 with a field of every type PCL knows, two of them with COUNT > 1.
  pcl::PCLPointCloud2 blob;
  blob.width = 11;
  blob.height = 3;
  const std::vector<std::pair<std::string, std::uint8_t>> kinds = {
      {"x", pcl::PCLPointField::FLOAT32}, {"y", pcl::PCLPointField::FLOAT32},
      {"z", pcl::PCLPointField::FLOAT32}, {"f64", pcl::PCLPointField::FLOAT64},
      {"i8", pcl::PCLPointField::INT8},   {"u8", pcl::PCLPointField::UINT8},
      {"i16", pcl::PCLPointField::INT16}, {"u16", pcl::PCLPointField::UINT16},
      {"i32", pcl::PCLPointField::INT32}, {"u32", pcl::PCLPointField::UINT32},
      {"i64", pcl::PCLPointField::INT64}, {"u64", pcl::PCLPointField::UINT64}};
  std::uint32_t offset = 0;
  for (const auto& [name, type] : kinds) {
    pcl::PCLPointField f;
    f.name = name;
    f.datatype = type;
    f.count = name == "u16" ? 3 : name == "f64" ? 2 : 1;
    f.offset = offset;
    offset += f.count * static_cast<std::uint32_t>(pclSize(type));
    blob.fields.push_back(f);
  }
  blob.point_step = offset;
  blob.row_step = offset * blob.width;
  blob.data.resize(static_cast<std::size_t>(blob.row_step) * blob.height);
  std::mt19937 rng(test::kSeed);
  for (std::size_t i = 0; i < blob.width * blob.height; ++i)
    for (const auto& f : blob.fields)
      for (std::uint32_t e = 0; e < f.count; ++e) {
        std::uint8_t* p =
            blob.data.data() + i * blob.point_step + f.offset + e * pclSize(f.datatype);
        if (f.datatype == pcl::PCLPointField::FLOAT32) {
          const float v = std::uniform_real_distribution<float>(-1e3f, 1e3f)(rng);
          std::memcpy(p, &v, 4);
        } else if (f.datatype == pcl::PCLPointField::FLOAT64) {
          const double v = std::uniform_real_distribution<double>(-1e12, 1e12)(rng);
          std::memcpy(p, &v, 8);
        } else {
          // Integers small enough that a double holds them exactly, negative ones included.
          const auto v = static_cast<std::int64_t>(rng() % 200) - 100 + 128;
          const std::size_t size = pclSize(f.datatype);
          std::memcpy(p, &v, size);
        }
      }
  TempDir dir;
  pcl::PCDWriter writer;
  const Eigen::Vector4f origin(0.5f, -1.0f, 2.0f, 0.0f);
  const Eigen::Quaternionf orientation(0.5f, 0.5f, 0.5f, 0.5f);
  ASSERT_EQ(writer.writeASCII((dir / "ascii.pcd").string(), blob, origin, orientation, 10), 0);
  ASSERT_EQ(writer.writeBinary((dir / "binary.pcd").string(), blob, origin, orientation), 0);
  ASSERT_EQ(
      writer.writeBinaryCompressed((dir / "compressed.pcd").string(), blob, origin, orientation),
      0);
  for (const char* name : {"ascii.pcd", "binary.pcd", "compressed.pcd"}) {
    expectSameAsPcl(dir / name);
    const auto h = io::readPcdHeader(dir / name);
    EXPECT_EQ(h.viewpoint, (std::array<double, 7>{0.5, -1.0, 2.0, 0.5, 0.5, 0.5, 0.5})) << name;
  }
}

TEST(ReadPcd, SameAsPclOnTheCloudThatExportCloudWrites) {
  // export.cloud's cloud.pcd: x y z intensity vp_x vp_y vp_z (float) pass profile (uint32).
  SensorCloud cloud;
  cloud.passes = {"pass_0"};
  cloud.profiles.resize(2);
  cloud.profiles[1].index = 1;
  cloud.profiles[1].T_world_sensor.translation() = Eigen::Vector3d(0.5, -0.25, 1.0);
  for (int i = 0; i < 9; ++i) {
    cloud.push(Eigen::Vector3f(0.1f * i, -0.2f, 0.3f + 0.01f * i),
               static_cast<std::uint32_t>(i % 2));
    cloud.intensity.push_back(static_cast<float>(100 - i));
  }
  TempDir dir;
  writeCloud(cloud, dir / "cloud.pcd");
  expectSameAsPcl(dir / "cloud.pcd");
  const PcdCloud ours = io::readPcd(dir / "cloud.pcd");
  EXPECT_EQ((*ours.scalar("vp_x"))[3], 0.5);
  EXPECT_EQ((*ours.scalar("profile"))[3], 1.0);
  EXPECT_EQ(ours.scalar("profile")->type(), PcdType::UInt32);
  writeCloud(SensorCloud{}, dir / "empty.pcd");  // an empty cloud: DATA binary, no points
  expectSameAsPcl(dir / "empty.pcd");
}

TEST(ReadPcd, SameAsPclOnTheShippedDatasets) {
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(test::sourceDir() / "datasets"))
    if (e.path().extension() == ".pcd") {
      expectSameAsPcl(e.path());
      ++files;
    }
  EXPECT_GE(files, 4u);
}

TEST(ReadPcd, SameAsPclOnTheSharedRecordings) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "");
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(data))
    if (e.path().extension() == ".pcd") {
      expectSameAsPcl(e.path());
      ++files;
    }
  EXPECT_GE(files, 1u);
}

TEST(ReadPcd, EmptyCloudAndOldHeaders) {
  TempDir dir;
  // An empty binary cloud, as export.cloud writes it (PCL cannot compress nothing).
  const auto empty = writeFile(dir / "empty.pcd",
                               "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                               "WIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA binary\n");
  EXPECT_EQ(io::readPcd(empty).size(), 0u);
  // PCD v0.5: COLUMNS, no COUNT, no WIDTH/HEIGHT (one row of POINTS), comments, CRLF.
  const auto old = writeFile(dir / "old.pcd",
                             "# old\r\nCOLUMNS x y z\r\nSIZE 4 4 4\r\nTYPE f f f\r\nPOINTS 2\r\n"
                             "DATA ascii\r\n1 2 3\r\n\r\n+4 -5e-1 nan\r\n");
  const PcdCloud c = io::readPcd(old);
  EXPECT_EQ(c.header().width, 2u);
  EXPECT_EQ(c.header().height, 1u);
  EXPECT_EQ((*c.scalar("y"))[1], -0.5);
  EXPECT_TRUE(std::isnan((*c.scalar("z"))[1]));
  EXPECT_EQ((*c.scalar("x"))[1], 4.0);
}

/// A valid header of fields x y z (float) for `points` points in one row, with `data`.
std::string header(const std::string& encoding, std::uint64_t points,
                   const std::string& extra = "") {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
         std::to_string(points) + "\nHEIGHT 1\n" + extra + "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(points) + "\nDATA " + encoding + "\n";
}

std::string floats(std::initializer_list<float> values) {
  std::string out;
  for (const float v : values) out.append(reinterpret_cast<const char*>(&v), sizeof v);
  return out;
}

std::string sizes(std::uint32_t compressed, std::uint32_t uncompressed) {
  std::string s(8, '\0');
  for (int i = 0; i < 4; ++i) {
    s[i] = static_cast<char>((compressed >> (8 * i)) & 0xff);
    s[4 + i] = static_cast<char>((uncompressed >> (8 * i)) & 0xff);
  }
  return s;
}

/// Expects readPcd() (and, where the header already says so, readPcdHeader()) to refuse the
/// bytes with an InputError whose message holds every part.
void expectRefused(const std::string& bytes, const std::vector<std::string>& parts,
                   bool header_refuses = true) {
  TempDir dir;
  const auto file = writeFile(dir / "bad.pcd", bytes);
  const auto check = [&](auto&& read, const char* what) {
    try {
      read();
      ADD_FAILURE() << what << " accepted it";
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(file.string()), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      for (const auto& part : parts)
        EXPECT_NE(message.find(part), std::string::npos) << what << ": " << message;
    }
  };
  check([&] { (void)io::readPcd(file); }, "readPcd");
  if (header_refuses) check([&] { (void)io::readPcdHeader(file); }, "readPcdHeader");
}

TEST(ReadPcd, RefusesBrokenHeaders) {
  expectRefused("", {"empty file"});
  expectRefused("\xff\xfe garbage\n", {"bad.pcd:1", "not a PCD header line"});
  expectRefused(header("ascii", 1).substr(0, 59), {"without a DATA line"});
  expectRefused(std::string(70000, 'F'), {"longer than"});
  expectRefused("FIELDS x\nFIELDS y\n", {"FIELDS", "twice", "line 1"});
  expectRefused("VERSION 0.7\nSIZE 4\nTYPE F\nPOINTS 1\nDATA ascii\n1\n", {"no FIELDS"});
  expectRefused("FIELDS\nSIZE\nTYPE\nPOINTS 0\nDATA ascii\n", {"FIELDS", "names no field"});
  expectRefused("FIELDS x y\nSIZE 4\nTYPE F F\nPOINTS 0\nDATA ascii\n",
                {"bad.pcd:2", "SIZE", "1 values for the 2 fields"});
  expectRefused("FIELDS x x\nSIZE 4 4\nTYPE F F\nPOINTS 0\nDATA ascii\n", {"'x' appears twice"});
  expectRefused("FIELDS x\nSIZE 3\nTYPE F\nPOINTS 0\nDATA ascii\n", {"TYPE", "SIZE 3"});
  expectRefused("FIELDS x\nSIZE 2\nTYPE F\nPOINTS 0\nDATA ascii\n", {"TYPE 'F' with SIZE 2"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE Q\nPOINTS 0\nDATA ascii\n", {"TYPE 'Q'"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE FF\nPOINTS 0\nDATA ascii\n", {"TYPE 'FF'"});
  expectRefused("FIELDS x\nSIZE -4\nTYPE F\nPOINTS 0\nDATA ascii\n", {"SIZE", "'-4'"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE F\nCOUNT 0\nPOINTS 0\nDATA ascii\n", {"COUNT '0'"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE F\nCOUNT 1.5\nPOINTS 0\nDATA ascii\n", {"COUNT '1.5'"});
  expectRefused(
      "FIELDS x y\nSIZE 8 8\nTYPE F F\nCOUNT 4294967295 4294967295\nPOINTS 0\nDATA ascii\n",
      {"COUNT", "more than 4 GiB"});
  expectRefused(header("ascii", 1, "").replace(header("ascii", 1).find("WIDTH 1"), 7, "WIDTH -1"),
                {"WIDTH", "'-1'"});
  expectRefused(header("ascii", 1).replace(header("ascii", 1).find("WIDTH 1"), 7, "WIDTH 1 2"),
                {"WIDTH", "one value"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE F\nHEIGHT 2\nPOINTS 2\nDATA ascii\n1\n2\n",
                {"HEIGHT but no WIDTH"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE F\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n1\n2\n3\n",
                {"POINTS", "3 is not WIDTH x HEIGHT = 2 x 2 = 4"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE F\nWIDTH 2\nHEIGHT 2\nDATA ascii\n", {"no POINTS"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE F\nPOINTS 99999999999999999999\nDATA ascii\n",
                {"POINTS", "expected a whole number"});
  expectRefused(
      "FIELDS x\nSIZE 4\nTYPE F\nWIDTH 4294967295\nHEIGHT 4294967295\nPOINTS "
      "18446744065119617025\nDATA binary\n",
      {"truncated binary data", "more than 2^64"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE F\nVIEWPOINT 0 0 0 1 0 0\nPOINTS 0\nDATA ascii\n",
                {"VIEWPOINT", "7 numbers"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE F\nVIEWPOINT 0 0 nan 1 0 0 0\nPOINTS 0\nDATA ascii\n",
                {"VIEWPOINT", "value 3"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE F\nPOINTS 0\nDATA\n", {"DATA", "one value"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE F\nPOINTS 0\nDATA binary_lz4\n", {"'binary_lz4'"});
  expectRefused("FIELDS x\nSIZE 4\nTYPE F\nPOINTS 0\nFROB 1\nDATA ascii\n",
                {"bad.pcd:5", "'FROB' is not a PCD header line"});
}

TEST(ReadPcd, RefusesBinaryDataOfTheWrongSize) {
  const std::string points(3 * 12, '\0');
  expectRefused(header("binary", 3) + points.substr(0, 35), {"truncated", "need 36", "holds 35"});
  // PCL pads some files with zeros after the data; anything else there is refused.
  expectRefused(header("binary", 3) + points + std::string(5, '\0') + "x",
                {"6 bytes after the data", "not all zero"}, false);
  expectRefused(header("binary", 400000000), {"truncated binary data", "need 4800000000"});
  // PCL's padding field: x y z and 4 bytes of "_" make a 16-byte record.
  const std::string padded =
      "FIELDS x y z _\nSIZE 4 4 4 1\nTYPE F F F U\nCOUNT 1 1 1 4\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"
      "DATA binary\n";
  expectRefused(padded + std::string(24, '\0'), {"need 32"});
}

TEST(ReadPcd, ZerosAfterTheDataAreWhatPclPadsFilesWith) {
  TempDir dir;
  const std::string h = header("binary", 1);
  const auto padded =
      writeFile(dir / "padded.pcd", h + floats({1, 2, 3}) + std::string(3000, '\0'));
  EXPECT_EQ((*io::readPcd(padded).scalar("z"))[0], 3.0);
  EXPECT_EQ(io::readPcdHeader(padded).file_size, h.size() + 3012);
}

TEST(ReadPcd, RefusesCompressedBlocksWhoseSizesDisagree) {
  const std::string h = header("binary_compressed", 3);  // 36 bytes uncompressed
  expectRefused(h, {"truncated", "8 bytes", "holds 0"});
  expectRefused(h + sizes(10, 36).substr(0, 5), {"truncated", "holds 5"});
  expectRefused(h + sizes(4, 0) + "abcd", {"decompresses to 0 bytes", "are 36 bytes"});
  expectRefused(h + sizes(4, 12) + "abcd", {"decompresses to 12 bytes", "are 36 bytes"});
  expectRefused(h + sizes(4, 4000000000u) + "abcd", {"decompresses to 4000000000 bytes"});
  expectRefused(h + sizes(0, 36), {"size is 0", "36 bytes"});
  expectRefused(h + sizes(100, 36) + "abcd", {"truncated", "size is 100", "holds 4"});
  const std::string literals = std::string(1, '\x1f') + std::string(32, '\0') + '\x03' +
                               std::string(4, '\0');  // 36 zero bytes as two literal runs
  expectRefused(h + sizes(38, 36) + literals + "xy", {"2 bytes after the data", "not all zero"},
                false);
  // Too few bytes to ever decompress to the declared size (no allocation of it is made).
  expectRefused(header("binary_compressed", 100000000) + sizes(4, 1200000000u) + "abcd",
                {"cannot decompress to 1200000000 bytes"});
  expectRefused(header("binary_compressed", 500000000) + sizes(4, 0) + "abcd",
                {"more than binary_compressed can hold"});
  // Lying data: sizes that fit, bytes that do not decompress to them (the header cannot tell).
  std::string lie(1, '\x1f');  // a literal run of 32 bytes, of which only 3 follow
  lie += "abc";
  expectRefused(h + sizes(4, 36) + lie, {"corrupt compressed data"}, false);
  std::string short_block(1, '\x02');  // a literal of 3 bytes: decompresses to 3, not 36
  short_block += "abc";
  expectRefused(h + sizes(4, 36) + short_block, {"corrupt compressed data"}, false);
  std::string back(1, '\xe0');  // a back reference before the start of the output
  back += std::string("\xff\x00\x00", 3);
  expectRefused(h + sizes(4, 36) + back, {"corrupt compressed data"}, false);
}

TEST(ReadPcd, RefusesAsciiThatIsNotItsHeadersValues) {
  const std::string h = header("ascii", 2);
  expectRefused(h + "a b c\n1 2 3\n", {"bad.pcd:12", "'a', field x", "not a number of type F 4"},
                false);
  expectRefused(h + "1 2 3\n1   2\n", {"bad.pcd:13", "point 1 has 2 values, expected 3"}, false);
  expectRefused(h + "1 2 3\n", {"truncated"});
  expectRefused(h + "1 2 3\n\n\n\n\n\n", {"ends after 1 of the 2 points"}, false);
  expectRefused(h + "1 2 3\n4 5 6\n7 8 9\n", {"bad.pcd:14", "more points than the 2"}, false);
  expectRefused(h + "1 2 3\n4 5 1e39\n", {"'1e39'"}, false);
  expectRefused(h + "1 2 3\n4 5 0x10\n", {"'0x10'"}, false);
  expectRefused(h + "1 2 3\n4 5 ++6\n", {"'++6'"}, false);
  expectRefused(h + "1 2 3\n4 5 6,\n", {"'6,'"}, false);
  expectRefused("FIELDS i\nSIZE 1\nTYPE U\nPOINTS 1\nDATA ascii\n256\n", {"'256'", "U 1"}, false);
  expectRefused("FIELDS i\nSIZE 2\nTYPE U\nPOINTS 1\nDATA ascii\n-1\n", {"'-1'", "U 2"}, false);
  expectRefused("FIELDS i\nSIZE 4\nTYPE I\nPOINTS 1\nDATA ascii\n1.5\n", {"'1.5'", "I 4"}, false);
  expectRefused("FIELDS i\nSIZE 4\nTYPE I\nPOINTS 1\nDATA ascii\nnan\n", {"'nan'", "I 4"}, false);
  // A huge declared count is refused before anything is allocated for it.
  expectRefused(header("ascii", 4000000000u) + "1 2 3\n", {"truncated", "4000000000 points"});
}

TEST(ReadPcd, AsciiValuesAreParsedExactlyAndNonFiniteOnesKept) {
  TempDir dir;
  const auto file = writeFile(dir / "a.pcd", header("ascii", 4) +
                                                 "1.5 -2 3e-2\n"
                                                 "nan NaN -nan\n"
                                                 "inf -inf 1e-40\n"
                                                 "0.1 1e-50 +7\n");
  const PcdCloud c = io::readPcd(file);
  const auto x = *c.scalar("x");
  const auto y = *c.scalar("y");
  const auto z = *c.scalar("z");
  EXPECT_EQ(x.float32(0), 1.5f);
  EXPECT_EQ(z.float32(0), 3e-2f);
  EXPECT_TRUE(std::isnan(x[1]) && std::isnan(y[1]) && std::isnan(z[1]));
  EXPECT_EQ(x[2], std::numeric_limits<double>::infinity());
  EXPECT_EQ(y[2], -std::numeric_limits<double>::infinity());
  EXPECT_EQ(z.float32(2), 1e-40f);  // subnormal
  EXPECT_EQ(x.float32(3), 0.1f);
  EXPECT_EQ(y.float32(3), 0.0f);  // underflow
  EXPECT_EQ(z[3], 7.0);
}

TEST(ReadPcd, ScalarFieldsRefuseCountAboveOne) {
  TempDir dir;
  const auto file = writeFile(dir / "count2.pcd",
                              "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 2 1 1\nWIDTH 1\n"
                              "HEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3 4\n");
  const PcdCloud c = io::readPcd(file);
  EXPECT_EQ((*c.column("x", 1))[0], 2.0);
  EXPECT_EQ((*c.scalar("z"))[0], 4.0);
  try {
    (void)c.scalar("x");
    ADD_FAILURE() << "COUNT 2 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("count2.pcd:4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'x' has COUNT 2"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(c.scalar("intensity").has_value());
}

TEST(ReadPcd, RefusesWhatIsNotAFile) {
  TempDir dir;
  EXPECT_THROW((void)io::readPcd(dir / "missing.pcd"), InputError);
  EXPECT_THROW((void)io::readPcd(dir.path()), InputError);
  EXPECT_THROW((void)io::readPcdHeader(dir.path()), InputError);
}

}  // namespace
}  // namespace cellmap
