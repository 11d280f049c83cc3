// SPDX-License-Identifier: MIT
// Issue 15's character (meshes/character.json: meshes/character.glb with more than 4 influences,
// tangents and a morph target) through `vertexpipe run`'s path, on every ISA, against the double
// reference with the kernel tests' tolerances.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "kernels/tolerances.h"
#include "run_scene.h"
#include "scene.h"
#include "vertexpipe/reference.h"

namespace vertexpipe::io {
namespace {

const std::string kCharacter = std::string(VERTEXPIPE_MESHES_DIR) + "/character.json";

// The worst error of one output over every vertex and component, as tolerances.h measures it:
// |plan - reference| / max(1, |reference's whole vector of that output at the vertex|).
double worstError(const std::vector<float>* got, const std::vector<double>* expected, int count,
                  size_t n) {
  double worst = 0.0;
  for (size_t i = 0; i < n; ++i) {
    double length = 0.0;
    for (int c = 0; c < count; ++c) length += expected[c][i] * expected[c][i];
    const double scale = std::max(1.0, std::sqrt(length));
    for (int c = 0; c < count; ++c) {
      const double error = std::fabs(double(got[c][i]) - expected[c][i]) / scale;
      worst = std::max(worst, std::isnan(error) ? HUGE_VAL : error);
    }
  }
  return worst;
}

TEST(Character, ExercisesEightInfluencesTangentsAndAMorphTarget) {
  LoadedScene scene;
  const Result r = loadScene(kCharacter, &scene);
  ASSERT_TRUE(r.ok()) << r.error;
  const meshdata::Workload& w = scene.workload;
  EXPECT_GT(w.scene.influences, 4u);
  EXPECT_EQ(w.scene.influences, w.mesh.influences);
  // Vertices of fewer influences than the widest run in the same plan, with zero weights.
  size_t narrower = 0;
  for (size_t i = 0; i < w.mesh.vertexCount(); ++i)
    narrower += w.mesh.weight[w.scene.influences - 1][i] == 0.0f;
  EXPECT_GT(narrower, 0u);
  ASSERT_FALSE(w.mesh.tangent[3].empty());
  EXPECT_NE(w.scene.outputs & kOutputTangent, 0u);
  EXPECT_NE(w.scene.outputs & kOutputBitangent, 0u);
  EXPECT_GT(w.scene.morph.targets, 0u);
  EXPECT_TRUE(w.scene.morph.positions);
  ASSERT_EQ(w.morph_weights.size(), w.scene.morph.targets);
  EXPECT_NE(w.morph_weights[0], 0.0f);  // the target moves the outputs
}

class CharacterOnIsa : public ::testing::TestWithParam<Isa> {};

TEST_P(CharacterOnIsa, MatchesTheDoubleReference) {
  const Isa isa = GetParam();
  if (!isaSupported(isa))
    GTEST_SKIP() << "ISA " << isaName(isa) << " is not built in or not supported by this CPU";
  LoadedScene scene;
  const Result r = loadScene(kCharacter, &scene);
  ASSERT_TRUE(r.ok()) << r.error;
  scene.options.isa = isa;
  scene.options.honour_environment = false;
  Plan plan;
  meshdata::OutputData out;
  const Result ran = runScene(scene, &plan, &out);
  ASSERT_TRUE(ran.ok()) << ran.error;
  EXPECT_EQ(plan.isa(), isa);

  const meshdata::Workload& w = scene.workload;
  const size_t n = w.mesh.vertexCount();
  std::vector<MorphTarget> targets;
  const InputStreams in = w.mesh.streams(w.scene, &targets);
  ASSERT_EQ(in.morph_target_count, w.scene.morph.targets);
  const auto frame = reference::prepareFrame<double>(w.scene, w.frame());
  reference::OutputBuffers<double> expected;
  expected.allocate(w.scene, n);
  reference::run<double>(w.scene, frame, in, 0, n, expected.arrays());
  const kernel_test::OutputTolerance tolerance = kernel_test::kernelTolerance(w.scene.precision);
  // Positions are a few units from the camera: the tolerance scales with them.
  EXPECT_LT(worstError(out.position, expected.position, 3, n), tolerance.position);
  EXPECT_LT(worstError(out.clip, expected.clip, 4, n), tolerance.clip);
  EXPECT_LT(worstError(out.normal, expected.normal, 3, n), tolerance.normal);
  EXPECT_LT(worstError(out.texcoord, expected.texcoord, 2, n), tolerance.texcoord);
  EXPECT_LT(worstError(out.tangent, expected.tangent, 4, n), tolerance.tangent);
  EXPECT_LT(worstError(out.bitangent, expected.bitangent, 3, n), tolerance.bitangent);

  // The morph target and the influences past the 4th move the result: without them the
  // reference differs by far more than the tolerance.
  const auto differs = [&](SceneDesc changed, const InputStreams& changed_in,
                           const std::vector<float>& weights) {
    meshdata::Workload copy = w;
    copy.scene = changed;
    copy.morph_weights = weights;
    const auto f = reference::prepareFrame<double>(changed, copy.frame());
    reference::OutputBuffers<double> other;
    other.allocate(changed, n);
    reference::run<double>(changed, f, changed_in, 0, n, other.arrays());
    double worst = 0.0;
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::fabs(other.position[c][i] - expected.position[c][i]));
    return worst;
  };
  EXPECT_GT(differs(w.scene, in, std::vector<float>(w.morph_weights.size(), 0.0f)), 1e-2);
  SceneDesc four = w.scene;
  four.influences = 4;
  InputStreams four_in = in;
  for (uint32_t j = 4; j < kMaxInfluences; ++j) {
    four_in.bone_index_u8[j] = {};
    four_in.bone_index_u16[j] = {};
    four_in.weight[j] = {};
  }
  EXPECT_GT(differs(four, four_in, w.morph_weights), 1e-2);
}

INSTANTIATE_TEST_SUITE_P(Isas, CharacterOnIsa,
                         ::testing::Values(Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512),
                         [](const ::testing::TestParamInfo<Isa>& param) {
                           std::string name = isaName(param.param);
                           name.erase(std::remove(name.begin(), name.end(), '.'), name.end());
                           return name;
                         });

}  // namespace
}  // namespace vertexpipe::io
