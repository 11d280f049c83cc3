// SPDX-License-Identifier: MIT
// Tangents on every ISA this CPU runs against the double reference: the transform's T_c and w
// (every influence count and normal stage, mirrored and not) and the tangent stage's switches
// (Gram-Schmidt, normalization, bitangent, sign rule) in every precision, with and without a
// tangent output; deterministic mode bit for bit against the scalar lane; and w bit for bit.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "kernel_test_util.h"

namespace vertexpipe::kernel_test {
namespace {

constexpr size_t kVertices = 67;  // full blocks and a tail on every lane width
constexpr uint32_t kBones = 24;
constexpr uint64_t kSeed = 0x74616e67656e74;  // "tangent"

struct TangentCase {
  uint32_t influences;
  int normals;  // 0: none, 1: inverse transpose, 2: bone matrix
  bool orthogonalize, normalize, bitangent, tangent_output, copy_w, mirrored;
  Precision precision;
};

SceneDesc sceneOf(const TangentCase& c) {
  SceneDesc scene;
  scene.influences = c.influences;
  scene.bone_count = c.influences > 0 ? kBones : 0;
  scene.normal_matrix =
      c.normals == 2 ? NormalMatrixMode::kBoneMatrix : NormalMatrixMode::kInverseTranspose;
  scene.outputs = kOutputPosition;
  if (c.normals != 0) scene.outputs |= kOutputNormal;
  if (c.tangent_output) scene.outputs |= kOutputTangent;
  if (c.bitangent) scene.outputs |= kOutputBitangent;
  scene.orthogonalize_tangent = c.orthogonalize;
  scene.normalize_tangent = c.normalize;
  scene.tangent_sign = c.copy_w ? TangentSign::kCopy : TangentSign::kFlipWhenMirrored;
  scene.precision = c.precision;
  return scene;
}

std::vector<TangentCase> allCases() {
  std::vector<TangentCase> cases;
  for (uint32_t k : {0u, 1u, 2u, 4u}) {
    for (int normals = 0; normals < 3; ++normals) {
      for (int switches = 0; switches < 32; ++switches) {
        TangentCase c{};
        c.influences = k;
        c.normals = normals;
        c.orthogonalize = (switches & 1) != 0;
        c.normalize = (switches & 2) != 0;
        c.bitangent = (switches & 4) != 0;
        c.tangent_output = (switches & 8) == 0 || !c.bitangent;
        c.copy_w = (switches & 16) != 0;
        c.mirrored = ((switches + normals + k) & 1) != 0;
        // Gram-Schmidt and the bitangent read the normal: those scenes compute it even when
        // it is not an output (normals == 0 then means "not an output").
        for (Precision p : kAllPrecisions) {
          c.precision = p;
          cases.push_back(c);
        }
      }
    }
  }
  return cases;
}

std::string caseName(const TangentCase& c) {
  char buffer[200];
  std::snprintf(buffer, sizeof buffer,
                "k=%u normals=%d ortho=%d normalize=%d bitangent=%d tangent-out=%d copy-w=%d "
                "mirrored=%d %s",
                c.influences, c.normals, c.orthogonalize, c.normalize, c.bitangent,
                c.tangent_output, c.copy_w, c.mirrored, precisionName(c.precision));
  return buffer;
}

// Mirrored cases reflect every bone and the world on x: det < 0 everywhere, never near 0.
TestMesh caseMesh(const TangentCase& c) {
  TestMesh mesh = makeMesh(kVertices, kBones, false, kSeed);
  if (c.mirrored) {
    const glm::mat4 mirror = glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f));
    for (glm::mat4& bone : mesh.bones) bone = bone * mirror;
    mesh.world = mesh.world * mirror;
  }
  return mesh;
}

using Tangents = PerIsa;

TEST_P(Tangents, EveryTangentStageMatchesTheReference) {
  const std::vector<TangentCase> cases = allCases();
  std::printf("[ kernels ] %s: %zu tangent cases\n", isaName(isa()), cases.size());
  for (const TangentCase& c : cases) {
    const SceneDesc scene = sceneOf(c);
    const TestMesh mesh = caseMesh(c);
    Outputs out;
    runPlan(scene, isa(), mesh, &out);
    if (HasFatalFailure()) return;
    expectWithinTolerance(scene, mesh, out, std::string(isaName(isa())) + " " + caseName(c));
  }
}

TEST_P(Tangents, WIsCopiedOrFlippedPerTheSignRule) {
  // Every case: w out is w in, or -w in exactly where the scene flips and the mesh mirrors.
  for (const TangentCase& c : allCases()) {
    if (!c.tangent_output) continue;
    const SceneDesc scene = sceneOf(c);
    const TestMesh mesh = caseMesh(c);
    Outputs out;
    runPlan(scene, isa(), mesh, &out);
    if (HasFatalFailure()) return;
    const float sign = c.mirrored && !c.copy_w ? -1.0f : 1.0f;
    for (size_t i = 0; i < kVertices; ++i) {
      ASSERT_EQ(out.tangent[3][i], sign * mesh.tangent[3][i]) << caseName(c) << " vertex " << i;
    }
  }
}

TEST_P(Tangents, DeterministicIsBitIdenticalToTheScalarLane) {
  auto same = [](const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
  };
  int compared = 0;
  for (const TangentCase& c : allCases()) {
    if (c.precision != Precision::kDeterministic) continue;
    const SceneDesc scene = sceneOf(c);
    const TestMesh mesh = caseMesh(c);
    Outputs scalar, simd;
    runPlan(scene, Isa::kScalar, mesh, &scalar);
    runPlan(scene, isa(), mesh, &simd);
    if (HasFatalFailure()) return;
    bool identical = true;
    for (int i = 0; i < 4; ++i) identical &= same(scalar.tangent[i], simd.tangent[i]);
    for (int i = 0; i < 3; ++i) identical &= same(scalar.bitangent[i], simd.bitangent[i]);
    for (int i = 0; i < 3; ++i) identical &= same(scalar.normal[i], simd.normal[i]);
    EXPECT_TRUE(identical) << isaName(isa()) << " " << caseName(c);
    ++compared;
  }
  EXPECT_GT(compared, 0);
}

uint32_t bitsOf(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}
float floatOf(uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

// w of every kind (NaN payloads of both signs, a signalling NaN, denormals, zeros, infinities)
// comes out bit for bit, or with only its sign bit flipped under a mirror, in every precision
// (the fast modes' denormals-are-zero included) and in block and tail lanes.
TEST_P(Tangents, WBitsSurviveEveryPrecision) {
  const uint32_t kW[] = {0x3F800000u, 0xBF800000u, 0x7FC01234u, 0xFFC0ABCDu, 0x7F800001u,
                         0x00000001u, 0x80000010u, 0x00000000u, 0x80000000u, 0x7F800000u,
                         0xFF800000u, 0x3F000000u, 0x40400000u};
  for (bool mirrored : {false, true}) {
    for (bool copy_w : {false, true}) {
      for (Precision p : kAllPrecisions) {
        TangentCase c{};
        c.influences = 2;
        c.normals = 1;
        c.normalize = true;
        c.bitangent = true;
        c.tangent_output = true;
        c.copy_w = copy_w;
        c.mirrored = mirrored;
        c.precision = p;
        TestMesh mesh = caseMesh(c);
        for (size_t i = 0; i < kVertices; ++i) {
          mesh.tangent[3][i] = floatOf(kW[i % (sizeof kW / sizeof kW[0])]);
        }
        Outputs out;
        runPlan(sceneOf(c), isa(), mesh, &out);
        if (HasFatalFailure()) return;
        const uint32_t flip = mirrored && !copy_w ? 0x80000000u : 0u;
        for (size_t i = 0; i < kVertices; ++i) {
          ASSERT_EQ(bitsOf(out.tangent[3][i]), bitsOf(mesh.tangent[3][i]) ^ flip)
              << caseName(c) << " vertex " << i;
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Isa, Tangents, ::testing::ValuesIn(kAllIsas), isaParamName);

}  // namespace
}  // namespace vertexpipe::kernel_test
