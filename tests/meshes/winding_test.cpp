// SPDX-License-Identifier: MIT
// Which way the generated meshes face. Every triangle of the procedural torus and sphere, and of
// the skinned tube as each of its file formats reads back, is wound counter-clockwise seen from
// outside: its face normal (b - a) x (c - a) points out of the surface and the same way as its
// corners' normals, which point out too. OpenGL, OBJ, PLY and glTF take front faces so.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "meshdata.h"

#ifdef VERTEXPIPE_MESHES_TEST_IO
#include "mesh_io.h"
#include "tube.h"
#endif

namespace vertexpipe::meshdata {
namespace {

// The direction out of the surface at a point on or near it.
using Outward = std::function<glm::dvec3(const glm::dvec3& point)>;

glm::dvec3 positionOf(const MeshData& m, uint32_t i) {
  return {m.position[0][i], m.position[1][i], m.position[2][i]};
}

glm::dvec3 normalOf(const MeshData& m, uint32_t i) {
  return {m.normal[0][i], m.normal[1][i], m.normal[2][i]};
}

struct Facing {
  size_t triangles = 0;              // with a direction of their own
  size_t degenerate = 0;             // without (two corners on a pole)
  size_t faces_in = 0;               // face normal not pointing out
  size_t faces_against_normals = 0;  // face normal against the sum of its corners' normals
  size_t corner_normals_in = 0;      // a corner's normal not pointing out
};

Facing facingOf(const MeshData& m, const Outward& outward) {
  Facing f;
  for (size_t t = 0; t + 2 < m.triangles.size(); t += 3) {
    const uint32_t* corner = &m.triangles[t];
    const glm::dvec3 a = positionOf(m, corner[0]), b = positionOf(m, corner[1]),
                     c = positionOf(m, corner[2]);
    const glm::dvec3 face = glm::cross(b - a, c - a);
    if (glm::length(face) <= 1e-6 * glm::length(b - a) * glm::length(c - a)) {
      ++f.degenerate;
      continue;
    }
    ++f.triangles;
    glm::dvec3 normal_sum(0.0);
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 n = normalOf(m, corner[k]);
      normal_sum += n;
      if (glm::dot(n, outward(positionOf(m, corner[k]))) <= 0.0) ++f.corner_normals_in;
    }
    if (glm::dot(face, outward((a + b + c) / 3.0)) <= 0.0) ++f.faces_in;
    if (glm::dot(face, normal_sum) <= 0.0) ++f.faces_against_normals;
  }
  return f;
}

void expectFacingOut(const MeshData& m, const Outward& outward, size_t degenerate,
                     const std::string& what) {
  const Facing f = facingOf(m, outward);
  EXPECT_EQ(f.triangles + f.degenerate, m.triangles.size() / 3) << what;
  EXPECT_GT(f.triangles, 0u) << what;
  EXPECT_EQ(f.degenerate, degenerate) << what;
  EXPECT_EQ(f.faces_in, 0u) << what << ": triangles wound clockwise seen from outside";
  EXPECT_EQ(f.faces_against_normals, 0u) << what << ": winding and normals disagree";
  EXPECT_EQ(f.corner_normals_in, 0u) << what << ": normals pointing in";
}

TEST(Winding, TorusFacesOutCounterClockwise) {
  constexpr float kMajor = 1.0f, kMinor = 0.4f;
  const Outward out_of_the_tube = [](const glm::dvec3& p) {
    return p - static_cast<double>(kMajor) * glm::normalize(glm::dvec3(p.x, 0.0, p.z));
  };
  const uint32_t sizes[][2] = {{8, 4}, {12, 6}, {48, 24}, {96, 48}};
  for (const auto& size : sizes) {
    expectFacingOut(makeTorus(kMajor, kMinor, size[0], size[1]), out_of_the_tube, 0,
                    "torus " + std::to_string(size[0]) + "x" + std::to_string(size[1]));
  }
  expectFacingOut(defaultTorusScene().mesh, out_of_the_tube, 0, "the default scene's torus");
}

TEST(Winding, SphereFacesOutCounterClockwise) {
  const Outward out_of_the_centre = [](const glm::dvec3& p) { return p; };
  const uint32_t sizes[][2] = {{2, 3}, {12, 24}, {32, 64}};
  for (const auto& size : sizes) {
    // One triangle of each pole quad has two corners on the pole.
    expectFacingOut(makeSphere(1.0f, size[0], size[1]), out_of_the_centre, 2 * size[1],
                    "sphere " + std::to_string(size[0]) + "x" + std::to_string(size[1]));
  }
}

#ifdef VERTEXPIPE_MESHES_TEST_IO

// The tube as Assimp reads each format back (bind pose: the animation is at rest at 0 s). The
// .x file is written left-handed with its faces reversed, and Assimp undoes both.
TEST(Winding, TubeFacesOutCounterClockwiseInEveryFormat) {
  const io::TubeOptions options;
  const size_t triangles = 2 * size_t{options.bones} * options.segments_per_bone * options.sides;
  const Outward out_of_the_axis = [](const glm::dvec3& p) { return glm::dvec3(p.x, 0.0, p.z); };
  for (const std::string extension : {"glb", "dae", "fbx", "x"}) {
    std::vector<unsigned char> bytes;
    ASSERT_TRUE(io::tubeBlob(options, extension, &bytes).ok()) << extension;
    io::LoadedMesh loaded;
    const io::Result r =
        io::loadMeshFromMemory(bytes.data(), bytes.size(), "tube." + extension, {}, &loaded);
    ASSERT_TRUE(r.ok()) << r.error;
    EXPECT_EQ(loaded.mesh.triangles.size(), 3 * triangles) << extension;
    expectFacingOut(loaded.mesh, out_of_the_axis, 0, "tube." + extension);
  }
  const std::string stem = ::testing::TempDir() + "vertexpipe_winding_tube";
  ASSERT_TRUE(io::writeTube(options, stem + ".gltf").ok());
  io::LoadedMesh loaded;
  const io::Result r = io::loadMesh(stem + ".gltf", {}, &loaded);
  std::remove((stem + ".gltf").c_str());
  std::remove((stem + ".bin").c_str());
  ASSERT_TRUE(r.ok()) << r.error;
  expectFacingOut(loaded.mesh, out_of_the_axis, 0, "tube.gltf");
}

#endif  // VERTEXPIPE_MESHES_TEST_IO

}  // namespace
}  // namespace vertexpipe::meshdata
