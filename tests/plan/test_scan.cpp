// SPDX-License-Identifier: MIT
// scanSkinning(): counts out-of-range indices, negative and non-finite weights and bad sums,
// remembers the first bad vertex, and checks its streams as bind() does.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "plan_test_util.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

using plantest::MeshBuffers;

SceneDesc skinScene(uint32_t influences, IndexType type, WeightMode mode, uint32_t bones) {
  SceneDesc s;
  s.influences = influences;
  s.index_type = type;
  s.weight_mode = mode;
  s.bone_count = bones;
  return s;
}

SkinningReport scan(const MeshBuffers& mesh, float tolerance = 1e-3f) {
  SkinningReport r;
  const Status s = scanSkinning(mesh.scene, mesh.in(), mesh.n, &r, tolerance);
  EXPECT_TRUE(s.ok()) << s.field << ": " << s.message;
  return r;
}

TEST(ScanSkinning, CleanMesh) {
  for (WeightMode mode : {WeightMode::kExplicit, WeightMode::kImplicitLast}) {
    MeshBuffers mesh(skinScene(4, IndexType::kU8, mode, 16), 200);
    const SkinningReport r = scan(mesh);
    EXPECT_TRUE(r.clean());
    EXPECT_EQ(r.vertices, 200u);
    EXPECT_EQ(r.first_bad_vertex, SIZE_MAX);
  }
}

TEST(ScanSkinning, OutOfRangeIndices) {
  MeshBuffers mesh(skinScene(2, IndexType::kU8, WeightMode::kExplicit, 4), 50);
  mesh.index_u8[1][17] = 4;
  mesh.index_u8[0][30] = 255;
  mesh.index_u8[1][30] = 3;  // the last valid bone
  SkinningReport r = scan(mesh);
  EXPECT_EQ(r.out_of_range_indices, 2u);
  EXPECT_EQ(r.first_bad_vertex, 17u);
  EXPECT_FALSE(r.clean());

  MeshBuffers wide(skinScene(3, IndexType::kU16, WeightMode::kExplicit, 1000), 50);
  wide.index_u16[2][5] = 1000;
  wide.index_u16[0][6] = 65535;
  wide.index_u16[1][6] = 999;
  r = scan(wide);
  EXPECT_EQ(r.out_of_range_indices, 2u);
  EXPECT_EQ(r.first_bad_vertex, 5u);
}

TEST(ScanSkinning, WeightProblemsExplicit) {
  MeshBuffers mesh(skinScene(3, IndexType::kU8, WeightMode::kExplicit, 8), 40);
  for (size_t v = 0; v < mesh.n; ++v) {
    mesh.weight[0][v] = 0.5f;
    mesh.weight[1][v] = 0.25f;
    mesh.weight[2][v] = 0.25f;
  }
  mesh.weight[1][9] = -0.25f;  // negative, and the sum is now 0.5
  mesh.weight[2][11] = std::numeric_limits<float>::quiet_NaN();
  mesh.weight[0][12] = std::numeric_limits<float>::infinity();
  mesh.weight[0][20] = 0.7f;     // sum 1.2: extrapolates, never renormalised by the kernels
  mesh.weight[0][21] = 0.5005f;  // within the default tolerance
  const SkinningReport r = scan(mesh);
  EXPECT_EQ(r.negative_weights, 1u);
  EXPECT_EQ(r.non_finite_weights, 2u);
  EXPECT_EQ(r.bad_weight_sums, 2u);  // vertices 9 and 20; non-finite sums are counted once above
  EXPECT_EQ(r.first_bad_vertex, 9u);
  EXPECT_EQ(scan(mesh, 1e-4f).bad_weight_sums, 3u);  // vertex 21 too
}

// Eight influences: indices and weights of the second four (glTF's JOINTS_1/WEIGHTS_1) count
// like the first, and the implied eighth weight is 1 minus the seven stored.
TEST(ScanSkinning, EightInfluences) {
  for (WeightMode mode : {WeightMode::kExplicit, WeightMode::kImplicitLast}) {
    MeshBuffers mesh(skinScene(8, IndexType::kU16, mode, 300), 30);
    const uint32_t stored = mode == WeightMode::kImplicitLast ? 7 : 8;
    for (size_t v = 0; v < mesh.n; ++v) {
      for (uint32_t j = 0; j < stored; ++j) mesh.weight[j][v] = 0.125f;
    }
    EXPECT_TRUE(scan(mesh).clean());
    mesh.index_u16[7][4] = 300;    // the eighth index, out of range
    mesh.index_u16[5][4] = 65535;  // and the sixth
    mesh.weight[6][7] = -0.125f;   // a negative seventh weight
    mesh.weight[5][9] = 0.375f;    // sum 1.25 explicit; implied eighth -0.125
    const SkinningReport r = scan(mesh);
    EXPECT_EQ(r.out_of_range_indices, 2u);
    EXPECT_EQ(r.first_bad_vertex, 4u);
    if (mode == WeightMode::kExplicit) {
      EXPECT_EQ(r.negative_weights, 1u);
      EXPECT_EQ(r.bad_weight_sums, 2u);  // vertex 7 sums to 0.75, vertex 9 to 1.25
    } else {
      EXPECT_EQ(r.negative_weights, 2u);  // the stored seventh, and the implied eighth of 9
      EXPECT_EQ(r.bad_weight_sums, 0u);   // vertex 7's implied eighth is 0.375: fine
    }
  }
}

TEST(ScanSkinning, WeightProblemsImplicitLast) {
  MeshBuffers mesh(skinScene(3, IndexType::kU8, WeightMode::kImplicitLast, 8), 40);
  for (size_t v = 0; v < mesh.n; ++v) {
    mesh.weight[0][v] = 0.5f;
    mesh.weight[1][v] = 0.25f;
  }
  mesh.weight[0][3] = 0.9f;   // implied last weight 1 - 1.15 < 0
  mesh.weight[1][4] = -0.1f;  // stored negative, implied 0.6 fine
  mesh.weight[0][5] = 3e38f;  // 3e38 + 3e38 overflows: the implied weight is -Inf
  mesh.weight[1][5] = 3e38f;
  const SkinningReport r = scan(mesh);
  EXPECT_EQ(r.negative_weights, 2u);
  EXPECT_EQ(r.non_finite_weights, 1u);
  EXPECT_EQ(r.bad_weight_sums, 0u);  // sums are checked in explicit mode only
  EXPECT_EQ(r.first_bad_vertex, 3u);
}

TEST(ScanSkinning, NoSkinning) {
  MeshBuffers mesh(SceneDesc{}, 10);
  const SkinningReport r = scan(mesh);
  EXPECT_TRUE(r.clean());
  EXPECT_EQ(r.vertices, 10u);
}

TEST(ScanSkinning, BadArgumentsLeaveTheReport) {
  MeshBuffers mesh(skinScene(2, IndexType::kU8, WeightMode::kExplicit, 4), 10);
  SkinningReport r;
  r.vertices = 777;
  {
    InputStreams in = mesh.in();
    in.weight[1] = {};
    const Status s = scanSkinning(mesh.scene, in, mesh.n, &r);
    EXPECT_EQ(s.code, ErrorCode::kNullStream);
    EXPECT_STREQ(s.field, "in.weight[1]");
  }
  {
    InputStreams in = mesh.in();
    in.bone_index_u8[0].size = 9;
    EXPECT_EQ(scanSkinning(mesh.scene, in, mesh.n, &r).code, ErrorCode::kShortStream);
  }
  {
    SceneDesc bad = mesh.scene;
    bad.bone_count = 0;
    const Status s = scanSkinning(bad, mesh.in(), mesh.n, &r);
    EXPECT_EQ(s.code, ErrorCode::kInvalidScene);
    EXPECT_STREQ(s.field, "scene.bone_count");
  }
  {
    const Status s = scanSkinning(mesh.scene, mesh.in(), mesh.n, &r, std::nanf(""));
    EXPECT_STREQ(s.field, "sum_tolerance");
    EXPECT_STREQ(scanSkinning(mesh.scene, mesh.in(), mesh.n, &r, -1.0f).field, "sum_tolerance");
  }
  EXPECT_EQ(r.vertices, 777u);
  EXPECT_FALSE(scanSkinning(mesh.scene, mesh.in(), mesh.n, nullptr).ok());
}

}  // namespace
}  // namespace vertexpipe
