// SPDX-License-Identifier: MIT
// Plan::create() validation, one scope per bad SceneDesc field (ozz's JobValidity style). Each
// failure must name the field and leave the output plan untouched.
#include <gtest/gtest.h>

#include <string>

#include "plan_test_util.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

PlanOptions scalarOptions() {
  PlanOptions o;
  o.isa = Isa::kScalar;  // validation does not depend on the ISA; keep it off the environment
  return o;
}

// create() must fail with `code` naming `field`, and leave a plan it was given as it was.
void expectRejected(const SceneDesc& scene, ErrorCode code, const std::string& field) {
  Plan plan;
  const Status s = Plan::create(scene, scalarOptions(), &plan);
  EXPECT_EQ(s.code, code) << errorCodeName(s.code) << " " << s.field << ": " << s.message;
  EXPECT_EQ(std::string(s.field), field) << s.message;
  EXPECT_FALSE(plan.valid());
  EXPECT_STREQ(plan.describe(), "");
}

void expectAccepted(const SceneDesc& scene) {
  Plan plan;
  const Status s = Plan::create(scene, scalarOptions(), &plan);
  EXPECT_TRUE(s.ok()) << s.field << ": " << s.message;
  EXPECT_TRUE(plan.valid());
}

SceneDesc skinned(uint32_t influences, IndexType type, uint32_t bones) {
  SceneDesc s;
  s.influences = influences;
  s.index_type = type;
  s.bone_count = bones;
  return s;
}

SceneDesc withTexgen(TexGen texgen) {
  SceneDesc s;
  s.texgen = texgen;
  s.outputs = kOutputPosition | kOutputTexcoord;
  return s;
}

TEST(SceneValidity, DefaultSceneIsValid) { expectAccepted(SceneDesc{}); }

TEST(SceneValidity, Influences) {
  { expectRejected(skinned(9, IndexType::kU8, 4), ErrorCode::kInvalidScene, "scene.influences"); }
  {
    SceneDesc s = skinned(1, IndexType::kU8, 4);
    s.influences = 0xFFFFFFFFu;
    expectRejected(s, ErrorCode::kInvalidScene, "scene.influences");
  }
  for (uint32_t k = 1; k <= kMaxInfluences; ++k) {
    expectAccepted(skinned(k, IndexType::kU8, 4));
    SceneDesc implicit_last = skinned(k, IndexType::kU16, 300);
    implicit_last.weight_mode = WeightMode::kImplicitLast;
    expectAccepted(implicit_last);
  }
}

TEST(SceneValidity, WeightMode) {
  {
    SceneDesc s = skinned(2, IndexType::kU8, 4);
    s.weight_mode = static_cast<WeightMode>(2);
    expectRejected(s, ErrorCode::kInvalidScene, "scene.weight_mode");
  }
  {
    SceneDesc s = skinned(1, IndexType::kU8, 4);  // implicit last with one influence: w0 = 1
    s.weight_mode = WeightMode::kImplicitLast;
    expectAccepted(s);
  }
}

TEST(SceneValidity, IndexType) {
  SceneDesc s = skinned(2, IndexType::kU8, 4);
  s.index_type = static_cast<IndexType>(2);
  expectRejected(s, ErrorCode::kInvalidScene, "scene.index_type");
}

TEST(SceneValidity, BoneCount) {
  { expectRejected(skinned(2, IndexType::kU8, 0), ErrorCode::kInvalidScene, "scene.bone_count"); }
  { expectRejected(skinned(2, IndexType::kU8, 257), ErrorCode::kInvalidScene, "scene.bone_count"); }
  { expectAccepted(skinned(2, IndexType::kU8, 256)); }
  { expectRejected(skinned(2, IndexType::kU16, 0), ErrorCode::kInvalidScene, "scene.bone_count"); }
  {
    expectRejected(skinned(2, IndexType::kU16, 65537), ErrorCode::kInvalidScene,
                   "scene.bone_count");
  }
  { expectAccepted(skinned(2, IndexType::kU16, 65536)); }
  { expectRejected(skinned(0, IndexType::kU8, 3), ErrorCode::kInvalidScene, "scene.bone_count"); }
  {
    Plan plan;
    const Status s = Plan::create(skinned(2, IndexType::kU8, 300), scalarOptions(), &plan);
    EXPECT_EQ(s.value, 300u);  // the bad count travels with the error
  }
}

TEST(SceneValidity, NormalMatrix) {
  SceneDesc s;
  s.outputs = kOutputNormal;
  s.normal_matrix = static_cast<NormalMatrixMode>(7);
  expectRejected(s, ErrorCode::kInvalidScene, "scene.normal_matrix");
}

TEST(SceneValidity, Texgen) {
  { expectRejected(withTexgen(static_cast<TexGen>(6)), ErrorCode::kInvalidScene, "scene.texgen"); }
  {
    SceneDesc s;
    s.outputs = kOutputPosition | kOutputTexcoord;  // a texcoord output with nothing to generate
    expectRejected(s, ErrorCode::kInvalidScene, "scene.texgen");
  }
  {
    SceneDesc s;
    s.texgen = TexGen::kSphereMap;  // generated but never written: a forgotten output bit
    expectRejected(s, ErrorCode::kInvalidScene, "scene.outputs");
  }
  for (TexGen t : {TexGen::kPassThrough, TexGen::kCameraSpaceNormal, TexGen::kCameraSpacePosition,
                   TexGen::kReflection, TexGen::kSphereMap}) {
    expectAccepted(withTexgen(t));
  }
}

TEST(SceneValidity, Viewer) {
  SceneDesc s = withTexgen(TexGen::kReflection);
  s.viewer = static_cast<Viewer>(2);
  expectRejected(s, ErrorCode::kInvalidScene, "scene.viewer");
}

TEST(SceneValidity, Handedness) {
  SceneDesc s = withTexgen(TexGen::kSphereMap);
  s.handedness = static_cast<Handedness>(2);
  expectRejected(s, ErrorCode::kInvalidScene, "scene.handedness");
}

TEST(SceneValidity, TexcoordCount) {
  for (uint32_t bad : {0u, 1u, 5u, 100u}) {
    SceneDesc s = withTexgen(TexGen::kCameraSpacePosition);
    s.texcoord_count = bad;
    expectRejected(s, ErrorCode::kInvalidScene, "scene.texcoord_count");
  }
  for (uint32_t good : {2u, 3u, 4u}) {
    SceneDesc s = withTexgen(TexGen::kCameraSpacePosition);
    s.texcoord_count = good;
    expectAccepted(s);
  }
}

TEST(SceneValidity, Projected) {
  {
    SceneDesc s;
    s.projected = true;  // nothing to project
    expectRejected(s, ErrorCode::kInvalidScene, "scene.projected");
  }
  {
    SceneDesc s = withTexgen(TexGen::kCameraSpacePosition);
    s.projected = true;
    expectAccepted(s);
  }
}

TEST(SceneValidity, DividePerVertex) {
  {
    SceneDesc s = withTexgen(TexGen::kCameraSpacePosition);
    s.divide_per_vertex = true;  // without projected
    expectRejected(s, ErrorCode::kInvalidScene, "scene.divide_per_vertex");
  }
  {
    SceneDesc s = withTexgen(TexGen::kCameraSpacePosition);
    s.projected = true;
    s.divide_per_vertex = true;
    expectAccepted(s);
  }
}

TEST(SceneValidity, Outputs) {
  {
    SceneDesc s;
    s.outputs = 0;
    expectRejected(s, ErrorCode::kInvalidScene, "scene.outputs");
  }
  {
    SceneDesc s;
    s.outputs = kOutputPosition | (1u << 6);
    expectRejected(s, ErrorCode::kInvalidScene, "scene.outputs");
  }
  for (uint32_t o : {uint32_t{kOutputPosition}, uint32_t{kOutputClip}, uint32_t{kOutputNormal},
                     uint32_t{kOutputClip | kOutputNormal}}) {
    SceneDesc s;
    s.outputs = o;
    expectAccepted(s);
  }
}

TEST(SceneValidity, Precision) {
  SceneDesc s;
  s.precision = static_cast<Precision>(4);
  expectRejected(s, ErrorCode::kInvalidScene, "scene.precision");
}

TEST(SceneValidity, Bounds) {
  SceneDesc s;
  s.bounds = BoundsSpace::kCamera;
  expectAccepted(s);
  // Bounds need no position output: the transform still computes P_c for the stage.
  s.outputs = kOutputClip;
  expectAccepted(s);
  for (unsigned value : {2u, 3u, 255u}) {
    s.bounds = static_cast<BoundsSpace>(value);
    expectRejected(s, ErrorCode::kInvalidScene, "scene.bounds");
  }
}

TEST(SceneValidity, Tangents) {
  for (uint32_t o : {uint32_t{kOutputTangent}, uint32_t{kOutputBitangent},
                     uint32_t{kOutputPosition | kOutputTangent | kOutputBitangent}}) {
    for (bool orthogonalize : {false, true}) {
      SceneDesc s;
      s.outputs = o;
      s.orthogonalize_tangent = orthogonalize;
      expectAccepted(s);
    }
  }
  {
    // Gram-Schmidt whose result nothing writes: a forgotten output bit.
    SceneDesc s;
    s.orthogonalize_tangent = true;
    expectRejected(s, ErrorCode::kInvalidScene, "scene.orthogonalize_tangent");
  }
  {
    // normalize_tangent is on by default: ignored without tangents, like the viewer without a
    // reflection.
    SceneDesc s;
    s.normalize_tangent = false;
    expectAccepted(s);
  }
  for (unsigned value : {2u, 255u}) {
    SceneDesc s;
    s.outputs = kOutputTangent;
    s.tangent_sign = static_cast<TangentSign>(value);
    expectRejected(s, ErrorCode::kInvalidScene, "scene.tangent_sign");
  }
}

TEST(SceneValidity, IrrelevantFieldsAreIgnored) {
  // normalize without normals, the viewer without reflection, the normal-matrix mode without
  // normals: legal and harmless, so the defaults of an unused stage never fail a scene.
  SceneDesc s;
  s.normalize = true;
  s.viewer = Viewer::kOrthogonal;
  s.normal_matrix = NormalMatrixMode::kBoneMatrix;
  s.handedness = Handedness::kRight;
  expectAccepted(s);
}

TEST(SceneValidity, NullPlanPointer) {
  const Status s = Plan::create(SceneDesc{}, scalarOptions(), nullptr);
  EXPECT_FALSE(s.ok());
  EXPECT_STREQ(s.field, "out");
}

TEST(SceneValidity, FailedCreateKeepsTheExistingPlan) {
  Plan plan;
  ASSERT_TRUE(Plan::create(SceneDesc{}, scalarOptions(), &plan));
  const std::string before = plan.describe();
  SceneDesc bad;
  bad.influences = 9;
  EXPECT_FALSE(Plan::create(bad, scalarOptions(), &plan));
  EXPECT_TRUE(plan.valid());
  EXPECT_EQ(before, plan.describe());
}

TEST(SceneValidity, UnknownIsaOption) {
  PlanOptions o;
  o.isa = static_cast<Isa>(9);
  Plan plan;
  const Status s = Plan::create(SceneDesc{}, o, &plan);
  EXPECT_EQ(s.code, ErrorCode::kIsaUnavailable);
  EXPECT_STREQ(s.field, "options.isa");
  EXPECT_FALSE(plan.valid());
}

}  // namespace
}  // namespace vertexpipe
