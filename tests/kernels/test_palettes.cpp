// SPDX-License-Identifier: MIT
// Skinning with the smallest palettes (1 and 2 bones, each bone a different matrix) on every
// ISA: every influence count, both index widths, and enough vertices for two full blocks and a
// tail at every lane width. A record blended from the wrong chunk or lane, or a component taken
// from the wrong row of the transposed block, shows up as a wrong position or normal here,
// where bones with identical matrices or a palette of 64 random bones could hide it.
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "kernel_test_util.h"

namespace vertexpipe::kernel_test {
namespace {

constexpr size_t kCount = 2 * 16 + 5;
constexpr uint64_t kSeed = 0x7a1e77e;

using TinyPalettes = PerIsa;

TEST_P(TinyPalettes, EveryInfluenceCountMatchesTheReference) {
  int cases = 0;
  for (uint32_t bones : {1u, 2u}) {
    for (uint32_t influences = 1; influences <= 4; ++influences) {
      for (bool u16 : {false, true}) {
        for (Precision p : {Precision::kRefined, Precision::kExact, Precision::kDeterministic}) {
          RuntimeSwitches s;
          s.index_u16 = u16;
          s.implicit_last = influences > 1 && u16;
          s.out_position = true;
          s.out_clip = true;
          SceneDesc scene = makeScene(influences, NormalKind::kTransformNormalize,
                                      TexGenKind::kReflectLocal, p, s, bones);
          scene.outputs |= kOutputNormal;
          const TestMesh mesh = makeMesh(kCount, bones, false, kSeed + bones);
          ASSERT_EQ(mesh.bones.size(), bones);
          if (bones == 2) {
            ASSERT_NE(0, std::memcmp(&mesh.bones[0], &mesh.bones[1], sizeof(glm::mat4)));
          }
          Outputs out;
          runPlan(scene, isa(), mesh, &out);
          if (HasFatalFailure()) return;
          expectWithinTolerance(scene, mesh, out,
                                std::to_string(bones) + " bone(s), " + std::to_string(influences) +
                                    " influence(s), " + (u16 ? "u16" : "u8"));
          if (p == Precision::kDeterministic) {
            Outputs scalar;
            runPlan(scene, Isa::kScalar, mesh, &scalar);
            if (HasFatalFailure()) return;
            for (int c = 0; c < 3; ++c) {
              EXPECT_EQ(0, std::memcmp(scalar.position[c].data(), out.position[c].data(),
                                       kCount * sizeof(float)));
              EXPECT_EQ(0, std::memcmp(scalar.normal[c].data(), out.normal[c].data(),
                                       kCount * sizeof(float)));
            }
          }
          ++cases;
        }
      }
    }
  }
  EXPECT_EQ(cases, 2 * 4 * 2 * 3);
}

INSTANTIATE_TEST_SUITE_P(Isa, TinyPalettes, ::testing::ValuesIn(kAllIsas), isaParamName);

}  // namespace
}  // namespace vertexpipe::kernel_test
