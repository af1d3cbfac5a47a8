// cellmap's own mesh readers (pipeline/io): PLY in every encoding and type, STL binary and ASCII,
// OBJ; every refusal one InputError naming the file (and the line, for text); and the hostile
// files of issue 13 refused before anything is allocated from them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "pipeline/core/error.hpp"
#include "pipeline/io/mesh.hpp"
#include "pipeline/io/obj.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/stl.hpp"
#include "tests/pipeline/io/mesh_test_files.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::io {
namespace {

using test::PlyLayout;

/// The error parse() throws: an InputError whose message holds `expected`, naming the file and,
/// where given, the line.
template <typename Parse>
::testing::AssertionResult refuses(Parse&& parse, const std::string& expected,
                                   std::optional<int> line = std::nullopt) {
  try {
    parse();
  } catch (const InputError& e) {
    if (e.where().file.empty()) return ::testing::AssertionFailure() << "no file: " << e.what();
    if (std::string(e.what()).find(expected) == std::string::npos)
      return ::testing::AssertionFailure() << "'" << expected << "' not in: " << e.what();
    if (line && e.where().line != line)
      return ::testing::AssertionFailure() << "line " << e.where().line.value_or(0)
                                           << " instead of " << *line << ": " << e.what();
    return ::testing::AssertionSuccess() << e.what();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "not an InputError: " << e.what();
  }
  return ::testing::AssertionFailure() << "accepted";
}

/// A hostile file and what its refusal must say.
struct Refusal {
  const char* name;
  std::string bytes;
  const char* expected;
  std::optional<int> line;
};

template <typename Parse>
void expectEachRefused(const std::vector<Refusal>& cases, Parse&& parse) {
  for (const Refusal& c : cases)
    EXPECT_TRUE(refuses([&] { parse(c.bytes); }, c.expected, c.line)) << c.name;
}

/// The cube's expected triangles: quads fanned from their first corner.
std::vector<Eigen::Vector3i> cubeTriangleIndices() {
  std::vector<Eigen::Vector3i> out;
  for (const auto& q : test::cubeQuads()) {
    out.emplace_back(q[0], q[1], q[2]);
    out.emplace_back(q[0], q[2], q[3]);
  }
  return out;
}

TEST(PlyMesh, EveryEncodingAndTypeReadsTheSameCube) {
  int layouts = 0;
  for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"})
    for (const char* coordinate : {"float", "double", "int", "uchar", "short", "float32"})
      for (const char* count : {"uchar", "int", "uint", "uint8"})
        for (const char* index : {"int", "uint", "ushort", "int32"})
          for (const bool colours : {false, true})
            for (const bool quads : {false, true}) {
              PlyLayout l{format, coordinate, count, index, colours, quads, colours};
              const std::string what = std::string(format) + " " + coordinate + " list " + count +
                                       " " + index + (colours ? " colours" : "") +
                                       (quads ? " quads" : "");
              const Mesh m = parsePlyMesh(test::cubePly(l, 2.0), "cube.ply");
              ASSERT_EQ(m.vertices.size(), 8U) << what;
              for (int i = 0; i < 8; ++i)
                EXPECT_EQ(m.vertices[i], 2.0 * test::cubeCorners()[i]) << what;
              EXPECT_EQ(m.triangles, cubeTriangleIndices()) << what;
              ++layouts;
            }
  EXPECT_EQ(layouts, 3 * 6 * 4 * 4 * 2 * 2);
}

TEST(PlyMesh, TheWeldTableLayoutWithColoursBeforeTheListAndCrLfLines) {
  // SolidWorks writes uchar red green blue alpha before each face's list; Cyberware scans end
  // their lines with CR LF.
  PlyLayout l;
  l.colours_before_list = true;
  std::string ascii = test::cubePly(l);
  std::string crlf;
  for (const char c : ascii) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(parsePlyMesh(crlf, "crlf.ply").triangles.size(), 12U);
  l.format = "binary_little_endian";
  EXPECT_EQ(parsePlyMesh(test::cubePly(l), "tee.ply").triangles.size(), 12U);
}

TEST(PlyMesh, OtherElementsAndListsAreSkippedAndShortFacesMakeNoTriangle) {
  const std::string ply =
      "ply\nformat ascii 1.0\nobj_info made by hand\nelement camera 1\nproperty float view_px\n"
      "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "property list uchar float extra\n"
      "element range_grid 2\nproperty list uchar int vertex_indices\n"
      "element face 3\nproperty list uchar uint vertex_index\nproperty int flags\n"
      "end_header\n"
      "7.5\n"
      "0 0 0 2 1.5 2.5\n1 0 0 0\n1 1 0 1 9\n0 1 0 0\n"
      "1 3\n0\n"
      "4 0 1 2 3 0\n2 0 1 5\n1 3 5\n";
  const Mesh m = parsePlyMesh(ply, "mixed.ply");
  EXPECT_EQ(m.vertices.size(), 4U);
  ASSERT_EQ(m.triangles.size(), 2U) << "a line and a point make no triangle";
  EXPECT_EQ(m.triangles[1], Eigen::Vector3i(0, 2, 3));
}

TEST(PlyMesh, HostileHeadersAndBodiesAreRefusedNamingTheFileAndLine) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\n";
  const std::string face = "element face 1\nproperty list uchar int vertex_indices\n";
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n";
  const std::vector<Refusal> cases = {
      {"empty", "", "is empty", std::nullopt},
      {"not ply", "PLY\nformat ascii 1.0\n", "not a PLY file", 1},
      {"no end_header", "ply\nformat ascii 1.0\nelement vertex 0\n", "no end_header", std::nullopt},
      {"no format", "ply\nelement vertex 0\nend_header\n", "no format line", std::nullopt},
      {"version", "ply\nformat ascii 2.0\nend_header\n", "version 1.0", 2},
      {"control byte",
       "ply\nformat ascii 1.0\nelement vert\x01"
       "ex 3\nend_header\n",
       "not text", 3},
      {"unknown format", "ply\nformat binary 1.0\nend_header\n", "format ascii", 2},
      {"unknown line", "ply\nformat ascii 1.0\nvertex 3\nend_header\n", "unknown header line", 3},
      {"property first", "ply\nformat ascii 1.0\nproperty float x\nend_header\n",
       "before any element", 3},
      {"unknown type", "ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\nend_header\n",
       "unknown type 'real'", 4},
      {"list x (PCL aborts)",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uint float x\nproperty float y\n"
       "property float z\nend_header\n1 0 0 0\n",
       "property x of element vertex must be a scalar, not a list", 4},
      {"float count",
       head + "element face 1\nproperty list float int vertex_indices\nend_header\n" + verts,
       "must be an integer type", 8},
      {"float indices",
       head + "element face 1\nproperty list uchar float vertex_indices\nend_header\n" + verts +
           "3 0 1 2\n",
       "must be of an integer type", 8},
      {"scalar indices",
       head + "element face 1\nproperty int vertex_indices\nend_header\n" + verts + "0\n",
       "must be a list", 8},
      {"no index list", head + "element face 1\nproperty int flags\nend_header\n" + verts + "0\n",
       "no list vertex_indices", 7},
      {"no z",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "end_header\n0 0\n",
       "no property z", 3},
      {"twice", head + "property float x\nend_header\n", "declared twice", 7},
      {"index out of range", head + face + "end_header\n" + verts + "3 0 1 3\n",
       "face 0: vertex index 3 is out of range", 13},
      {"negative index", head + face + "end_header\n" + verts + "3 0 -1 2\n", "out of range", 13},
      {"index beyond uint range", head + face + "end_header\n" + verts + "3 0 1 4294967296\n",
       "expected an integer of type int", 13},
      {"uchar 300", head + face + "end_header\n" + verts + "300 0 1 2\n",
       "expected an integer of type uchar", 13},
      {"garbage", head + face + "end_header\n0 0 0\n1 a 0\n0 1 0\n3 0 1 2\n",
       "vertex 1: property y: expected a number, got 'a'", 11},
      {"float beyond float", head + face + "end_header\n0 0 0\n1 1e39 0\n0 1 0\n3 0 1 2\n",
       "beyond float's range", 11},
      {"nan vertex", head + face + "end_header\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n",
       "vertex 1 has a coordinate that is not finite", std::nullopt},
      {"truncated ascii", head + face + "end_header\n" + verts + "3 0 1\n", "truncated",
       std::nullopt},
      {"trailing", head + face + "end_header\n" + verts + "3 0 1 2\n7\n", "after the last element",
       14},
      {"a list longer than the file", head + face + "end_header\n" + verts + "200 0 1 2\n",
       "declares 200 items", 13},
      {"4e9 vertices",
       "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
       "property float y\nproperty float z\nend_header\n" +
           std::string(36, '\0'),
       "declares 4000000000 vertices, more than the 33554432 cellmap reads", 3},
      {"a million vertices in 36 bytes",
       "ply\nformat binary_little_endian 1.0\nelement vertex 1000000\nproperty float x\n"
       "property float y\nproperty float z\nend_header\n" +
           std::string(36, '\0'),
       "the 36 bytes after the header hold at most 3", 3},
      {"2^64 faces", head + "element face 18446744073709551615\n", "expected a count", 7},
  };
  expectEachRefused(cases, [](const std::string& bytes) { (void)parsePlyMesh(bytes, "bad.ply"); });
}

TEST(PlyMesh, BinaryTruncationsAndTrailingBytesAreRefused) {
  PlyLayout l;
  l.format = "binary_little_endian";
  const std::string good = test::cubePly(l);
  ASSERT_EQ(parsePlyMesh(good, "cube.ply").triangles.size(), 12U);
  // Every cut through the faces' lists is caught, as is one byte too many.
  const std::size_t body = good.find("end_header\n") + 11;
  for (std::size_t cut = body; cut < good.size(); ++cut)
    EXPECT_THROW((void)parsePlyMesh(good.substr(0, cut), "cut.ply"), InputError) << cut;
  EXPECT_TRUE(refuses([&] { (void)parsePlyMesh(good + '\0', "long.ply"); },
                      "1 bytes after the last element"));
}

TEST(PlyCloud, VerticesAsTheFileHoldsThemWithTheirOrigins) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty float vp_x\nproperty float vp_y\nproperty float vp_z\n"
      "end_header\n";
  // NaN and infinity are values here; readPointFile says what they mean.
  const PlyCloud c = parsePlyCloud(head + "1 2 3 0 0 9\nnan 0 0 0 0 9\n4 5 inf 0 1 nan\n", "s.ply");
  ASSERT_EQ(c.points.size(), 3U);
  EXPECT_EQ(c.points[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(std::isnan(c.points[1].x()));
  EXPECT_TRUE(std::isinf(c.points[2].z()));
  ASSERT_EQ(c.origins.size(), 3U);
  EXPECT_EQ(c.origins[1], Eigen::Vector3d(0, 0, 9));
  // A mesh's faces are read past; its vertices are the cloud.
  PlyLayout l;
  l.format = "binary_big_endian";
  const PlyCloud cube = parsePlyCloud(test::cubePly(l), "cube.ply");
  EXPECT_EQ(cube.points.size(), 8U);
  EXPECT_TRUE(cube.origins.empty());
  EXPECT_TRUE(refuses([&] { (void)parsePlyCloud("ply\nformat ascii 1.0\nend_header\n", "s.ply"); },
                      "has no element vertex"));
}

TEST(Stl, BinaryAndAsciiReadTheSameTrianglesEachWithItsOwnCorners) {
  const auto triangles = test::cubeTriangles();
  for (const std::string& bytes :
       {test::binaryStl(triangles), test::binaryStl(triangles, "solid written by a CAD tool"),
        test::asciiStl(triangles)}) {
    const Mesh m = parseStl(bytes, "cube.stl");
    ASSERT_EQ(m.triangles.size(), 12U);
    ASSERT_EQ(m.vertices.size(), 36U);
    for (std::size_t t = 0; t < 12; ++t)
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(m.triangles[t][k], static_cast<int>(3 * t) + k);
        EXPECT_EQ(m.vertices[3 * t + k], triangles[t][k]);
      }
  }
}

TEST(Stl, AsciiInAnyCaseWithSeveralSolidsAndPolygonLoops) {
  const std::string two =
      "SOLID a b c\r\nFACET NORMAL 0 0 1\r\nOUTER LOOP\r\nVERTEX 0 0 0\r\nVERTEX 1 0 0\r\n"
      "VERTEX 1 1 0\r\nVERTEX 0 1 0\r\nENDLOOP\r\nENDFACET\r\nENDSOLID a b c\r\n"
      "solid\nfacet normal nan nan nan\nouter loop\nvertex 0 0 1\nvertex 1 0 1\nvertex 0 1 1\n"
      "endloop\nendfacet\nendsolid\n";
  const Mesh m = parseStl(two, "two.stl");
  ASSERT_EQ(m.triangles.size(), 3U);
  EXPECT_EQ(m.vertices[5], Eigen::Vector3d(0, 1, 0)) << "the quad fanned from its first corner";
}

TEST(Stl, HostileFilesAreRefusedNamingTheFileAndLine) {
  const auto cube = test::cubeTriangles();
  const std::string binary = test::binaryStl(cube);
  std::string nan_vertex = binary;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan_vertex.data() + 84 + 50 * 5 + 12 + 4, &nan, 4);
  std::string lying = binary;
  const std::uint32_t huge = 4000000000U;
  std::memcpy(lying.data() + 80, &huge, 4);
  const std::string ascii = test::asciiStl(cube);
  const std::vector<Refusal> cases = {
      {"empty", "", "is empty", std::nullopt},
      {"short", "not an stl", "too short for a binary STL", std::nullopt},
      {"truncated", binary.substr(0, binary.size() - 1),
       "a binary STL of 12 triangles (the count at byte 80) is 84 + 50 x 12 = 684 bytes, but the "
       "file has 683",
       std::nullopt},
      {"count 4e9", lying, "a binary STL of 4000000000 triangles", std::nullopt},
      {"nan vertex", nan_vertex, "triangle 5 has a vertex that is not finite", std::nullopt},
      {"missing endloop", ascii.substr(0, ascii.find("endloop")) + "endfacet\n",
       "expected 'vertex' or 'endloop', got 'endfacet'", 7},
      {"no endsolid", ascii.substr(0, ascii.rfind("endsolid")),
       "expected 'facet' or 'endsolid', got the end of the file", std::nullopt},
      {"bad number", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 zero\n",
       "expected a vertex coordinate, got 'zero'", 4},
      {"infinite vertex", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 inf\n", "not finite",
       4},
      {"two corners",
       "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n",
       "has 2 vertices", 6},
      {"text after", ascii + "garbage\n", "expected 'solid', got 'garbage'", 87},
  };
  expectEachRefused(cases, [](const std::string& bytes) { (void)parseStl(bytes, "bad.stl"); });
}

TEST(Obj, ReferencesOfEveryFormNegativeAndForwardPolygonsFanned) {
  const std::string obj =
      "# a cube's bottom and a triangle\nmtllib cube.mtl\no cube\nv 0 0 0\nv 1 0 0 1.0\n"
      "v 1 1 0 0.5 0.5 0.5\nv 0 1 0\nvt 0 0\nvt 1 0\nvn 0 0 -1\ng bottom\nusemtl steel\ns off\n"
      "f 1/1/1 4/2/1 3//1 2/1\n"
      "f -4 -3 \\\n 5\n"  // a forward reference, on a continued line
      "v 0.5 0.5 1 # the apex\nl 1 2\np 3\n";
  const Mesh m = parseObj(obj, "cube.obj");
  ASSERT_EQ(m.vertices.size(), 5U);
  ASSERT_EQ(m.triangles.size(), 3U);
  EXPECT_EQ(m.triangles[0], Eigen::Vector3i(0, 3, 2));
  EXPECT_EQ(m.triangles[1], Eigen::Vector3i(0, 2, 1));
  EXPECT_EQ(m.triangles[2], Eigen::Vector3i(0, 1, 4));
}

TEST(Obj, HostileFilesAreRefusedWithTheirLine) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const std::vector<Refusal> cases = {
      {"index 0", v + "f 0 1 2\n", "indices from 1", 4},
      {"out of range", v + "f 1 2 4\n", "vertex 4 is referenced, but the file defines 3", 4},
      {"too far back", v + "f -1 -2 -4\n", "points back 4 but only 3", 4},
      {"huge", v + "f 1 2 99999999999999999999\n", "bad vertex reference", 4},
      {"two corners", v + "f 1 2\n", "at least 3 vertices, got 2", 4},
      {"four parts", v + "f 1/1/1/1 2 3\n", "bad vertex reference '1/1/1/1'", 4},
      {"normal out of range", v + "vn 0 0 1\nf 1//2 2//1 3//1\n",
       "normal 2 is referenced, but the file defines 1", 5},
      {"v of two", "v 0 0\n", "v needs 3 to 7 numbers", 1},
      {"v not a number", "v 0 0 x\n", "expected a number, got 'x'", 1},
      {"v infinite", "v 0 0 1e999\n", "expected a number", 1},
      {"v nan", "v 0 0 nan\n", "not finite", 1},
      {"free-form", v + "cstype bspline\n", "free-form geometry (cstype) is not read", 4},
      {"unknown", v + "\n\nvertex 1 2 3\n", "unknown statement 'vertex'", 6},
  };
  expectEachRefused(cases, [](const std::string& bytes) { (void)parseObj(bytes, "bad.obj"); });
}

TEST(ReadMesh, OnlyStlPlyAndObjAreReadAndEveryOtherIsRefusedUnread) {
  const test::TempDir dir;
  test::writeFile(dir / "part.dae", "<COLLADA/>");
  EXPECT_TRUE(refuses([&] { (void)readMesh(dir / "part.dae"); },
                      "cellmap reads meshes as STL (.stl), PLY (.ply) or OBJ (.obj), not '.dae'"));
  EXPECT_TRUE(refuses([&] { (void)readMesh(dir / "absent.stl"); }, "mesh file does not exist"));
  std::filesystem::create_directories(dir / "folder.stl");
  EXPECT_TRUE(refuses([&] { (void)readMesh(dir / "folder.stl"); }, "not a regular file"));
  test::writeFile(dir / "CUBE.STL", test::binaryStl(test::cubeTriangles()));
  EXPECT_EQ(readMesh(dir / "CUBE.STL").triangles.size(), 12U);
}

TEST(ReadMesh, DegenerateEmptyAndFarAwayMeshesAreRefused) {
  const Eigen::Vector3d o(0, 0, 0), x(1, 0, 0);
  EXPECT_TRUE(refuses(
      [&] {
        (void)parseMesh(test::binaryStl({{o, x, 2.0 * x}, {o, o, o}}), "line.stl");
      },
      "the mesh is degenerate: none of its 2 triangles has an area"));
  EXPECT_TRUE(
      refuses([&] { (void)parseMesh(test::binaryStl({}), "none.stl"); }, "holds no triangles"));
  EXPECT_TRUE(
      refuses([&] { (void)parseMesh("v 0 0 0\nv 1 0 0\nv 0 1e13 0\nf 1 2 3\n", "far.obj"); },
              "vertex 2 has a coordinate of magnitude"));
}

/// Mutations of valid files: every one either reads as a mesh whose indices are in range and
/// whose vertices are finite, or is refused with an InputError, never anything else. (The fuzz
/// targets do this at scale; this keeps the property in the normal test run.)
TEST(ReadMesh, MutatedFilesAreReadConsistentlyOrRefused) {
  PlyLayout binary;
  binary.format = "binary_little_endian";
  const std::vector<std::pair<std::string, std::string>> seeds = {
      {"a.ply", test::cubePly({})},
      {"b.ply", test::cubePly(binary)},
      {"c.stl", test::binaryStl(test::cubeTriangles())},
      {"d.stl", test::asciiStl(test::cubeTriangles())},
      {"e.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 -1 2/1\nvt 0 0\n"}};
  std::mt19937 rng(test::kSeed);
  int read = 0, refused = 0;
  for (int i = 0; i < 6000; ++i) {
    auto [name, bytes] = seeds[static_cast<std::size_t>(i) % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !bytes.empty(); ++e) {
      const std::size_t at = rng() % bytes.size();
      switch (rng() % 4) {
        case 0:
          bytes[at] = static_cast<char>(rng());
          break;
        case 1:
          bytes.erase(at, 1 + rng() % 8);
          break;
        case 2:
          bytes.insert(at, 1, "0123456789 -+.e\n/"[rng() % 17]);
          break;
        default:
          bytes.resize(at);
          break;
      }
    }
    try {
      const Mesh m = parseMesh(bytes, name);
      for (const auto& t : m.triangles)
        for (int k = 0; k < 3; ++k) {
          ASSERT_GE(t[k], 0) << name;
          ASSERT_LT(t[k], static_cast<int>(m.vertices.size())) << name;
        }
      for (const auto& p : m.vertices) ASSERT_TRUE(p.allFinite()) << name;
      ++read;
    } catch (const InputError& e) {
      ASSERT_EQ(e.where().file, name) << e.what();
      ++refused;
    }
  }
  EXPECT_GT(read, 100);
  EXPECT_GT(refused, 1000);
}

}  // namespace
}  // namespace cellmap::io
