// SPDX-License-Identifier: MIT
// setFrame() prepares what the kernels read: the view folded into the palette, normal matrices
// (inverse transpose, the bone's own 3x3, the cofactor fallback for singular bones), and the
// projection and texture rows. Checked end to end on every ISA here against values worked out
// by hand, so a row/column mix-up between the plan and the kernels cannot pass.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <glm/ext/matrix_transform.hpp>

#include "plan_test_util.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

constexpr size_t kCopies = 19;  // one vertex repeated: full lane blocks and a tail on every ISA

struct Vertex {
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f, 0.0f, 1.0f};
  uint16_t index[4] = {};
  float weight[4] = {};
};

struct Result {
  glm::vec3 position, normal;
  glm::vec4 clip, texcoord;
};

class FramePreparation : public ::testing::TestWithParam<Isa> {
 protected:
  void SetUp() override {
    if (!isaSupported(GetParam())) {
      GTEST_SKIP() << "SKIPPED " << isaName(GetParam()) << " (not built or not supported)";
    }
  }

  // Runs `scene` on kCopies copies of `v` and returns the first copy's outputs, after checking
  // that every copy got the same.
  Result run(SceneDesc scene, const FrameConstants& frame, const Vertex& v) {
    scene.precision = Precision::kExact;
    PlanOptions options;
    options.isa = GetParam();
    Plan plan;
    Status s = Plan::create(scene, options, &plan);
    EXPECT_TRUE(s.ok()) << s.field << ": " << s.message;
    s = plan.setFrame(frame);
    EXPECT_TRUE(s.ok()) << s.field << ": " << s.message;
    plantest::MeshBuffers mesh(scene, kCopies);
    for (size_t i = 0; i < kCopies; ++i) {
      for (int c = 0; c < 3; ++c) mesh.position[c][i] = v.position[c];
      if (!mesh.normal[0].empty()) {
        for (int c = 0; c < 3; ++c) mesh.normal[c][i] = v.normal[c];
      }
      for (uint32_t j = 0; j < scene.influences; ++j) {
        if (scene.index_type == IndexType::kU8) {
          mesh.index_u8[j][i] = static_cast<uint8_t>(v.index[j]);
        } else {
          mesh.index_u16[j][i] = v.index[j];
        }
        if (!mesh.weight[j].empty()) mesh.weight[j][i] = v.weight[j];
      }
    }
    s = plan.run(mesh.in(), mesh.out(), kCopies);
    EXPECT_TRUE(s.ok()) << s.field << ": " << s.message;
    auto first = [](const std::vector<float>& stream) {
      for (float f : stream) EXPECT_EQ(std::memcmp(&f, &stream[0], sizeof f), 0);
      return stream.empty() ? NAN : stream[0];
    };
    Result r;
    for (int c = 0; c < 3; ++c) r.position[c] = first(mesh.out_position[c]);
    for (int c = 0; c < 3; ++c) r.normal[c] = first(mesh.out_normal[c]);
    for (int c = 0; c < 4; ++c) r.clip[c] = first(mesh.out_clip[c]);
    for (int c = 0; c < 4; ++c) r.texcoord[c] = first(mesh.out_texcoord[c]);
    return r;
  }
};

template <int N>
void expectNear(const glm::vec<N, float>& actual, const glm::vec<N, float>& expected,
                const char* what) {
  for (int c = 0; c < N; ++c) {
    const float tolerance = 2e-6f * std::max(1.0f, std::fabs(expected[c]));
    EXPECT_NEAR(actual[c], expected[c], tolerance) << what << "[" << c << "]";
  }
}

TEST_P(FramePreparation, RigidWorldViewProjectionTexture) {
  SceneDesc scene;
  scene.normalize = false;
  scene.texgen = TexGen::kCameraSpacePosition;
  scene.texcoord_count = 4;
  scene.outputs = kOutputPosition | kOutputClip | kOutputNormal | kOutputTexcoord;
  FrameConstants frame;
  frame.world = glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3)), glm::vec3(2, 1, 1));
  frame.view = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 5));
  frame.projection = glm::mat4(1, 0, 0, 0,  // columns
                               0, 2, 0, 0,  //
                               0.5f, 0.25f, 1, 1, 0, 0, -0.1f, 0);
  frame.texture = glm::mat4(1, 0, 0, 0.5f, 0, 1, 0, 0, 0, 0, 0.5f, 0, 0.25f, 0.5f, 0, 1);
  Vertex v;
  v.position = {1, 1, 1};
  v.normal = {1, 0, 0};
  const Result r = run(scene, frame, v);
  expectNear(r.position, glm::vec3(3, 3, 9), "position");  // W P = (3,3,4), then +5 in z
  expectNear(r.normal, glm::vec3(0.5f, 0, 0), "normal");   // inverse transpose of diag(2,1,1)
  expectNear(r.clip, glm::vec4(7.5f, 8.25f, 8.9f, 9), "clip");
  expectNear(r.texcoord, glm::vec4(3.25f, 3.5f, 4.5f, 2.5f), "texcoord");
}

// Two bones: a translation and a uniform scale by 2, blended 1/4 : 3/4, view moves +10 in z.
struct TwoBones {
  std::vector<glm::mat4> bones{glm::translate(glm::mat4(1.0f), glm::vec3(1, 0, 0)),
                               glm::scale(glm::mat4(1.0f), glm::vec3(2.0f))};
  FrameConstants frame() const {
    FrameConstants f;
    f.bones = bones.data();
    f.bone_count = bones.size();
    f.view = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 10));
    return f;
  }
};

SceneDesc twoBoneScene(WeightMode mode, IndexType type) {
  SceneDesc s;
  s.influences = 2;
  s.weight_mode = mode;
  s.index_type = type;
  s.bone_count = 2;
  s.normalize = false;
  s.outputs = kOutputPosition | kOutputNormal;
  return s;
}

TEST_P(FramePreparation, SkinnedBlendFoldsTheView) {
  const TwoBones bones;
  Vertex v;
  v.position = {1, 2, 3};
  v.normal = {0, 0, 1};
  v.index[0] = 0;
  v.index[1] = 1;
  v.weight[0] = 0.25f;
  v.weight[1] = 0.75f;
  for (WeightMode mode : {WeightMode::kExplicit, WeightMode::kImplicitLast}) {
    for (IndexType type : {IndexType::kU8, IndexType::kU16}) {
      SCOPED_TRACE(std::string(mode == WeightMode::kExplicit ? "explicit " : "implicit ") +
                   (type == IndexType::kU8 ? "u8" : "u16"));
      const Result r = run(twoBoneScene(mode, type), bones.frame(), v);
      // 0.25 * (2,2,3) + 0.75 * (2,4,6) + (0,0,10)
      expectNear(r.position, glm::vec3(2, 3.5f, 15.25f), "position");
      // 0.25 * I N + 0.75 * (I / 2) N
      expectNear(r.normal, glm::vec3(0, 0, 0.625f), "normal");
    }
  }
}

TEST_P(FramePreparation, OutOfRangeIndexClampsToTheLastBone) {
  const TwoBones bones;
  Vertex v;
  v.position = {1, 2, 3};
  v.index[0] = 200;
  v.index[1] = 1;
  v.weight[0] = 0.25f;
  v.weight[1] = 0.75f;
  const Result r = run(twoBoneScene(WeightMode::kExplicit, IndexType::kU8), bones.frame(), v);
  expectNear(r.position, glm::vec3(2, 4, 16), "position");
}

SceneDesc oneBoneNormals(NormalMatrixMode mode, bool normalize) {
  SceneDesc s;
  s.influences = 1;
  s.bone_count = 1;
  s.normal_matrix = mode;
  s.normalize = normalize;
  s.outputs = kOutputNormal;
  return s;
}

TEST_P(FramePreparation, NormalMatrixModes) {
  // Non-uniform scale (2,1,1) after a view turning x into y.
  const std::vector<glm::mat4> bone{glm::scale(glm::mat4(1.0f), glm::vec3(2, 1, 1))};
  FrameConstants frame;
  frame.bones = bone.data();
  frame.bone_count = 1;
  frame.view = glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 0, 1));
  Vertex v;
  v.normal = {1, 0, 0};
  v.weight[0] = 1.0f;
  Result r = run(oneBoneNormals(NormalMatrixMode::kInverseTranspose, false), frame, v);
  expectNear(r.normal, glm::vec3(0, 0.5f, 0), "inverse transpose");
  r = run(oneBoneNormals(NormalMatrixMode::kBoneMatrix, false), frame, v);
  expectNear(r.normal, glm::vec3(0, 2, 0), "bone matrix");
  r = run(oneBoneNormals(NormalMatrixMode::kBoneMatrix, true), frame, v);
  expectNear(r.normal, glm::vec3(0, 1, 0), "bone matrix, normalized");
}

TEST_P(FramePreparation, SingularBoneUsesTheCofactorMatrix) {
  Vertex v;
  v.weight[0] = 1.0f;
  FrameConstants frame;
  frame.bone_count = 1;
  {
    // x scaled to zero: det 0, cofactor diag(1, 0, 0) keeps the x direction.
    const std::vector<glm::mat4> bone{glm::scale(glm::mat4(1.0f), glm::vec3(0, 1, 1))};
    frame.bones = bone.data();
    v.normal = {1, 1, 0};
    const Result r = run(oneBoneNormals(NormalMatrixMode::kInverseTranspose, true), frame, v);
    expectNear(r.normal, glm::vec3(1, 0, 0), "zero scale");
  }
  {
    // det 1e-39 is not zero, but the inverse's 1e39 does not fit in a float: cofactor again,
    // diag(1, 1e-39, 1e-39), where the inverse would have given Inf.
    const std::vector<glm::mat4> bone{glm::scale(glm::mat4(1.0f), glm::vec3(1e-39f, 1, 1))};
    frame.bones = bone.data();
    v.normal = {1, 1, 1};
    const Result r = run(oneBoneNormals(NormalMatrixMode::kInverseTranspose, false), frame, v);
    EXPECT_NEAR(r.normal.x, 1.0f, 1e-6f);
    EXPECT_LT(std::fabs(r.normal.y), 1e-30f);
    EXPECT_LT(std::fabs(r.normal.z), 1e-30f);
  }
}

INSTANTIATE_TEST_SUITE_P(AllIsas, FramePreparation,
                         ::testing::Values(Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512),
                         [](const ::testing::TestParamInfo<Isa>& param_info) {
                           std::string n = isaName(param_info.param);
                           return n == "sse4.1" ? std::string("sse41") : n;
                         });

}  // namespace
}  // namespace vertexpipe
