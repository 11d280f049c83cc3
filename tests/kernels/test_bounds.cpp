// SPDX-License-Identifier: MIT
// Memory safety and edge semantics of the kernels on every ISA: vertex counts 0..3*16+1 at
// misaligned bases with fenced outputs, guard pages right after every input and output stream,
// out-of-range bone indices, and the hand-checked cases of docs/semantics.md.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "kernel_test_util.h"

namespace vertexpipe::kernel_test {
namespace {

constexpr size_t kMaxCount = 3 * 16 + 1;
constexpr uint32_t kBones = 64;
constexpr uint64_t kSeed = 0xb0b0;
constexpr float kFence = -777.0f;

// The scenes the memory tests run: the speed workload with every output, the same with eight
// influences, a u16/implicit/divide scene with the orthogonal sphere map, seven u16 influences
// with the implied last weight (the run-time count's streams), and an unskinned pass-through
// scene.
std::vector<SceneDesc> memoryScenes(Precision p) {
  std::vector<SceneDesc> scenes;
  RuntimeSwitches s;
  s.out_position = true;
  s.out_clip = true;
  SceneDesc full =
      makeScene(4, NormalKind::kTransformNormalize, TexGenKind::kReflectLocal, p, s, kBones);
  full.outputs |= kOutputNormal;
  scenes.push_back(full);
  SceneDesc eight =
      makeScene(8, NormalKind::kTransformNormalize, TexGenKind::kReflectLocal, p, s, kBones);
  eight.outputs |= kOutputNormal;
  scenes.push_back(eight);
  s.index_u16 = true;
  s.implicit_last = true;
  s.right_handed = true;
  s.texcoord_count = 4;
  s.divide_per_vertex = true;
  s.out_clip = false;
  scenes.push_back(
      makeScene(2, NormalKind::kTransform, TexGenKind::kSphereOrthogonal, p, s, kBones));
  scenes.push_back(makeScene(7, NormalKind::kTransform, TexGenKind::kNone, p, s, kBones));
  s = RuntimeSwitches{};
  s.texcoord_count = 3;
  scenes.push_back(makeScene(0, NormalKind::kNone, TexGenKind::kPassThrough, p, s, kBones));
  return scenes;
}

TestMesh memoryMesh(const SceneDesc& scene, size_t count) {
  TestMesh mesh = makeMesh(count, kBones, scene.handedness == Handedness::kRight, kSeed);
  if (scene.divide_per_vertex) mesh.texture[3][scene.texcoord_count - 1] += 12.0f;
  return mesh;
}

using Bounds = PerIsa;

// Each stream at a misaligned base inside a larger array whose fences must stay untouched.
TEST_P(Bounds, EveryCountAtMisalignedBasesWritesExactlyTheRange) {
  for (Precision p : kAllPrecisions) {
    for (const SceneDesc& scene : memoryScenes(p)) {
      for (size_t count = 0; count <= kMaxCount; ++count) {
        const size_t offset = 1 + count % 3;  // floats: never 16-byte aligned
        const TestMesh mesh = memoryMesh(scene, count);
        // Inputs copied to misaligned bases.
        std::vector<std::vector<float>> in_storage;
        auto shifted = [&](const Stream<const float>& s) -> Stream<const float> {
          if (s.data == nullptr) return s;
          in_storage.emplace_back(offset + count + 3, 0.0f);
          std::copy(s.data, s.data + count, in_storage.back().begin() + offset);
          return {in_storage.back().data() + offset, count};
        };
        InputStreams in = mesh.streams(scene);
        for (auto& s : in.position) s = shifted(s);
        for (auto& s : in.normal) s = shifted(s);
        for (auto& s : in.texcoord) s = shifted(s);
        for (auto& s : in.weight) s = shifted(s);
        // Outputs at misaligned bases with fences on both sides.
        Outputs fenced;
        fenced.allocate(scene, offset + count + 16);
        for (auto* group : {fenced.position, fenced.normal}) {
          for (int c = 0; c < 3; ++c) std::fill(group[c].begin(), group[c].end(), kFence);
        }
        for (auto* group : {fenced.clip, fenced.texcoord}) {
          for (int c = 0; c < 4; ++c) std::fill(group[c].begin(), group[c].end(), kFence);
        }
        OutputStreams out = fenced.streams();
        for (auto* group : {out.position, out.clip, out.normal, out.texcoord}) {
          for (int c = 0; c < 4; ++c) {
            if (group == out.position || group == out.normal) {
              if (c == 3) break;
            }
            if (group[c].data != nullptr) group[c] = {group[c].data + offset, count};
          }
        }
        runPlanStreams(scene, isa(), mesh.frame(scene), in, out, count);
        if (HasFatalFailure()) return;
        // Fences intact; the range copied back for the reference comparison.
        Outputs got;
        got.allocate(scene, count);
        auto check = [&](std::vector<float>* fence, std::vector<float>* result, int n) {
          for (int c = 0; c < n; ++c) {
            if (fence[c].empty()) continue;
            for (size_t i = 0; i < fence[c].size(); ++i) {
              const bool inside = i >= offset && i < offset + count;
              if (!inside) {
                ASSERT_EQ(fence[c][i], kFence)
                    << "written outside the range: element " << i << " count " << count;
              }
            }
            std::copy(fence[c].begin() + offset, fence[c].begin() + offset + count,
                      result[c].begin());
          }
        };
        check(fenced.position, got.position, 3);
        check(fenced.clip, got.clip, 4);
        check(fenced.normal, got.normal, 3);
        check(fenced.texcoord, got.texcoord, static_cast<int>(scene.texcoord_count));
        if (HasFatalFailure()) return;
        expectWithinTolerance(scene, mesh, got,
                              std::string(isaName(isa())) + " " + precisionName(p) + " count " +
                                  std::to_string(count));
      }
    }
  }
}

TEST_P(Bounds, GuardPagesAfterEveryStream) {
  const size_t counts[] = {0, 1, 2, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 33, 47, 48, 49};
  int runs = 0;
  for (Precision p : kAllPrecisions) {
    for (const SceneDesc& scene : memoryScenes(p)) {
      for (size_t count : counts) {
        const TestMesh mesh = memoryMesh(scene, count);
        std::vector<std::unique_ptr<GuardedRegion>> regions;
        auto guarded = [&](auto& stream) {
          using T = std::remove_const_t<std::remove_pointer_t<decltype(stream.data)>>;
          if (stream.data == nullptr) return;
          regions.push_back(std::make_unique<GuardedRegion>(stream.size * sizeof(T)));
          T* copy = static_cast<T*>(regions.back()->data());
          ASSERT_NE(copy, nullptr);
          if (stream.size > 0) std::memcpy(copy, stream.data, stream.size * sizeof(T));
          stream.data = copy;
        };
        InputStreams in = mesh.streams(scene);
        for (auto& s : in.position) guarded(s);
        for (auto& s : in.normal) guarded(s);
        for (auto& s : in.texcoord) guarded(s);
        for (auto& s : in.bone_index_u8) guarded(s);
        for (auto& s : in.bone_index_u16) guarded(s);
        for (auto& s : in.weight) guarded(s);
        Outputs storage;
        storage.allocate(scene, count);
        OutputStreams out = storage.streams();
        for (auto& s : out.position) guarded(s);
        for (auto& s : out.clip) guarded(s);
        for (auto& s : out.normal) guarded(s);
        for (auto& s : out.texcoord) guarded(s);
        if (HasFatalFailure()) return;
        runPlanStreams(scene, isa(), mesh.frame(scene), in, out, count);
        if (HasFatalFailure()) return;
        ++runs;
      }
    }
  }
  std::printf("[ kernels ] %s: %d guarded runs, nothing touched past any stream\n", isaName(isa()),
              runs);
}

TEST_P(Bounds, OutOfRangeBoneIndicesClampToTheLastBone) {
  for (const auto& [influences, u16] :
       {std::pair{4u, false}, std::pair{4u, true}, std::pair{8u, false}, std::pair{6u, true}}) {
    RuntimeSwitches s;
    s.index_u16 = u16;
    s.out_position = true;
    const uint32_t bones = u16 ? 300 : kBones;
    SceneDesc scene = makeScene(influences, NormalKind::kTransformNormalize,
                                TexGenKind::kCameraNormal, Precision::kDeterministic, s, bones);
    scene.outputs |= kOutputNormal;
    TestMesh bad = makeMesh(37, bones, false, kSeed + 7);
    TestMesh clamped = bad;
    const uint16_t out_of_range[] = {static_cast<uint16_t>(bones), 301, 65535, 1000};
    for (size_t i = 0; i < bad.count; i += 3) {
      const int j = static_cast<int>(i % influences);
      const uint16_t index = u16 ? out_of_range[i % 4] : static_cast<uint16_t>(i % 2 ? 255 : 64);
      bad.index_u16[j][i] = index;
      bad.index_u8[j][i] = static_cast<uint8_t>(std::min<uint16_t>(index, 255));
      clamped.index_u16[j][i] = static_cast<uint16_t>(bones - 1);
      clamped.index_u8[j][i] = static_cast<uint8_t>(bones - 1);
    }
    Outputs got, want;
    runPlan(scene, isa(), bad, &got);
    runPlan(scene, isa(), clamped, &want);
    if (HasFatalFailure()) return;
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(0, std::memcmp(got.position[c].data(), want.position[c].data(),
                               bad.count * sizeof(float)));
      EXPECT_EQ(
          0, std::memcmp(got.normal[c].data(), want.normal[c].data(), bad.count * sizeof(float)));
    }
    expectWithinTolerance(
        scene, bad, got,
        std::to_string(influences) + (u16 ? " u16 out of range" : " u8 out of range"));
  }
}

// One unskinned vertex with identity matrices: camera space is object space.
struct SingleVertex {
  float position[3];
  float normal[3];
  float out_normal[3] = {};
  float out_texcoord[4] = {};
};

void runSingle(Isa isa, const SceneDesc& scene, SingleVertex* v) {
  InputStreams in;
  for (int c = 0; c < 3; ++c) in.position[c] = {&v->position[c], 1};
  for (int c = 0; c < 3; ++c) in.normal[c] = {&v->normal[c], 1};
  OutputStreams out;
  if (scene.outputs & kOutputNormal) {
    for (int c = 0; c < 3; ++c) out.normal[c] = {&v->out_normal[c], 1};
  }
  if (scene.outputs & kOutputTexcoord) {
    for (uint32_t c = 0; c < scene.texcoord_count; ++c) out.texcoord[c] = {&v->out_texcoord[c], 1};
  }
  runPlanStreams(scene, isa, FrameConstants{}, in, out, 1);
}

TEST_P(Bounds, WorkedReflectionExamplesOfTheSemantics) {
  // Left-handed, P_c = (0,0,5): facing normal reflects back at the viewer; a tilted one gives
  // (0.96, 0, -0.28) (docs/semantics.md section 3).
  const float normals[2][3] = {{0.0f, 0.0f, -1.0f}, {0.6f, 0.0f, -0.8f}};
  const float expected[2][3] = {{0.0f, 0.0f, -1.0f}, {0.96f, 0.0f, -0.28f}};
  for (Precision p : kAllPrecisions) {
    for (int k = 0; k < 2; ++k) {
      SceneDesc scene;
      scene.texgen = TexGen::kReflection;
      scene.texcoord_count = 3;
      scene.outputs = kOutputTexcoord;
      scene.precision = p;
      SingleVertex v{{0.0f, 0.0f, 5.0f}, {normals[k][0], normals[k][1], normals[k][2]}};
      runSingle(isa(), scene, &v);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(v.out_texcoord[c], expected[k][c], kernelTolerance(p).normal * 4)
            << precisionName(p) << " case " << k << " component " << c;
      }
    }
  }
}

TEST_P(Bounds, NormalizationEdgeCases) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (Precision p : kAllPrecisions) {
    SceneDesc scene;
    scene.outputs = kOutputNormal;
    scene.precision = p;
    // Zero stays zero in every mode.
    SingleVertex zero{{0, 0, 5}, {0, 0, 0}};
    runSingle(isa(), scene, &zero);
    for (float x : zero.out_normal) EXPECT_EQ(x, 0.0f) << precisionName(p);
    // NaN in gives NaN out in every mode.
    SingleVertex poisoned{{0, 0, 5}, {nan, 1, 0}};
    runSingle(isa(), scene, &poisoned);
    EXPECT_TRUE(std::isnan(poisoned.out_normal[0])) << precisionName(p);
    if (p != Precision::kExact && p != Precision::kDeterministic) continue;
    // Exact modes: unit length over the whole finite range, denormals included.
    for (float scale : {1e-30f, 1e30f, 3e38f, 1e-45f, 1e-40f, 1.0f}) {
      SingleVertex v{{0, 0, 5}, {0.6f * scale, 0.0f, -0.8f * scale}};
      if (scale < 1e-38f) v = SingleVertex{{0, 0, 5}, {scale, 0.0f, 0.0f}};
      runSingle(isa(), scene, &v);
      const double length = std::sqrt(double{v.out_normal[0]} * v.out_normal[0] +
                                      double{v.out_normal[1]} * v.out_normal[1] +
                                      double{v.out_normal[2]} * v.out_normal[2]);
      EXPECT_NEAR(length, 1.0, 1e-6) << precisionName(p) << " scale " << scale;
    }
    // Any Inf or NaN component gives NaN in all three.
    for (const SingleVertex& bad :
         {SingleVertex{{0, 0, 5}, {inf, 0, 0}}, SingleVertex{{0, 0, 5}, {1, -inf, 0}},
          SingleVertex{{0, 0, 5}, {0, 1, nan}}}) {
      SingleVertex v = bad;
      runSingle(isa(), scene, &v);
      for (float x : v.out_normal) EXPECT_TRUE(std::isnan(x)) << precisionName(p);
    }
  }
}

TEST_P(Bounds, SphereMapAlongTheForwardAxisIsTheCentre) {
  for (Precision p : kAllPrecisions) {
    for (Handedness h : {Handedness::kLeft, Handedness::kRight}) {
      SceneDesc scene;
      scene.texgen = TexGen::kSphereMap;
      scene.viewer = Viewer::kOrthogonal;
      scene.handedness = h;
      scene.outputs = kOutputTexcoord;
      scene.precision = p;
      // N perpendicular to f: R = f exactly, so m = 0 and (s, t) = (1/2, 1/2).
      SingleVertex v{{0, 0, 5}, {1, 0, 0}};
      runSingle(isa(), scene, &v);
      EXPECT_EQ(v.out_texcoord[0], 0.5f) << precisionName(p);
      EXPECT_EQ(v.out_texcoord[1], 0.5f) << precisionName(p);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Isa, Bounds, ::testing::ValuesIn(kAllIsas), isaParamName);

}  // namespace
}  // namespace vertexpipe::kernel_test
