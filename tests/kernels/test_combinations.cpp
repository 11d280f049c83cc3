// SPDX-License-Identifier: MIT
// Every compile-time stage combination the plan can build (influences 0..4 and the run-time
// count of 5..8, each count run, x normal stage and its matrix mode x texgen stage x
// precision), on every ISA this CPU runs, against the double reference; the
// run-time switches (index width, weight mode, handedness, texcoord count, per-vertex divide,
// outputs) are sampled with a fixed seed. Deterministic mode must match the scalar lane bit for
// bit on every ISA.
#include <cstdio>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "kernel_test_util.h"

namespace vertexpipe::kernel_test {
namespace {

// 4 x 16 + 3: full blocks and a tail on every lane width.
constexpr size_t kVertices = 67;
constexpr uint32_t kBones = 40;
constexpr uint64_t kSeed = 0x6b65726e656c73;  // "kernels"

struct Case {
  uint32_t influences;
  NormalKind normal;
  TexGenKind texgen;
  Precision precision;
  RuntimeSwitches switches;
};

std::vector<Case> allCases() {
  std::vector<Case> cases;
  uint64_t rng_state = kSeed;
  for (uint32_t k = 0; k <= kMaxInfluences; ++k) {
    for (int n = 0; n < 3; ++n) {
      for (int t = 0; t < 8; ++t) {
        const auto normal = static_cast<NormalKind>(n);
        const auto texgen = static_cast<TexGenKind>(t);
        if (!validStages(normal, texgen)) continue;
        for (int bone_matrix = 0; bone_matrix < (normal == NormalKind::kNone ? 1 : 2);
             ++bone_matrix) {
          for (Precision p : kAllPrecisions) {
            RuntimeSwitches switches = sampleSwitches(&rng_state);
            switches.bone_matrix = bone_matrix != 0;
            cases.push_back({k, normal, texgen, p, switches});
          }
        }
      }
    }
  }
  return cases;
}

std::string caseName(const Case& c, const SceneDesc& scene) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer,
                "k=%u normal=%d%s texgen=%s %s u16=%d implicit=%d right=%d n=%u divide=%d "
                "outputs=%u",
                c.influences, static_cast<int>(c.normal),
                c.switches.bone_matrix ? " (bone matrix)" : "", texGenKindName(c.texgen),
                precisionName(c.precision), c.switches.index_u16, c.switches.implicit_last,
                c.switches.right_handed, c.switches.texcoord_count, c.switches.divide_per_vertex,
                scene.outputs);
  return buffer;
}

// The mesh of a case: the divisor row of a per-vertex divide is kept away from zero.
TestMesh caseMesh(const Case& c, const SceneDesc& scene) {
  TestMesh mesh = makeMesh(kVertices, kBones, c.switches.right_handed, kSeed + 1);
  if (scene.divide_per_vertex) mesh.texture[3][scene.texcoord_count - 1] += 12.0f;
  return mesh;
}

using Combinations = PerIsa;

TEST_P(Combinations, EveryStageCombinationMatchesTheReference) {
  const std::vector<Case> cases = allCases();
  std::printf("[ kernels ] %s: %zu stage combinations x sampled run-time switches (seed %#llx)\n",
              isaName(isa()), cases.size(), static_cast<unsigned long long>(kSeed));
  for (const Case& c : cases) {
    const SceneDesc scene =
        makeScene(c.influences, c.normal, c.texgen, c.precision, c.switches, kBones);
    const TestMesh mesh = caseMesh(c, scene);
    Outputs out;
    runPlan(scene, isa(), mesh, &out);
    if (HasFatalFailure()) return;
    expectWithinTolerance(scene, mesh, out, std::string(isaName(isa())) + " " + caseName(c, scene));
  }
}

TEST_P(Combinations, DeterministicIsBitIdenticalToTheScalarLane) {
  int compared = 0;
  for (const Case& c : allCases()) {
    if (c.precision != Precision::kDeterministic) continue;
    const SceneDesc scene =
        makeScene(c.influences, c.normal, c.texgen, c.precision, c.switches, kBones);
    const TestMesh mesh = caseMesh(c, scene);
    Outputs scalar, simd;
    runPlan(scene, Isa::kScalar, mesh, &scalar);
    runPlan(scene, isa(), mesh, &simd);
    if (HasFatalFailure()) return;
    auto same = [](const std::vector<float>& a, const std::vector<float>& b) {
      return a.size() == b.size() &&
             (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
    };
    bool identical = true;
    for (int i = 0; i < 3; ++i) identical &= same(scalar.position[i], simd.position[i]);
    for (int i = 0; i < 4; ++i) identical &= same(scalar.clip[i], simd.clip[i]);
    for (int i = 0; i < 3; ++i) identical &= same(scalar.normal[i], simd.normal[i]);
    for (int i = 0; i < 4; ++i) identical &= same(scalar.texcoord[i], simd.texcoord[i]);
    EXPECT_TRUE(identical) << isaName(isa()) << " " << caseName(c, scene);
    ++compared;
  }
  std::printf("[ kernels ] %s: %d deterministic combinations compared bit for bit with scalar\n",
              isaName(isa()), compared);
}

INSTANTIATE_TEST_SUITE_P(Isa, Combinations, ::testing::ValuesIn(kAllIsas), isaParamName);

}  // namespace
}  // namespace vertexpipe::kernel_test
