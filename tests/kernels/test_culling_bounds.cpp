// SPDX-License-Identifier: MIT
// The bounds stage (SceneDesc::bounds) on every ISA: the box a run returns is exactly the
// componentwise minimum and maximum of the positions P_c it computed, over every count of a
// lane tail and a few blocks, ranges, packed and strided streams, with and without a position
// output; NaN components are ignored; runParallel's merged box is one run's box; a zero bound
// is +0; and the Bounds argument is required exactly when the scene asks for it.
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "kernel_test_util.h"
#include "vertexpipe/reference.h"

namespace vertexpipe::kernel_test {
namespace {

constexpr uint32_t kBones = 32;
constexpr uint64_t kSeed = 0xb0c5;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

Plan makePlan(const SceneDesc& scene, Isa isa) {
  PlanOptions options;
  options.isa = isa;
  Plan plan;
  const Status s = Plan::create(scene, options, &plan);
  EXPECT_TRUE(s.ok()) << s.field << ": " << s.message;
  return plan;
}

// The box docs/semantics.md defines, from positions already computed: NaN ignored, zero +0.
Bounds boxOf(const std::vector<float> (&position)[3], size_t first, size_t count) {
  Bounds box;
  for (size_t i = first; i < first + count; ++i) {
    for (int c = 0; c < 3; ++c) {
      const float v = position[c][i];
      if (std::isnan(v)) continue;
      box.min[c] = std::min(box.min[c], v);
      box.max[c] = std::max(box.max[c], v);
    }
  }
  for (int c = 0; c < 3; ++c) {
    if (box.min[c] == 0.0f) box.min[c] = 0.0f;
    if (box.max[c] == 0.0f) box.max[c] = 0.0f;
  }
  return box;
}

// Bit for bit, so that -0 against +0 and NaN fail too.
void expectSameBox(const Bounds& want, const Bounds& got, const std::string& what) {
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(0, std::memcmp(&want.min[c], &got.min[c], sizeof(float)))
        << what << ": min[" << c << "] " << want.min[c] << " vs " << got.min[c];
    EXPECT_EQ(0, std::memcmp(&want.max[c], &got.max[c], sizeof(float)))
        << what << ": max[" << c << "] " << want.max[c] << " vs " << got.max[c];
  }
}

// The scenes: skinned with every shading stage, unskinned transform-only (the path without a
// shading stage), and skinned with clip only (P_c in the block scratch, never written).
std::vector<SceneDesc> boundsScenes() {
  std::vector<SceneDesc> scenes;
  RuntimeSwitches s;
  s.out_clip = true;
  SceneDesc full = makeScene(4, NormalKind::kTransformNormalize, TexGenKind::kSphereLocal,
                             Precision::kRefined, s, kBones);
  scenes.push_back(full);
  s = RuntimeSwitches{};
  scenes.push_back(
      makeScene(0, NormalKind::kNone, TexGenKind::kNone, Precision::kExact, s, kBones));
  s.out_position = false;
  s.out_clip = true;
  s.index_u16 = true;
  scenes.push_back(makeScene(2, NormalKind::kNone, TexGenKind::kNone, Precision::kFast, s, kBones));
  for (SceneDesc& scene : scenes) scene.bounds = BoundsSpace::kCamera;
  return scenes;
}

// P_c of every vertex, from the same scene with position output and no bounds: the transform
// computes P_c the same way whatever else the scene asks.
std::vector<float> (&positionsOf(const SceneDesc& bounded, Isa isa, const TestMesh& mesh,
                                 Outputs* out))[3] {
  SceneDesc scene = bounded;
  scene.bounds = BoundsSpace::kNone;
  scene.outputs |= kOutputPosition;
  runPlan(scene, isa, mesh, out);
  return out->position;
}

// Runs `scene` over [first, first + count) of `mesh` and returns the box.
Bounds runForBox(const SceneDesc& scene, Isa isa, const TestMesh& mesh, size_t first, size_t count,
                 Outputs* out) {
  Plan plan = makePlan(scene, isa);
  out->allocate(scene, mesh.count);
  Binding binding;
  Status s = plan.bind(mesh.streams(scene), out->streams(), mesh.count, &binding);
  EXPECT_TRUE(s.ok()) << s.field << ": " << s.message;
  s = plan.setFrame(mesh.frame(scene));
  EXPECT_TRUE(s.ok()) << s.field << ": " << s.message;
  Bounds box;
  box.min[0] = 12345.0f;  // must be overwritten
  s = plan.run(binding, first, count, &box);
  EXPECT_TRUE(s.ok()) << s.field << ": " << s.message;
  return box;
}

using CullingBounds = PerIsa;

TEST_P(CullingBounds, EveryCountAndRangeGivesTheMinAndMaxOfThePositions) {
  for (const SceneDesc& scene : boundsScenes()) {
    for (size_t count :
         {size_t{0}, size_t{1}, size_t{2}, size_t{3}, size_t{7}, size_t{15}, size_t{16}, size_t{17},
          size_t{31}, size_t{33}, size_t{48}, size_t{49}, size_t{511}, size_t{513}, size_t{1500}}) {
      const TestMesh mesh = makeMesh(count + 5, kBones, false, kSeed + count);
      Outputs reference_run;
      const auto& positions = positionsOf(scene, isa(), mesh, &reference_run);
      for (size_t first : {size_t{0}, size_t{5}}) {
        Outputs out;
        const Bounds box = runForBox(scene, isa(), mesh, first, count, &out);
        const std::string what = std::string(isaName(isa())) + " count " + std::to_string(count) +
                                 " first " + std::to_string(first);
        expectSameBox(boxOf(positions, first, count), box, what);
        EXPECT_EQ(count == 0, box.empty()) << what;
        // Where P_c is an output, the box is that of the very floats written.
        if ((scene.outputs & kOutputPosition) != 0) {
          expectSameBox(boxOf(out.position, first, count), box, what + " (written)");
        }
      }
    }
  }
}

TEST_P(CullingBounds, EveryCountBelowThreeLaneGroups) {
  const SceneDesc scene = boundsScenes()[0];
  for (size_t count = 0; count <= 49; ++count) {
    const TestMesh mesh = makeMesh(count, kBones, false, kSeed ^ count);
    Outputs out;
    const Bounds box = runForBox(scene, isa(), mesh, 0, count, &out);
    expectSameBox(boxOf(out.position, 0, count), box, "count " + std::to_string(count));
  }
}

// Positions interleaved in and out (the format stages' blocks and their tail) give the box of
// the same positions packed.
TEST_P(CullingBounds, StridedStreamsFeedTheStage) {
  for (const SceneDesc& scene : boundsScenes()) {
    const size_t count = 300 + 7;
    const TestMesh mesh = makeMesh(count, kBones, false, kSeed + 1);
    struct InVertex {
      float position[3];
      float pad;
    };
    struct OutVertex {
      float clip[4];
      float position[3];
    };
    std::vector<InVertex> in_vertices(count);
    for (size_t i = 0; i < count; ++i) {
      for (int c = 0; c < 3; ++c) in_vertices[i].position[c] = mesh.position[c][i];
    }
    std::vector<OutVertex> out_vertices(count);
    InputStreams in = mesh.streams(scene);
    for (int c = 0; c < 3; ++c) {
      in.position[c] = {&in_vertices[0].position[c], count, sizeof(InVertex)};
    }
    OutputStreams out;
    if ((scene.outputs & kOutputPosition) != 0) {
      for (int c = 0; c < 3; ++c) {
        out.position[c] = {&out_vertices[0].position[c], count, sizeof(OutVertex)};
      }
    }
    if ((scene.outputs & kOutputClip) != 0) {
      for (int c = 0; c < 4; ++c)
        out.clip[c] = {&out_vertices[0].clip[c], count, sizeof(OutVertex)};
    }
    Outputs packed_out;
    if ((scene.outputs & ~(kOutputPosition | kOutputClip)) != 0) {
      // The other outputs stay packed.
      packed_out.allocate(scene, count);
      const OutputStreams packed = packed_out.streams();
      for (int c = 0; c < 3; ++c) out.normal[c] = packed.normal[c];
      for (int c = 0; c < 4; ++c) out.texcoord[c] = packed.texcoord[c];
    }
    Plan plan = makePlan(scene, isa());
    Binding binding;
    Status s = plan.bind(in, out, count, &binding);
    ASSERT_TRUE(s.ok()) << s.field << ": " << s.message;
    ASSERT_TRUE(plan.setFrame(mesh.frame(scene)).ok());
    Outputs reference_run;
    const auto& positions = positionsOf(scene, isa(), mesh, &reference_run);
    for (size_t first : {size_t{0}, size_t{3}, size_t{130}}) {
      Bounds box;
      s = plan.run(binding, first, count - first, &box);
      ASSERT_TRUE(s.ok()) << s.field << ": " << s.message;
      expectSameBox(boxOf(positions, first, count - first), box,
                    std::string(plan.describe()) + " first " + std::to_string(first));
    }
  }
}

// A vertex whose position is NaN makes every component of its P_c NaN: it is left out, in a
// block, in a tail lane, in the tail's first lane (whose P_c the padding lanes copy) and alone.
TEST_P(CullingBounds, NaNPositionsAreIgnored) {
  const SceneDesc scene = boundsScenes()[0];
  const size_t count = 512 + 16 + 5;
  TestMesh mesh = makeMesh(count, kBones, false, kSeed + 2);
  for (size_t nan_at : {size_t{0}, size_t{100}, size_t{528}, size_t{530}, size_t{532}}) {
    mesh.position[0][nan_at] = kNaN;
  }
  Outputs out;
  const Bounds box = runForBox(scene, isa(), mesh, 0, count, &out);
  ASSERT_TRUE(std::isnan(out.position[0][528]) && std::isnan(out.position[2][100]));
  expectSameBox(boxOf(out.position, 0, count), box, "NaN vertices among others");
  EXPECT_FALSE(box.empty());

  // Only NaN vertices: the empty box.
  const Bounds only_nan = runForBox(scene, isa(), mesh, 528, 1, &out);
  EXPECT_TRUE(only_nan.empty());
  expectSameBox(Bounds{}, only_nan, "a NaN vertex alone");
}

// Zero bounds are +0 whichever zero the lanes met first; infinities count.
TEST_P(CullingBounds, SignedZerosAndInfinities) {
  SceneDesc scene = boundsScenes()[1];  // unskinned: P_c = view * world * P, identity here
  const size_t count = 21;
  TestMesh mesh = makeMesh(count, kBones, false, kSeed + 3);
  mesh.world = glm::mat4(1.0f);
  mesh.view = glm::mat4(1.0f);
  for (size_t i = 0; i < count; ++i) {
    mesh.position[0][i] = i % 2 == 0 ? -0.0f : 0.0f;
    mesh.position[1][i] = i % 3 == 0 ? 0.0f : -0.0f;
  }
  mesh.position[2][4] = std::numeric_limits<float>::infinity();
  Outputs out;
  const Bounds box = runForBox(scene, isa(), mesh, 0, count, &out);
  for (int c = 0; c < 2; ++c) {
    EXPECT_FALSE(std::signbit(box.min[c])) << c;
    EXPECT_FALSE(std::signbit(box.max[c])) << c;
    EXPECT_EQ(0.0f, box.min[c]);
    EXPECT_EQ(0.0f, box.max[c]);
  }
  EXPECT_EQ(std::numeric_limits<float>::infinity(), box.max[2]);
  expectSameBox(boxOf(out.position, 0, count), box, "zeros");
}

TEST_P(CullingBounds, RunParallelMergesToOneRunsBox) {
  for (const SceneDesc& scene : boundsScenes()) {
    const size_t count = 64 * 9 + 13;
    TestMesh mesh = makeMesh(count, kBones, false, kSeed + 4);
    mesh.position[1][70] = kNaN;
    Plan plan = makePlan(scene, isa());
    Outputs out;
    out.allocate(scene, count);
    Binding binding;
    ASSERT_TRUE(plan.bind(mesh.streams(scene), out.streams(), count, &binding).ok());
    Pose pose;
    ASSERT_TRUE(plan.prepare(mesh.frame(scene), &pose).ok());
    ASSERT_TRUE(plan.setFrame(mesh.frame(scene)).ok());
    Bounds whole;
    ASSERT_TRUE(plan.run(pose, binding, 0, count, &whole).ok());
    for (size_t jobs : {size_t{1}, size_t{2}, size_t{3}, size_t{5}, size_t{16}}) {
      Bounds merged;
      Status s = runParallel(plan, pose, binding, jobs, nullptr, nullptr, &merged);
      ASSERT_TRUE(s.ok()) << s.field << ": " << s.message;
      expectSameBox(whole, merged, "jobs " + std::to_string(jobs));
      Bounds own_pose;
      s = runParallel(plan, binding, jobs, nullptr, nullptr, &own_pose);
      ASSERT_TRUE(s.ok()) << s.field << ": " << s.message;
      expectSameBox(whole, own_pose, "own pose, jobs " + std::to_string(jobs));
    }
    // A submitter that loses the jobs: an error, and the box is left as it was.
    const JobSubmitter lose_every_job = [](void*, size_t, void (*)(void*, size_t), void*) {};
    Bounds untouched;
    untouched.min[0] = 42.0f;
    const Status s = runParallel(plan, pose, binding, 3, lose_every_job, nullptr, &untouched);
    EXPECT_STREQ("submit", s.field);
    EXPECT_EQ(42.0f, untouched.min[0]);
    EXPECT_EQ(Bounds{}.max[0], untouched.max[0]);
  }
}

// The Bounds argument is given exactly when the scene asks for it, like a stream.
TEST_P(CullingBounds, BoundsArgumentIsRequiredExactlyWithTheSceneOption) {
  const SceneDesc scene = boundsScenes()[0];
  const TestMesh mesh = makeMesh(40, kBones, false, kSeed + 5);
  Plan plan = makePlan(scene, isa());
  EXPECT_NE(std::string(plan.describe()).find(" bounds(camera)"), std::string::npos)
      << plan.describe();
  Outputs out;
  out.allocate(scene, mesh.count);
  Binding binding;
  ASSERT_TRUE(plan.bind(mesh.streams(scene), out.streams(), mesh.count, &binding).ok());
  ASSERT_TRUE(plan.setFrame(mesh.frame(scene)).ok());
  Status s = plan.run(binding, 0, mesh.count);
  EXPECT_EQ(ErrorCode::kNullStream, s.code);
  EXPECT_STREQ("bounds", s.field);
  s = plan.run(binding, 0, 0, nullptr);
  EXPECT_EQ(ErrorCode::kNullStream, s.code);
  s = runParallel(plan, binding, 2);
  EXPECT_EQ(ErrorCode::kNullStream, s.code);
  EXPECT_STREQ("bounds", s.field);

  SceneDesc plain = scene;
  plain.bounds = BoundsSpace::kNone;
  Plan plain_plan = makePlan(plain, isa());
  EXPECT_EQ(std::string(plain_plan.describe()).find("bounds"), std::string::npos);
  Binding plain_binding;
  ASSERT_TRUE(plain_plan.bind(mesh.streams(plain), out.streams(), mesh.count, &plain_binding).ok());
  ASSERT_TRUE(plain_plan.setFrame(mesh.frame(plain)).ok());
  Bounds box;
  box.min[0] = 7.0f;
  s = plain_plan.run(plain_binding, 0, mesh.count, &box);
  EXPECT_EQ(ErrorCode::kUnexpectedStream, s.code);
  EXPECT_STREQ("bounds", s.field);
  EXPECT_EQ(7.0f, box.min[0]);  // untouched on error
  s = runParallel(plain_plan, plain_binding, 2, nullptr, nullptr, &box);
  EXPECT_EQ(ErrorCode::kUnexpectedStream, s.code);
  EXPECT_TRUE(plain_plan.run(plain_binding, 0, mesh.count).ok());
}

// The reference computes the same box from its own positions, in double and in float.
TEST_P(CullingBounds, ReferenceBoxIsTheBoxOfItsPositions) {
  SceneDesc scene = boundsScenes()[0];
  const size_t count = 77;
  TestMesh mesh = makeMesh(count, kBones, false, kSeed + 6);
  mesh.position[2][10] = kNaN;
  auto check = [&](auto zero) {
    using T = decltype(zero);
    const reference::Frame<T> frame = reference::prepareFrame<T>(scene, mesh.frame(scene));
    reference::OutputBuffers<T> buffers;
    buffers.allocate(scene, count);
    reference::Box<T> box;
    reference::OutputArrays<T> arrays = buffers.arrays();
    arrays.bounds = &box;
    reference::run<T>(scene, frame, mesh.streams(scene), 3, count - 3, arrays);
    for (int c = 0; c < 3; ++c) {
      T low = std::numeric_limits<T>::infinity(), high = -low;
      for (size_t i = 3; i < count; ++i) {
        const T v = buffers.position[c][i];
        if (std::isnan(v)) continue;
        low = std::min(low, v);
        high = std::max(high, v);
      }
      EXPECT_EQ(low, box.min[c]) << c;
      EXPECT_EQ(high, box.max[c]) << c;
    }
  };
  check(0.0f);
  check(0.0);
  // The kernels' box is within the position tolerance of the double reference's.
  Outputs out;
  const Bounds box = runForBox(scene, isa(), mesh, 3, count - 3, &out);
  const reference::Frame<double> frame = reference::prepareFrame<double>(scene, mesh.frame(scene));
  reference::OutputBuffers<double> buffers;
  buffers.allocate(scene, count);
  reference::Box<double> want;
  reference::OutputArrays<double> arrays = buffers.arrays();
  arrays.bounds = &want;
  reference::run<double>(scene, frame, mesh.streams(scene), 3, count - 3, arrays);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(want.min[c], box.min[c], 1e-4 * std::max(1.0, std::fabs(want.min[c])));
    EXPECT_NEAR(want.max[c], box.max[c], 1e-4 * std::max(1.0, std::fabs(want.max[c])));
  }
}

INSTANTIATE_TEST_SUITE_P(Isa, CullingBounds, ::testing::ValuesIn(kAllIsas), isaParamName);

}  // namespace
}  // namespace vertexpipe::kernel_test
