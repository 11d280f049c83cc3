// SPDX-License-Identifier: MIT
// Morph targets at the API: the SceneDesc fields (create), the weights (prepare), and the
// target streams (bind), one scope per bad field; every failure names the field and, for a
// target's stream, carries the target number as its value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "plan_test_util.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

constexpr size_t kVertices = 40;
constexpr uint32_t kTargets = 3;

PlanOptions scalarOptions() {
  PlanOptions o;
  o.isa = Isa::kScalar;
  return o;
}

SceneDesc morphScene(MorphForm form) {
  SceneDesc s;
  s.outputs = kOutputPosition | kOutputNormal;
  s.morph.targets = kTargets;
  s.morph.form = form;
  s.morph.normals = true;
  return s;
}

// The same with tangents, the targets carrying tangent deltas too.
SceneDesc tangentScene(MorphForm form) {
  SceneDesc s = morphScene(form);
  s.outputs |= kOutputTangent;
  s.morph.tangents = true;
  return s;
}

void expectScene(const SceneDesc& scene, ErrorCode code, const std::string& field) {
  Plan plan;
  const Status s = Plan::create(scene, scalarOptions(), &plan);
  EXPECT_EQ(s.code, code) << errorCodeName(s.code) << " " << s.field << ": " << s.message;
  if (code != ErrorCode::kOk) {
    EXPECT_EQ(std::string(s.field), field) << s.message;
  }
}

TEST(MorphValidity, SceneFields) {
  expectScene(morphScene(MorphForm::kDense), ErrorCode::kOk, "");
  expectScene(morphScene(MorphForm::kSparse), ErrorCode::kOk, "");
  {
    SceneDesc s = morphScene(MorphForm::kDense);
    s.morph.targets = kMaxMorphTargets;
    expectScene(s, ErrorCode::kOk, "");
    s.morph.targets = kMaxMorphTargets + 1;
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.targets");
  }
  {
    SceneDesc s = morphScene(MorphForm::kDense);
    s.morph.form = static_cast<MorphForm>(7);
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.form");
  }
  {
    SceneDesc s = morphScene(MorphForm::kDense);
    s.outputs = kOutputPosition;  // no normal computed
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.normals");
  }
  {
    SceneDesc s = morphScene(MorphForm::kDense);
    s.outputs = kOutputNormal;  // no position used
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.positions");
    s.morph.positions = false;
    expectScene(s, ErrorCode::kOk, "");
    s.morph.normals = false;
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.positions");
  }
  {
    SceneDesc s = morphScene(MorphForm::kDense);
    s.morph.normals = false;
    s.morph.renormalize = true;
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.renormalize");
  }
  {
    SceneDesc s;
    s.morph.normals = true;
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.normals");
    s.morph.normals = false;
    s.morph.renormalize = true;
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.renormalize");
    s.morph.renormalize = false;
    s.morph.tangents = true;
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.tangents");
    s.morph.tangents = false;
    s.morph.form = MorphForm::kSparse;
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.form");
  }
  {
    SceneDesc s = tangentScene(MorphForm::kSparse);
    expectScene(s, ErrorCode::kOk, "");
    s.outputs = kOutputPosition | kOutputNormal | kOutputBitangent;  // the bitangent reads T
    expectScene(s, ErrorCode::kOk, "");
    s.outputs = kOutputPosition | kOutputNormal;  // no tangent computed
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.tangents");
  }
  {
    // Tangent deltas alone, renormalized: the renormalization needs normal or tangent deltas.
    SceneDesc s = tangentScene(MorphForm::kDense);
    s.morph.positions = false;
    s.morph.normals = false;
    s.morph.renormalize = true;
    expectScene(s, ErrorCode::kOk, "");
    s.morph.tangents = false;
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.renormalize");
    s.morph.renormalize = false;
    expectScene(s, ErrorCode::kInvalidScene, "scene.morph.positions");
  }
}

TEST(MorphValidity, RequiredStreamsAndTheirNames) {
  const StreamSet dense = requiredStreams(morphScene(MorphForm::kDense));
  EXPECT_FALSE(dense.in.morph_index);
  const StreamSet sparse = requiredStreams(morphScene(MorphForm::kSparse));
  EXPECT_TRUE(sparse.in.morph_index);
  const StreamSet tangents = requiredStreams(tangentScene(MorphForm::kSparse));
  for (int c = 0; c < 3; ++c) {
    EXPECT_TRUE(dense.in.morph_position[c] && dense.in.morph_normal[c]);
    EXPECT_FALSE(dense.in.morph_tangent[c]);
    EXPECT_TRUE(tangents.in.morph_tangent[c]);
  }
  const StreamSet none = requiredStreams(SceneDesc{});
  EXPECT_FALSE(none.in.morph_index || none.in.morph_position[0] || none.in.morph_normal[0] ||
               none.in.morph_tangent[0]);
  const char* names[64];
  const size_t n = streamNames(tangents, names, 64);
  std::vector<std::string> listed(names, names + n);
  for (const char* want : {"in.morph_targets[k].index", "in.morph_targets[k].position[2]",
                           "in.morph_targets[k].normal[0]", "in.morph_targets[k].tangent[1]"}) {
    EXPECT_NE(std::find(listed.begin(), listed.end(), want), listed.end()) << want;
  }
}

// A mesh's streams and three targets' deltas (sparse: every other vertex, so the indices are
// strictly increasing); tangent deltas where the scene morphs tangents.
struct MorphBuffers {
  explicit MorphBuffers(const SceneDesc& s) : scene(s), mesh(s, kVertices) {
    const bool sparse = s.morph.form == MorphForm::kSparse;
    targets.resize(kTargets);
    deltas.resize(kTargets);
    indices.resize(kTargets);
    for (uint32_t k = 0; k < kTargets; ++k) {
      const size_t entries = sparse ? kVertices / 2 : kVertices;
      for (size_t e = 0; e < entries; ++e) indices[k].push_back(static_cast<uint32_t>(2 * e));
      deltas[k].assign(9 * entries, 0.01f * static_cast<float>(k + 1));
      for (int c = 0; c < 3; ++c) {
        targets[k].position[c] = {deltas[k].data() + c * entries, entries};
        targets[k].normal[c] = {deltas[k].data() + (3 + c) * entries, entries};
        if (s.morph.tangents)
          targets[k].tangent[c] = {deltas[k].data() + (6 + c) * entries, entries};
      }
      if (sparse) targets[k].index = {indices[k].data(), entries};
    }
  }
  InputStreams in() const {
    InputStreams in = mesh.in();
    in.morph_targets = targets.data();
    in.morph_target_count = targets.size();
    return in;
  }
  Status bind(const InputStreams& in, Binding* binding = nullptr) {
    Plan plan;
    const Status s = Plan::create(scene, scalarOptions(), &plan);
    if (!s) return s;
    Binding local;
    return plan.bind(in, mesh.out(), kVertices, binding != nullptr ? binding : &local);
  }

  SceneDesc scene;
  plantest::MeshBuffers mesh;
  std::vector<MorphTarget> targets;
  std::vector<std::vector<float>> deltas;
  std::vector<std::vector<uint32_t>> indices;
};

void expectStatus(const Status& s, ErrorCode code, const std::string& field, uint64_t value) {
  EXPECT_EQ(s.code, code) << errorCodeName(s.code) << " " << s.field << ": " << s.message;
  EXPECT_EQ(std::string(s.field), field) << s.message;
  EXPECT_EQ(s.value, value) << s.field;
}

TEST(MorphValidity, TargetArray) {
  for (MorphForm form : {MorphForm::kDense, MorphForm::kSparse}) {
    MorphBuffers b(morphScene(form));
    EXPECT_TRUE(b.bind(b.in()).ok());
    {
      InputStreams in = b.in();
      in.morph_targets = nullptr;
      expectStatus(b.bind(in), ErrorCode::kNullStream, "in.morph_targets", 0);
    }
    {
      InputStreams in = b.in();
      in.morph_target_count = kTargets - 1;
      expectStatus(b.bind(in), ErrorCode::kShortStream, "in.morph_target_count", kTargets - 1);
      in.morph_target_count = kTargets + 1;
      expectStatus(b.bind(in), ErrorCode::kUnexpectedStream, "in.morph_target_count", kTargets + 1);
    }
  }
  // Targets given to a scene without them.
  SceneDesc plain;
  plain.outputs = kOutputPosition | kOutputNormal;
  MorphBuffers b(morphScene(MorphForm::kDense));
  b.scene = plain;
  InputStreams in = b.in();
  expectStatus(b.bind(in), ErrorCode::kUnexpectedStream, "in.morph_targets", kTargets);
}

TEST(MorphValidity, TargetStreams) {
  for (MorphForm form : {MorphForm::kDense, MorphForm::kSparse}) {
    const bool sparse = form == MorphForm::kSparse;
    MorphBuffers b(morphScene(form));
    {
      MorphBuffers m(morphScene(form));
      m.targets[1].normal[2].data = nullptr;
      expectStatus(m.bind(m.in()), ErrorCode::kNullStream, "in.morph_targets[k].normal[2]", 1);
    }
    {
      MorphBuffers m(morphScene(form));
      m.targets[2].position[0].size -= 1;
      expectStatus(m.bind(m.in()), ErrorCode::kShortStream, "in.morph_targets[k].position[0]", 2);
    }
    {
      MorphBuffers m(morphScene(form));
      m.targets[0].position[1].stride = 8;
      expectStatus(m.bind(m.in()), ErrorCode::kInvalidStride, "in.morph_targets[k].position[1]", 0);
    }
    {
      // Normal deltas for targets of a scene that morphs positions only.
      SceneDesc s = morphScene(form);
      s.morph.normals = false;
      MorphBuffers m(s);
      expectStatus(m.bind(m.in()), ErrorCode::kUnexpectedStream, "in.morph_targets[k].normal[0]",
                   0);
    }
    {
      MorphBuffers m(tangentScene(form));
      EXPECT_TRUE(m.bind(m.in()).ok());
      m.targets[2].tangent[2].data = nullptr;
      expectStatus(m.bind(m.in()), ErrorCode::kNullStream, "in.morph_targets[k].tangent[2]", 2);
    }
    {
      MorphBuffers m(tangentScene(form));
      m.targets[0].tangent[1].size -= 1;
      expectStatus(m.bind(m.in()), ErrorCode::kShortStream, "in.morph_targets[k].tangent[1]", 0);
    }
    {
      MorphBuffers m(tangentScene(form));
      m.targets[1].tangent[0].stride = 12;
      expectStatus(m.bind(m.in()), ErrorCode::kInvalidStride, "in.morph_targets[k].tangent[0]", 1);
    }
    {
      // Tangent deltas for targets of a scene with tangents that it does not morph.
      SceneDesc s = tangentScene(form);
      s.morph.tangents = false;
      MorphBuffers m(s);
      m.targets[1].tangent[0] = m.targets[1].normal[0];
      expectStatus(m.bind(m.in()), ErrorCode::kUnexpectedStream, "in.morph_targets[k].tangent[0]",
                   1);
    }
    if (!sparse) {
      MorphBuffers m(morphScene(form));
      m.targets[1].index = {m.indices[1].data(), m.indices[1].size()};
      expectStatus(m.bind(m.in()), ErrorCode::kUnexpectedStream, "in.morph_targets[k].index", 1);
      continue;
    }
    {
      MorphBuffers m(morphScene(form));
      m.targets[1].index = {};
      // Without an index the target has no entries: its deltas (given) are then extra bytes
      // that the scene never reads, which bind() accepts; an empty target is fine too.
      EXPECT_TRUE(m.bind(m.in()).ok());
      for (int c = 0; c < 3; ++c) m.targets[1].position[c] = m.targets[1].normal[c] = {};
      EXPECT_TRUE(m.bind(m.in()).ok());
    }
    {
      MorphBuffers m(morphScene(form));
      m.indices[2].back() = kVertices;
      expectStatus(m.bind(m.in()), ErrorCode::kInvalidIndex, "in.morph_targets[k].index", 2);
    }
    {
      MorphBuffers m(morphScene(form));
      m.indices[0][5] = m.indices[0][4];
      expectStatus(m.bind(m.in()), ErrorCode::kInvalidIndex, "in.morph_targets[k].index", 0);
      m.indices[0][5] = m.indices[0][4] - 1;
      expectStatus(m.bind(m.in()), ErrorCode::kInvalidIndex, "in.morph_targets[k].index", 0);
    }
    (void)b;
  }
}

TEST(MorphValidity, OutputsMayNotOverlapTargets) {
  MorphBuffers b(morphScene(MorphForm::kDense));
  Plan plan;
  ASSERT_TRUE(Plan::create(b.scene, scalarOptions(), &plan).ok());
  OutputStreams out = b.mesh.out();
  // The normal output written over target 1's position deltas.
  out.normal[1] = {const_cast<float*>(b.targets[1].position[0].data), kVertices};
  Binding binding;
  expectStatus(plan.bind(b.in(), out, kVertices, &binding), ErrorCode::kAliasing, "out.normal[1]",
               1);
  // The tangent output written over target 2's tangent deltas.
  MorphBuffers t(tangentScene(MorphForm::kSparse));
  ASSERT_TRUE(Plan::create(t.scene, scalarOptions(), &plan).ok());
  out = t.mesh.out();
  out.tangent[3] = {const_cast<float*>(t.targets[2].tangent[1].data), kVertices};
  const Status s = plan.bind(t.in(), out, kVertices, &binding);
  EXPECT_EQ(s.code, ErrorCode::kAliasing) << s.field << ": " << s.message;
  EXPECT_STREQ(s.message, "overlaps in.morph_targets[k].tangent[1]");
}

TEST(MorphValidity, Weights) {
  const SceneDesc scene = morphScene(MorphForm::kDense);
  Plan plan;
  ASSERT_TRUE(Plan::create(scene, scalarOptions(), &plan).ok());
  const std::vector<glm::mat4> bones;
  FrameConstants frame = plantest::makeFrame(scene, bones);
  float weights[kTargets] = {0.5f, 0.0f, -1.0f};
  Pose pose;
  auto expectFrame = [&](ErrorCode code, const std::string& field, uint64_t value) {
    const Status s = plan.prepare(frame, &pose);
    EXPECT_EQ(s.code, code) << errorCodeName(s.code) << " " << s.field << ": " << s.message;
    if (code != ErrorCode::kOk) {
      EXPECT_EQ(std::string(s.field), field) << s.message;
      EXPECT_EQ(s.value, value);
    }
  };
  expectFrame(ErrorCode::kInvalidFrame, "frame.morph_weights", 0);
  frame.morph_weights = weights;
  expectFrame(ErrorCode::kInvalidFrame, "frame.morph_weight_count", 0);
  frame.morph_weight_count = kTargets + 1;
  expectFrame(ErrorCode::kInvalidFrame, "frame.morph_weight_count", kTargets + 1);
  frame.morph_weight_count = kTargets;
  expectFrame(ErrorCode::kOk, "", 0);
  weights[2] = std::numeric_limits<float>::quiet_NaN();
  expectFrame(ErrorCode::kInvalidFrame, "frame.morph_weights", 2);
  weights[2] = 0.0f;
  weights[1] = -std::numeric_limits<float>::infinity();
  expectFrame(ErrorCode::kInvalidFrame, "frame.morph_weights", 1);

  // Weights for a scene without targets.
  SceneDesc plain;
  Plan without;
  ASSERT_TRUE(Plan::create(plain, scalarOptions(), &without).ok());
  FrameConstants f = plantest::makeFrame(plain, bones);
  f.morph_weight_count = 1;
  EXPECT_EQ(without.prepare(f, &pose).code, ErrorCode::kInvalidFrame);
}

TEST(MorphValidity, PosesDoNotCrossMorphTargetCounts) {
  const SceneDesc three = morphScene(MorphForm::kDense);
  SceneDesc two = three;
  two.morph.targets = 2;
  Plan plan_three, plan_two;
  ASSERT_TRUE(Plan::create(three, scalarOptions(), &plan_three).ok());
  ASSERT_TRUE(Plan::create(two, scalarOptions(), &plan_two).ok());
  const std::vector<glm::mat4> bones;
  FrameConstants frame = plantest::makeFrame(two, bones);
  const float weights[2] = {0.25f, 0.5f};
  frame.morph_weights = weights;
  frame.morph_weight_count = 2;
  Pose pose;
  ASSERT_TRUE(plan_two.prepare(frame, &pose).ok());
  MorphBuffers b(three);
  Binding binding;
  ASSERT_TRUE(plan_three.bind(b.in(), b.mesh.out(), kVertices, &binding).ok());
  const Status s = plan_three.run(pose, binding, 0, kVertices);
  EXPECT_EQ(s.code, ErrorCode::kInvalidFrame) << s.message;
  EXPECT_STREQ(s.field, "pose");
}

}  // namespace
}  // namespace vertexpipe
