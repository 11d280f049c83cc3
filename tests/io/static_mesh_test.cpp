// SPDX-License-Identifier: MIT
// The OpenMesh formats: round trips of the generated torus, computed normals, and malformed
// files of each format rejected with a message naming the file and the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "io_test_util.h"
#include "mesh_io.h"
#include "meshdata.h"

namespace vertexpipe::io {
namespace {

using namespace std::string_literals;
using test::expectConsistent;
using test::readBytes;
using test::workDir;
using test::writeBytes;
using test::writeText;

LoadedMesh loadOk(const std::string& path) {
  LoadedMesh loaded;
  const Result r = loadMesh(path, LoadOptions{}, &loaded);
  EXPECT_TRUE(r.ok()) << r.error;
  return loaded;
}

// A load that must fail: the message names the file and contains `problem`.
void expectRejected(const std::string& path, const std::string& problem) {
  LoadedMesh loaded;
  const Result r = loadMesh(path, LoadOptions{}, &loaded);
  ASSERT_FALSE(r.ok()) << path << " was accepted";
  EXPECT_EQ(r.error.rfind(path + ": ", 0), 0u) << r.error;
  EXPECT_NE(r.error.find(problem), std::string::npos) << r.error;
}

// Limits short enough for a test to wait out a reader that hangs; the meshes of these tests
// load in milliseconds.
LoadOptions shortLimits() {
  LoadOptions options;
  options.loader_cpu_seconds = 0.5;
  options.loader_wall_seconds = 3.0;
  options.loader_memory_bytes = size_t{1} << 30;
  return options;
}

// A malformed file (`defect` says how) is read by OpenMesh in the child process, unscreened:
// whatever OpenMesh makes of it, the load fails with a message naming the file, or gives a mesh
// whose triangles stay inside it. Returns the error, empty if it loaded.
std::string expectSafe(const std::string& path, const std::string& defect) {
  LoadedMesh loaded;
  const Result r = loadMesh(path, shortLimits(), &loaded);
  if (r.ok()) {
    for (const uint32_t i : loaded.mesh.triangles)
      EXPECT_LT(i, loaded.mesh.vertexCount()) << path << " (" << defect << ")";
    return {};
  }
  EXPECT_EQ(r.error.rfind(path + ": ", 0), 0u) << r.error;
  return r.error;
}

void expectSafeText(const std::string& dir, const std::string& file, const std::string& text,
                    const std::string& defect) {
  const std::string path = dir + "/" + file;
  writeText(path, text);
  expectSafe(path, defect);
}

class StaticRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(StaticRoundTrip, TorusKeepsItsVerticesAndTriangles) {
  const std::string extension = GetParam();
  const std::string path = workDir() + "/torus." + extension;
  const meshdata::MeshData torus = meshdata::makeTorus(1.0f, 0.4f, 24, 12);
  ASSERT_TRUE(writeStaticMesh(torus, path).ok());
  const LoadedMesh loaded = loadOk(path);
  EXPECT_EQ(loaded.loader, "openmesh");
  expectConsistent(loaded.mesh);
  EXPECT_EQ(loaded.mesh.triangles.size(), torus.triangles.size());
  if (extension == "stl") {
    // STL stores each triangle's three corners and a facet normal, no vertex normals: OpenMesh
    // joins corners of bit-identical positions (the seam's duplicates differ in the last bits and
    // stay apart), and the vertex normals are computed from the faces.
    EXPECT_FALSE(loaded.normals_from_file);
    EXPECT_EQ(loaded.computed_normals, loaded.mesh.vertexCount());
    // Nor texture coordinates: OpenMesh's STL reader left them uninitialised, and reported them.
    EXPECT_FALSE(loaded.texcoords_from_file);
    EXPECT_EQ(loaded.missing_texcoords, loaded.mesh.vertexCount());
    for (const auto& t : loaded.mesh.texcoord)
      for (const float c : t) ASSERT_EQ(c, 0.0f);
    ASSERT_LE(loaded.mesh.vertexCount(), torus.vertexCount());
    for (size_t t = 0; t < torus.triangles.size(); ++t)
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(loaded.mesh.position[c][loaded.mesh.triangles[t]],
                    torus.position[c][torus.triangles[t]], 1e-6f)
            << t;
    return;
  }
  ASSERT_EQ(loaded.mesh.vertexCount(), torus.vertexCount());
  // Every format but STL keeps the file's normals (OFF as NOFF) and texture coordinates (OFF
  // as STNOFF).
  EXPECT_TRUE(loaded.normals_from_file);
  EXPECT_TRUE(loaded.texcoords_from_file);
  for (size_t i = 0; i < torus.vertexCount(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(loaded.mesh.position[c][i], torus.position[c][i], 1e-6f) << i;
      ASSERT_NEAR(loaded.mesh.normal[c][i], torus.normal[c][i], 1e-5f) << i;
    }
  }
  if (loaded.texcoords_from_file) {
    for (size_t i = 0; i < torus.vertexCount(); ++i)
      ASSERT_NEAR(loaded.mesh.texcoord[1][i], torus.texcoord[1][i], 1e-6f) << i;
  }
  for (size_t t = 0; t < torus.triangles.size(); ++t)
    ASSERT_EQ(loaded.mesh.triangles[t], torus.triangles[t]) << t;
}

INSTANTIATE_TEST_SUITE_P(Formats, StaticRoundTrip,
                         ::testing::Values("obj", "off", "ply", "stl", "om"));

TEST(StaticMesh, ComputesNormalsWhenTheFileHasNone) {
  const LoadedMesh cube = loadOk(std::string(VERTEXPIPE_IO_DATA_DIR) + "/cube.obj");
  EXPECT_FALSE(cube.normals_from_file);
  EXPECT_EQ(cube.mesh.vertexCount(), 8u);
  EXPECT_EQ(cube.mesh.triangles.size(), 36u);  // 6 quads, triangulated
  expectConsistent(cube.mesh);
  // A cube corner's vertex normal points out along the diagonal.
  for (size_t i = 0; i < 8; ++i)
    for (int c = 0; c < 3; ++c)
      EXPECT_GT(cube.mesh.normal[c][i] * cube.mesh.position[c][i], 0.0f) << i;
}

// OFF is read by vertexpipe (OpenMesh's stream reader ignores the header's prefix): the normals
// of an NOFF file are the file's, texture coordinates and colours sit where the keyword says,
// homogeneous coordinates are divided by w, and comments may come anywhere.
TEST(StaticMesh, OffKeepsWhatItsKeywordDeclares) {
  const std::string dir = workDir();
  // Tilted unit normals, which no face would give.
  writeText(dir + "/tilted.off",
            "NOFF\n3 1 0\n0 0 0 0.6 0 0.8\n1 0 0 0 0.6 0.8\n0 1 0 0.8 0 0.6\n3 0 1 2\n");
  const LoadedMesh tilted = loadOk(dir + "/tilted.off");
  EXPECT_TRUE(tilted.normals_from_file);
  EXPECT_FALSE(tilted.texcoords_from_file);
  ASSERT_EQ(tilted.mesh.vertexCount(), 3u);
  EXPECT_FLOAT_EQ(tilted.mesh.normal[0][0], 0.6f);
  EXPECT_FLOAT_EQ(tilted.mesh.normal[1][1], 0.6f);
  EXPECT_FLOAT_EQ(tilted.mesh.normal[2][2], 0.6f);
  EXPECT_FLOAT_EQ(tilted.mesh.normal[2][0], 0.8f);

  // Counts on the keyword's line, a colour per vertex and per face, a comment before the
  // faces: OpenMesh's reader would take the counts from the first vertex and stop at the
  // comment, and read the face colour as the next face's vertex count.
  writeText(dir + "/everything.off",
            "STCNOFF 3 1 0\n"
            "0 0 0  0 0 1  255 0 0  0.25 0.5\n"
            "1 0 0  0 0 1  0 255 0  0.75 0.5\n"
            "0 1 0  0 0 1  0 0 255  0.25 1\n"
            "# the face\n"
            "3 0 1 2  255 255 255\n");
  const LoadedMesh everything = loadOk(dir + "/everything.off");
  EXPECT_TRUE(everything.normals_from_file);
  EXPECT_TRUE(everything.texcoords_from_file);
  ASSERT_EQ(everything.mesh.triangles.size(), 3u);
  EXPECT_FLOAT_EQ(everything.mesh.texcoord[0][1], 0.75f);
  EXPECT_FLOAT_EQ(everything.mesh.texcoord[1][2], 1.0f);
  EXPECT_FLOAT_EQ(everything.mesh.normal[2][1], 1.0f);

  writeText(dir + "/homogeneous.off", "4OFF\n3 1\n0 0 0 2\n2 0 0 2\n0 4 0 2\n3 0 1 2\n");
  const LoadedMesh homogeneous = loadOk(dir + "/homogeneous.off");
  EXPECT_FALSE(homogeneous.normals_from_file);
  EXPECT_FLOAT_EQ(homogeneous.mesh.position[0][1], 1.0f);
  EXPECT_FLOAT_EQ(homogeneous.mesh.position[1][2], 2.0f);
}

LoadedMesh loadWith(const std::string& path, Normals normals) {
  LoadOptions options;
  options.normals = normals;
  LoadedMesh loaded;
  const Result r = loadMesh(path, options, &loaded);
  EXPECT_TRUE(r.ok()) << r.error;
  return loaded;
}

void expectNormal(const meshdata::MeshData& m, size_t i, float x, float y, float z) {
  ASSERT_LT(i, m.vertexCount());
  EXPECT_EQ(m.normal[0][i], x) << "vertex " << i;
  EXPECT_EQ(m.normal[1][i], y) << "vertex " << i;
  EXPECT_EQ(m.normal[2][i], z) << "vertex " << i;
}

// The loader used to recompute every normal unless all were unit, so a file's zero normals
// never reached the library: now a file's normals are kept as they are, in every format that
// stores them, and recomputed only when asked.
TEST(StaticNormals, TheFileNormalsAreKeptAsTheyAre) {
  const std::string dir = workDir();
  // A zero normal, a normal of length 2 and a unit one, in each format that stores normals.
  writeText(dir + "/zero.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nvn 0 0 2\nvn 0 0 1\nf 1//1 2//2 3//3\n");
  writeText(dir + "/zero.off", "NOFF\n3 1 0\n0 0 0 0 0 0\n1 0 0 0 0 2\n0 1 0 0 0 1\n3 0 1 2\n");
  writeText(dir + "/zero.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
            "0 0 0 0 0 0\n1 0 0 0 0 2\n0 1 0 0 0 1\n3 0 1 2\n");
  meshdata::MeshData triangle;
  for (int c = 0; c < 3; ++c) {
    triangle.position[c] = {0.0f, c == 0 ? 1.0f : 0.0f, c == 1 ? 1.0f : 0.0f};
    triangle.normal[c] = {0.0f, 0.0f, 0.0f};
  }
  triangle.normal[2] = {0.0f, 2.0f, 1.0f};
  triangle.triangles = {0, 1, 2};
  ASSERT_TRUE(writeStaticMesh(triangle, dir + "/zero.om").ok());
  for (const char* file : {"zero.obj", "zero.off", "zero.ply", "zero.om"}) {
    SCOPED_TRACE(file);
    const LoadedMesh kept = loadOk(dir + "/" + file);
    EXPECT_TRUE(kept.normals_from_file);
    EXPECT_EQ(kept.computed_normals, 0u);
    expectNormal(kept.mesh, 0, 0.0f, 0.0f, 0.0f);
    expectNormal(kept.mesh, 1, 0.0f, 0.0f, 2.0f);
    expectNormal(kept.mesh, 2, 0.0f, 0.0f, 1.0f);
    // Asked to, the loader computes them all from the faces.
    const LoadedMesh computed = loadWith(dir + "/" + file, Normals::kRecompute);
    EXPECT_FALSE(computed.normals_from_file);
    EXPECT_EQ(computed.computed_normals, 3u);
    for (size_t i = 0; i < 3; ++i) expectNormal(computed.mesh, i, 0.0f, 0.0f, 1.0f);
  }
  // Without normals in the file, both ways compute them.
  const std::string cube = std::string(VERTEXPIPE_IO_DATA_DIR) + "/cube.obj";
  EXPECT_EQ(loadWith(cube, Normals::kFile).computed_normals, 8u);
  EXPECT_EQ(loadWith(cube, Normals::kRecompute).computed_normals, 8u);
}

// An OBJ gives a vertex a normal (and texture coordinates) only through a face corner that
// names one: the other vertices get theirs computed (and (0, 0)), not what OpenMesh's property
// happened to hold.
TEST(StaticNormals, OnlyTheNormalsTheFileLacksAreComputed) {
  const std::string dir = workDir();
  writeText(dir + "/partial.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0.25 0.5\nvn 0 0.6 0\nvn 0 0 1\n"
            "f 1/1/1 2/1/2 3/1/2\nf 2 4 3\n");
  const LoadedMesh partial = loadOk(dir + "/partial.obj");
  EXPECT_FALSE(partial.normals_from_file);
  EXPECT_EQ(partial.computed_normals, 1u);
  expectNormal(partial.mesh, 0, 0.0f, 0.6f, 0.0f);
  expectNormal(partial.mesh, 1, 0.0f, 0.0f, 1.0f);
  expectNormal(partial.mesh, 3, 0.0f, 0.0f, 1.0f);  // computed: face 2 4 3 faces +z
  EXPECT_FALSE(partial.texcoords_from_file);
  EXPECT_EQ(partial.missing_texcoords, 1u);
  EXPECT_EQ(partial.mesh.texcoord[0][2], 0.25f);
  EXPECT_EQ(partial.mesh.texcoord[0][3], 0.0f);
  EXPECT_EQ(partial.mesh.texcoord[1][3], 0.0f);
  // A vertex the file gives no normal, in no face, has none at all.
  writeText(dir + "/lonely.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nvn 0 0 1\nf 1//1 2//1 3//1\n");
  expectRejected(dir + "/lonely.obj",
                 "vertex 3 has no normal: the file gives it none, and it is in no face, or only in "
                 "degenerate ones");
}

// OpenMesh adds a face that would make the mesh non-manifold on copies of its corners, which
// get the position only: they take the normals and texture coordinates of what they copy.
TEST(StaticNormals, CopiesOfNonManifoldCornersKeepTheFileAttributes) {
  const std::string dir = workDir();
  writeText(dir + "/fin.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0.1 0.2\nvt 0.3 0.4\nvn 0 0 0\nvn 0 0 2\n"
            "f 1/1/1 2/1/1 3/1/1\nf 2/2/2 4/2/2 3/2/2\nf 2/2/2 4/2/2 3/2/2\n");
  const LoadedMesh fin = loadOk(dir + "/fin.obj");
  ASSERT_EQ(fin.mesh.vertexCount(), 7u);  // the third face is on copies of vertices 2, 4, 3
  EXPECT_TRUE(fin.normals_from_file);
  EXPECT_TRUE(fin.texcoords_from_file);
  const meshdata::MeshData& m = fin.mesh;
  for (size_t copy = 4; copy < 7; ++copy) {
    expectNormal(m, copy, 0.0f, 0.0f, 2.0f);
    EXPECT_EQ(m.texcoord[0][copy], 0.3f);
    EXPECT_EQ(m.texcoord[1][copy], 0.4f);
  }
}

TEST(StaticNormals, ANonFiniteFileNormalIsAnError) {
  const std::string dir = workDir();
  meshdata::MeshData triangle;
  for (int c = 0; c < 3; ++c) {
    triangle.position[c] = {0.0f, c == 0 ? 1.0f : 0.0f, c == 1 ? 1.0f : 0.0f};
    triangle.normal[c] = {0.0f, 0.0f, 0.0f};
  }
  triangle.normal[2] = {1.0f, 1.0f, 1.0f};
  triangle.normal[1][1] = std::numeric_limits<float>::quiet_NaN();
  triangle.triangles = {0, 1, 2};
  for (const char* extension : {"ply", "om"}) {  // binary: the checks pass any float
    const std::string path = dir + "/nan." + extension;
    ASSERT_TRUE(writeStaticMesh(triangle, path).ok());
    expectRejected(path, "vertex 1: the file's normal (0, nan, 1) is not finite");
    // Recomputed, the file's normals are not used at all.
    EXPECT_EQ(loadWith(path, Normals::kRecompute).computed_normals, 3u);
  }
}

TEST(StaticMesh, LoadsFromMemoryLikeFromAFile) {
  const std::string path = workDir() + "/sphere.ply";
  ASSERT_TRUE(writeStaticMesh(meshdata::makeSphere(1.0f, 8, 16), path).ok());
  const std::vector<char> bytes = readBytes(path);
  LoadedMesh from_memory;
  ASSERT_TRUE(loadMeshFromMemory(bytes.data(), bytes.size(), "sphere.ply", {}, &from_memory).ok());
  const LoadedMesh from_file = loadOk(path);
  EXPECT_EQ(from_memory.mesh.position[1], from_file.mesh.position[1]);
  EXPECT_EQ(from_memory.mesh.triangles, from_file.mesh.triangles);
}

TEST(StaticMalformed, Obj) {
  const std::string dir = workDir();
  const std::string square = "v 0 0 0\nv 1 0 0\nv 1 1 0\n";
  expectSafeText(dir, "index.obj", square + "f 1 2 9\n",
                 "line 4: face vertex index 9 out of range (3 defined)");
  expectSafeText(dir, "negative.obj", square + "f -1 -2 -4\n", "index -4 out of range");
  expectSafeText(dir, "zero.obj", square + "f 0 1 2\n", "index 0 out of range");
  expectSafeText(dir, "texcoord.obj", square + "vt 0 0\nf 1/1 2/2 3/1\n",
                 "face texture coordinate index 2 out of range (1 defined)");
  expectSafeText(dir, "normal.obj", square + "f 1//1 2//1 3//1\n",
                 "face normal index 1 out of range (0 defined)");
  expectSafeText(dir, "word.obj", square + "f 1 2 x\n", "'x' is not an integer");
  expectSafeText(dir, "coordinate.obj", "v 0 zero 0\n", "line 1: vertex coordinate 'zero'");
  expectSafeText(dir, "short.obj", "v 0 0\n", "fewer than 3 coordinates");
  // OpenMesh reads numbers with `istream >> float`: what that cannot read is refused up front.
  for (const char* number : {"nan", "inf", "1e39", "0x1p3", "1.5x"}) {
    expectSafeText(dir, "number.obj", "v " + std::string(number) + " 0 0\n" + square,
                   "vertex coordinate '" + std::string(number) + "' is not a number");
  }
  expectSafeText(dir, "normal_nan.obj", square + "vn 0 nan 1\nf 1//1 2//1 3//1\n",
                 "line 4: vn component 'nan' is not a number");
  expectSafeText(dir, "normal_short.obj", square + "vn 0 1\n",
                 "normal with fewer than 3 components");
  expectSafeText(dir, "nofaces.obj", square, "no faces");
  // A NUL splits words for the check but not for OpenMesh's `>>` (fuzz-found).
  expectSafeText(dir, "nul.obj", square + "f 1 2 \0-1/1 3\n"s,
                 "line 4: control character 0x00 in a text file");
  expectSafeText(dir, "formfeed.obj", "\fv 0 0 0\n" + square + "f 1 2 3\n",
                 "line 1: control character 0x0c");
  expectSafeText(dir, "empty.obj", "", "empty");
}

TEST(StaticMalformed, Off) {
  const std::string dir = workDir();
  const std::string vertices = "0 0 0\n1 0 0\n1 1 0\n";
  expectSafeText(dir, "count.off", "OFF\n4 1 0\n" + vertices + "3 0 1 2\n",
                 "line 6: vertex has 4 values, expected 3");  // the face read as vertex 3
  expectSafeText(dir, "short.off", "OFF\n3 1 0\n0 0\n1 0 0\n1 1 0\n3 0 1 2\n",
                 "line 3: vertex has 2 values, expected 3");
  expectSafeText(dir, "truncated.off", "OFF\n3 2 0\n" + vertices + "3 0 1 2\n",
                 "file ends after 1 of 2 faces");
  expectSafeText(dir, "index.off", "OFF\n3 1 0\n" + vertices + "3 0 1 3\n",
                 "face index '3' out of range (3 vertices)");
  expectSafeText(dir, "keyword.off", "FOO\n3 1 0\n" + vertices + "3 0 1 2\n",
                 "missing OFF keyword");
  expectSafeText(dir, "huge.off", "OFF\n4000000000 1 0\n", "more than the limit");
  expectSafeText(dir, "nan.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n1 1 0\n3 0 1 2\n",
                 "line 4: 'nan' is not a number");
  expectSafeText(dir, "corners.off", "OFF\n3 1 0\n" + vertices + "5 0 1 2\n",
                 "bad face vertex count");
  expectSafeText(dir, "colour.off", "OFF\n3 1 0\n" + vertices + "3 0 1 2 1 2 3 4 5\n",
                 "line 6: bad face vertex count");  // more than a colour after the indices
  expectSafeText(dir, "prefix.off", "XOFF\n3 1 0\n" + vertices + "3 0 1 2\n",
                 "unknown OFF keyword 'XOFF'");
  expectSafeText(dir, "w.off", "4OFF\n3 1 0\n0 0 0 0\n1 0 0 1\n1 1 0 1\n3 0 1 2\n",
                 "line 3: homogeneous coordinate w = 0 gives no point");
  expectSafeText(dir, "nul.off", "OFF\n3 1 0\n" + vertices + "3 0\0 1 2\n"s,
                 "line 6: control character 0x00 in a text file");
}

TEST(StaticMalformed, Ply) {
  const std::string dir = workDir();
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string vertices = "0 0 0\n1 0 0\n1 1 0\n";
  std::string too_many = header;
  too_many.replace(too_many.find("vertex 3"), 8, "vertex 30");
  expectSafeText(dir, "count.ply", too_many + vertices + "3 0 1 2\n",
                 "file ends in vertex 4 of 30");  // the face is read as vertex 3
  expectSafeText(dir, "shortcount.ply", too_many + vertices, "file ends in vertex 3 of 30");
  expectSafeText(dir, "index.ply", header + vertices + "3 0 1 7\n",
                 "face 0: vertex index 7 out of range (3 vertices)");
  expectSafeText(dir, "magic.ply", "plx\n", "missing 'ply' magic");
  expectSafeText(dir, "noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\n", "no end_header");
  std::string version = header;
  version.replace(version.find("1.0"), 3, "1.O");
  expectSafeText(dir, "version.ply", version + vertices + "3 0 1 2\n",
                 "line 2: unsupported PLY version '1.O'");
  std::string infinite = header + vertices + "3 0 1 2\n";
  infinite.replace(infinite.find("1 1 0"), 1, "1e39");
  expectSafeText(dir, "infinite.ply", infinite, "vertex 2: '1e39' is not a number");
  expectSafeText(dir, "type.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty quad x\n",
                 "bad property line");

  // What OpenMesh's PLYReader would read otherwise than declared shifts every later read.
  const auto with = [&header](const std::string& from, const std::string& to) {
    std::string h = header;
    h.replace(h.find(from), from.size(), to);
    return h;
  };
  expectSafeText(dir, "vertexlist.ply",
                 with("property float z\n", "property float z\nproperty list uchar int k\n") +
                     vertices + "3 0 1 2\n",
                 "line 7: property 'k' of element 'vertex': OpenMesh reads lists only as the "
                 "face's vertex_indices or texcoord");
  expectSafeText(dir, "intx.ply", with("float x", "uchar x") + vertices + "3 0 1 2\n",
                 "property 'x' of element 'vertex' is 'uchar', OpenMesh reads it only as float");
  expectSafeText(
      dir, "before.ply",
      with("element face 1\n", "element face 1\nproperty uchar flags\n") + vertices + "1 3 0 1 2\n",
      "OpenMesh drops the face properties declared before the vertex indices");
  expectSafeText(dir, "half.ply",
                 with("property float z\n", "property float z\nproperty uchar red\n") +
                     "0 0 0 0.5\n1 0 0 1\n1 1 0 1\n3 0 1 2\n",
                 "vertex 0: '0.5' does not fit property 'red'");
  expectSafeText(dir, "objinfo.ply",
                 with("element vertex 3\n", "obj_info element vertex 9\nelement vertex 3\n") +
                     vertices + "3 0 1 2\n",
                 "line 3: obj_info holds the header keyword 'element'");
  expectSafeText(dir, "first.ply", "ply\ncomment x\n" + header.substr(4),
                 "line 2: the format line must follow the 'ply' line");
  expectSafeText(dir, "elements.ply", with("element face 1", "element face 4294967296"),
                 "line 7: bad element line");
  expectSafeText(
      dir, "empty.ply",
      with("element face 1\n", "element extra 5\nelement face 1\n") + vertices + "3 0 1 2\n",
      "element 'extra' has 5 items and no properties");
  expectSafeText(dir, "nul.ply", header + "0 0 0\0\n1 0 0\n1 1 0\n3 0 1 2\n"s,
                 "line 10: control character 0x00 in a text file");

  // Binary: truncated data, and an index past the vertices.
  std::string binary = header;
  binary.replace(binary.find("ascii"), 5, "binary_little_endian");
  std::string body;
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 1, 1, 0};
  body.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  const std::string face_ok = std::string("\x03", 1) + std::string("\0\0\0\0\1\0\0\0\2\0\0\0", 12);
  const std::string face_bad =
      std::string("\x03", 1) + std::string("\0\0\0\0\1\0\0\0\x09\0\0\0", 12);
  writeText(dir + "/good.ply", binary + body + face_ok);
  LoadedMesh good;
  ASSERT_TRUE(loadMesh(dir + "/good.ply", {}, &good).ok());
  EXPECT_EQ(good.mesh.vertexCount(), 3u);
  expectSafeText(dir, "binindex.ply", binary + body + face_bad,
                 "face 0: vertex index 9 out of range");
  expectSafeText(dir, "bintrunc.ply", binary + body.substr(0, 20), "file ends in vertex 1");
  // OpenMesh finds binary data 12 bytes after the word before end_header: a blank line or a
  // trailing space moves it, so the check refuses a header it would misplace.
  std::string spaced = binary;
  spaced.replace(spaced.find("end_header"), 10, "\nend_header ");
  expectSafeText(dir, "binoffset.ply", spaced + body + face_ok,
                 "binary data starts at byte 171, OpenMesh would read it from byte 169");
}

TEST(StaticMalformed, Stl) {
  const std::string dir = workDir();
  const std::string path = dir + "/torus.stl";
  ASSERT_TRUE(writeStaticMesh(meshdata::makeTorus(1.0f, 0.4f, 8, 6), path).ok());
  std::vector<char> bytes = readBytes(path);
  writeBytes(dir + "/cut.stl", bytes.data(), bytes.size() - 7);
  expectSafe(dir + "/cut.stl", "binary STL of 96 triangles needs 4884 bytes, the file has 4877");
  expectSafeText(dir, "open.stl",
                 "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                 "endloop\nendfacet\nendsolid\n",
                 "facet 0 does not have 3 vertices");
  expectSafeText(dir, "garbage.stl", "this is not a mesh", "neither ASCII STL");
}

TEST(StaticMalformed, Om) {
  const std::string dir = workDir();
  const std::string path = dir + "/torus.om";
  ASSERT_TRUE(writeStaticMesh(meshdata::makeTorus(1.0f, 0.4f, 8, 6), path).ok());
  std::vector<char> bytes = readBytes(path);
  writeBytes(dir + "/cut.om", bytes.data(), 40);
  expectSafe(dir + "/cut.om", "file too short");
  expectSafeText(dir, "magic.om", std::string(64, 'x'), "missing 'OM' magic");
  // A fuzz-found file whose halfedge topology names face -106: OpenMesh indexes with it unchecked.
  expectSafe(std::string(VERTEXPIPE_IO_DATA_DIR) + "/om_halfedge_handle_out_of_range.om",
             "chunk at byte 662: face handle -106 of element 35 out of range (24)");
  bytes[3] = 0x20;  // version 1.0
  writeBytes(dir + "/version.om", bytes.data(), bytes.size());
  expectSafe(dir + "/version.om", "unsupported OM version 1.0");
  bytes[3] = 0x43;  // version 2.3, newer than OpenMesh 9 writes
  writeBytes(dir + "/newer.om", bytes.data(), bytes.size());
  expectSafe(dir + "/newer.om", "unsupported OM version 2.3");
}

// A face colour that OpenMesh's OFF reader took for the next face's vertex count (fuzz-found)
// is just a colour to vertexpipe's reader.
TEST(StaticMesh, OffFaceColoursAreNotCounts) {
  const LoadedMesh coloured =
      loadOk(std::string(VERTEXPIPE_IO_DATA_DIR) +
             "/third_party_crashes/face_colour_read_as_next_vertex_count_oom.off");
  EXPECT_EQ(coloured.mesh.triangles.size(), 12u);
}

// A fuzz-found .glb whose JSON chunk claims 4 GB, and other broken containers: tinygltf refuses
// each before it allocates or reads past the file.
TEST(GltfMalformed, GlbContainerLengthsAreChecked) {
  expectRejected(std::string(VERTEXPIPE_IO_DATA_DIR) + "/glb_chunk_length_4gb.glb",
                 "glTF: Invalid glTF binary");
  const std::string dir = workDir();
  const std::string glb_header("glTF\2\0\0\0\x40\0\0\0", 12);
  writeText(dir + "/long.glb", glb_header);
  expectRejected(dir + "/long.glb", "glTF: Too short data size for glTF Binary");
  writeText(dir + "/version.glb", "glTF\1\0\0\0" + std::string(16, '\0'));
  expectRejected(dir + "/version.glb", "glTF: ");
  // Fuzz-found: a total length below the header's 12 bytes made the old check's chunk walk read
  // past the file.
  expectRejected(std::string(VERTEXPIPE_FUZZ_REGRESSIONS_DIR) +
                     "/fuzz_mesh_glb/total_length_below_header_size_read_past_the_file.glb",
                 "glTF: Too short data size for glTF Binary");
}

TEST(StaticMalformed, MissingFileAndUnknownExtension) {
  const std::string dir = workDir();
  expectRejected(dir + "/absent.obj", "cannot open");
  writeText(dir + "/noextension", "v 0 0 0\n");
  expectRejected(dir + "/noextension", "no file extension");
}

// Every prefix and some corruptions of valid files either load consistently or fail with the
// file's name: nothing crashes, nothing reads outside (the sanitizer leg runs this too).
class StaticTruncation : public ::testing::TestWithParam<const char*> {};

TEST_P(StaticTruncation, PrefixesAndFlippedBytesNeverCrash) {
  const std::string extension = GetParam();
  const std::string dir = workDir();
  const std::string path = dir + "/tiny." + extension;
  ASSERT_TRUE(writeStaticMesh(meshdata::makeTorus(1.0f, 0.4f, 4, 3), path).ok());
  const std::vector<char> bytes = readBytes(path);
  const std::string name = "tiny." + extension;
  size_t step = std::max<size_t>(1, bytes.size() / 97);
  for (size_t cut = 0; cut < bytes.size(); cut += step) {
    LoadedMesh loaded;
    const Result r = loadMeshFromMemory(bytes.data(), cut, name, shortLimits(), &loaded);
    if (r.ok()) {
      expectConsistent(loaded.mesh);
    } else {
      EXPECT_EQ(r.error.rfind(name + ": ", 0), 0u) << r.error;
    }
  }
  meshdata::Rng rng(42);
  for (int trial = 0; trial < 64; ++trial) {
    std::vector<char> corrupt = bytes;
    for (int k = 0; k < 4; ++k)
      corrupt[rng.below(static_cast<uint32_t>(corrupt.size()))] = static_cast<char>(rng.next());
    LoadedMesh loaded;
    const Result r =
        loadMeshFromMemory(corrupt.data(), corrupt.size(), name, shortLimits(), &loaded);
    if (r.ok()) {
      const meshdata::MeshData& m = loaded.mesh;
      for (const uint32_t i : m.triangles) ASSERT_LT(i, m.vertexCount());
    } else {
      EXPECT_EQ(r.error.rfind(name + ": ", 0), 0u) << r.error;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, StaticTruncation,
                         ::testing::Values("obj", "off", "ply", "stl", "om"));

}  // namespace
}  // namespace vertexpipe::io
