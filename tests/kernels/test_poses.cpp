// SPDX-License-Identifier: MIT
// One plan, many poses: poses prepared in parallel and run concurrently in any mix of poses and
// disjoint output ranges each match the double reference for their own bones; a pose serves
// every plan of its palette layout and no other; a failed prepare leaves a pose as it was.
// Built as its own executable (label `threads`) so the test command also runs it under TSan.
#include <atomic>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "kernel_test_util.h"

namespace vertexpipe::kernel_test {
namespace {

constexpr uint32_t kBones = 64;
constexpr size_t kVertices = 1000;

SceneDesc fullScene() {
  RuntimeSwitches s;
  s.out_clip = true;
  SceneDesc scene = makeScene(4, NormalKind::kTransformNormalize, TexGenKind::kSphereLocal,
                              Precision::kRefined, s, kBones);
  scene.outputs |= kOutputNormal;
  return scene;
}

// The mesh with pose k's bones: every bone turned by its own angle about its own axis.
TestMesh posedMesh(const TestMesh& rest, int k) {
  TestMesh mesh = rest;
  for (size_t b = 0; b < mesh.bones.size(); ++b) {
    const float angle = 0.05f * static_cast<float>(k + 1) * static_cast<float>(b % 7 + 1);
    const glm::vec3 axis = glm::normalize(glm::vec3(1.0f, static_cast<float>(b % 3), 0.5f));
    mesh.bones[b] = glm::rotate(mesh.bones[b], angle, axis);
  }
  return mesh;
}

Plan bestPlan(const SceneDesc& scene) {
  Plan plan;
  EXPECT_TRUE(Plan::create(scene, {}, &plan));
  return plan;
}

TEST(Poses, SixtyFourPosesOfOnePlanOnEightThreads) {
  constexpr int kPoses = 64, kThreads = 8, kRanges = 4;
  const SceneDesc scene = fullScene();
  const Plan plan = bestPlan(scene);
  const TestMesh rest = makeMesh(kVertices, kBones, false, 0x9053);
  std::vector<TestMesh> meshes;
  for (int k = 0; k < kPoses; ++k) meshes.push_back(posedMesh(rest, k));
  std::vector<Pose> poses(kPoses);
  std::vector<Outputs> outputs(kPoses);
  std::vector<Binding> bindings(kPoses);
  for (int k = 0; k < kPoses; ++k) {
    outputs[k].allocate(scene, kVertices);
    ASSERT_TRUE(plan.bind(rest.streams(scene), outputs[k].streams(), kVertices, &bindings[k]));
  }
  // Every thread prepares its share of the poses, then all threads run jobs (pose, range)
  // dealt round-robin, so each pose's ranges run on different threads at the same time.
  std::atomic<int> failures{0};
  std::atomic<int> prepared{0};
  auto worker = [&](int t) {
    for (int k = t; k < kPoses; k += kThreads) {
      if (!plan.prepare(meshes[k].frame(scene), &poses[k])) ++failures;
    }
    ++prepared;
    while (prepared.load() < kThreads) std::this_thread::yield();
    for (int job = t; job < kPoses * kRanges; job += kThreads) {
      const int k = job % kPoses, r = job / kPoses;
      const size_t first = kVertices * r / kRanges, end = kVertices * (r + 1) / kRanges;
      if (!plan.run(poses[k], bindings[k], first, end - first)) ++failures;
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) threads.emplace_back(worker, t);
  for (std::thread& t : threads) t.join();
  ASSERT_EQ(failures.load(), 0);
  for (int k = 0; k < kPoses; ++k) {
    outputs[k].count = kVertices;
    expectWithinTolerance(scene, meshes[k], outputs[k],
                          std::string(plan.describe()) + " pose " + std::to_string(k));
  }
  // Distinct poses gave distinct results (the test would pass if every run used one pose).
  EXPECT_NE(outputs[0].position[0][kVertices / 2], outputs[1].position[0][kVertices / 2]);
}

TEST(Poses, RunParallelWithAPose) {
  const SceneDesc scene = fullScene();
  const Plan plan = bestPlan(scene);
  const TestMesh mesh = posedMesh(makeMesh(kVertices, kBones, false, 0x77), 3);
  Pose pose;
  EXPECT_FALSE(pose.ready());
  ASSERT_TRUE(plan.prepare(mesh.frame(scene), &pose));
  EXPECT_TRUE(pose.ready());
  Outputs out;
  out.allocate(scene, kVertices);
  Binding binding;
  ASSERT_TRUE(plan.bind(mesh.streams(scene), out.streams(), kVertices, &binding));
  ASSERT_TRUE(runParallel(plan, pose, binding, 3));
  expectWithinTolerance(scene, mesh, out, plan.describe());
}

TEST(Poses, APoseServesEveryPlanOfItsPaletteLayout) {
  SceneDesc a = fullScene();
  SceneDesc b = a;  // other stages, same bones and normal matrices
  b.texgen = TexGen::kReflection;
  b.viewer = Viewer::kOrthogonal;
  b.outputs = kOutputPosition | kOutputTexcoord;
  const Plan plan_a = bestPlan(a), plan_b = bestPlan(b);
  const TestMesh mesh = posedMesh(makeMesh(kVertices, kBones, false, 0x5), 1);
  Pose pose;
  ASSERT_TRUE(plan_a.prepare(mesh.frame(a), &pose));
  Outputs shared, own;
  shared.allocate(b, kVertices);
  own.allocate(b, kVertices);
  Binding with_shared, with_own;
  ASSERT_TRUE(plan_b.bind(mesh.streams(b), shared.streams(), kVertices, &with_shared));
  ASSERT_TRUE(plan_b.bind(mesh.streams(b), own.streams(), kVertices, &with_own));
  ASSERT_TRUE(plan_b.run(pose, with_shared, 0, kVertices));
  Plan plan_b_own = bestPlan(b);
  Binding own_binding;
  ASSERT_TRUE(plan_b_own.bind(mesh.streams(b), own.streams(), kVertices, &own_binding));
  ASSERT_TRUE(plan_b_own.setFrame(mesh.frame(b)));
  ASSERT_TRUE(plan_b_own.run(own_binding, 0, kVertices));
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(0, std::memcmp(shared.position[c].data(), own.position[c].data(),
                             kVertices * sizeof(float)));
  }
}

TEST(Poses, APoseOfAnotherLayoutOrUnpreparedIsRejected) {
  const SceneDesc scene = fullScene();
  SceneDesc fewer_bones = scene;
  fewer_bones.bone_count = 32;
  SceneDesc rigid_normals = scene;
  rigid_normals.normal_matrix = NormalMatrixMode::kBoneMatrix;
  const Plan plan = bestPlan(scene);
  const TestMesh mesh = makeMesh(kVertices, kBones, false, 0x6);
  Outputs out;
  out.allocate(scene, kVertices);
  Binding binding;
  ASSERT_TRUE(plan.bind(mesh.streams(scene), out.streams(), kVertices, &binding));

  Pose unprepared;
  Status s = plan.run(unprepared, binding, 0, kVertices);
  EXPECT_EQ(s.code, ErrorCode::kPlanNotReady);
  EXPECT_STREQ(s.field, "pose");

  for (const SceneDesc& other : {fewer_bones, rigid_normals}) {
    const Plan other_plan = bestPlan(other);
    const TestMesh other_mesh = makeMesh(16, other.bone_count, false, 0x7);
    Pose pose;
    ASSERT_TRUE(other_plan.prepare(other_mesh.frame(other), &pose));
    s = plan.run(pose, binding, 0, kVertices);
    EXPECT_EQ(s.code, ErrorCode::kInvalidFrame);
    EXPECT_STREQ(s.field, "pose");
    // Prepared again by this plan, the same pose object fits it.
    ASSERT_TRUE(plan.prepare(mesh.frame(scene), &pose));
    EXPECT_TRUE(plan.run(pose, binding, 0, kVertices));
  }
  EXPECT_EQ(plan.prepare(mesh.frame(scene), nullptr).code, ErrorCode::kInvalidFrame);
}

TEST(Poses, AFailedPrepareLeavesThePoseAsItWas) {
  const SceneDesc scene = fullScene();
  const Plan plan = bestPlan(scene);
  const TestMesh mesh = posedMesh(makeMesh(kVertices, kBones, false, 0x8), 2);
  Pose pose;
  ASSERT_TRUE(plan.prepare(mesh.frame(scene), &pose));
  FrameConstants bad = posedMesh(mesh, 9).frame(scene);
  bad.bone_count = kBones - 1;
  EXPECT_EQ(plan.prepare(bad, &pose).code, ErrorCode::kInvalidFrame);
  Outputs out;
  out.allocate(scene, kVertices);
  Binding binding;
  ASSERT_TRUE(plan.bind(mesh.streams(scene), out.streams(), kVertices, &binding));
  ASSERT_TRUE(plan.run(pose, binding, 0, kVertices));
  expectWithinTolerance(scene, mesh, out, "after a rejected prepare");
}

}  // namespace
}  // namespace vertexpipe::kernel_test
