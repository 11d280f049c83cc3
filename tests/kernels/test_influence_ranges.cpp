// SPDX-License-Identifier: MIT
// sortByInfluenceCount(): a mesh of eight stored influences whose vertices use 1..8 of them,
// sorted into ranges and run range by range with the plan of each count (one shared pose),
// gives every vertex the bits the eight-influence plan gives it, on every ISA and precision.
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "kernel_test_util.h"

namespace vertexpipe::kernel_test {
namespace {

constexpr size_t kVertices = 1001;  // ranges of several alignment units, and a few empty
constexpr uint32_t kBones = 40;
constexpr uint64_t kSeed = 0x72616e676573;  // "ranges"

// The number of influences vertex v uses: all eight counts, in no order, a few runs of one.
uint32_t usedBy(size_t v) {
  return v % 37 < 5 ? 8 : static_cast<uint32_t>((v * 5 + v / 7) % 8 + 1);
}

// A mesh of eight influences whose trailing weights past usedBy(v) are zero (-0 for some).
TestMesh varyingMesh(const SceneDesc& scene) {
  TestMesh mesh = makeMesh(kVertices, kBones, scene.handedness == Handedness::kRight, kSeed);
  for (size_t v = 0; v < kVertices; ++v) {
    for (uint32_t j = usedBy(v); j < kMaxInfluences; ++j) mesh.weight[j][v] = v % 3 ? 0.0f : -0.0f;
  }
  return mesh;
}

// The mesh's vertices in `order`.
TestMesh reordered(const TestMesh& mesh, const std::vector<uint32_t>& order) {
  TestMesh sorted = mesh;
  for (size_t i = 0; i < order.size(); ++i) {
    const uint32_t v = order[i];
    for (int c = 0; c < 3; ++c) sorted.position[c][i] = mesh.position[c][v];
    for (int c = 0; c < 3; ++c) sorted.normal[c][i] = mesh.normal[c][v];
    for (int c = 0; c < 2; ++c) sorted.texcoord[c][i] = mesh.texcoord[c][v];
    for (uint32_t j = 0; j < kMaxInfluences; ++j) {
      sorted.weight[j][i] = mesh.weight[j][v];
      sorted.index_u8[j][i] = mesh.index_u8[j][v];
      sorted.index_u16[j][i] = mesh.index_u16[j][v];
    }
  }
  return sorted;
}

using InfluenceRangesTest = PerIsa;

TEST_P(InfluenceRangesTest, RangesRunWithTheirOwnCountGiveTheEightInfluenceBits) {
  int runs = 0;
  for (Precision p : kAllPrecisions) {
    for (bool u16 : {false, true}) {
      RuntimeSwitches s;
      s.index_u16 = u16;
      s.out_clip = true;
      SceneDesc scene = makeScene(kMaxInfluences, NormalKind::kTransformNormalize,
                                  TexGenKind::kReflectLocal, p, s, kBones);
      scene.outputs |= kOutputNormal;
      const TestMesh mesh = varyingMesh(scene);

      std::vector<uint32_t> order(kVertices);
      InfluenceRanges ranges;
      ASSERT_TRUE(
          sortByInfluenceCount(scene, mesh.streams(scene), kVertices, order.data(), &ranges));
      EXPECT_EQ(ranges.count[0], 0u);
      for (uint32_t k = 1; k <= kMaxInfluences; ++k) {
        EXPECT_EQ(ranges.first[k], ranges.first[k - 1] + ranges.count[k - 1]);
        EXPECT_EQ(ranges.first[k] % kInfluenceRangeAlignment, 0u);
        for (size_t i = ranges.first[k]; i < ranges.first[k] + ranges.count[k]; ++i) {
          EXPECT_LE(usedBy(order[i]), k) << "position " << i;
          if (i > 0) {
            EXPECT_LE(usedBy(order[i - 1]), usedBy(order[i])) << "sorted by count";
          }
          if (i > 0 && usedBy(order[i - 1]) == usedBy(order[i])) {
            EXPECT_LT(order[i - 1], order[i]) << "stable within a count";
          }
        }
      }
      // Every count but the last ends at most kInfluenceRangeAlignment - 1 vertices into the
      // next range.
      for (uint32_t k = 1; k < kMaxInfluences; ++k) {
        size_t past = 0;
        for (size_t i = ranges.first[k + 1]; i < kVertices && usedBy(order[i]) <= k; ++i) ++past;
        EXPECT_LT(past, kInfluenceRangeAlignment) << "count " << k;
      }
      EXPECT_EQ(ranges.first[kMaxInfluences] + ranges.count[kMaxInfluences], kVertices);

      Outputs whole;
      runPlan(scene, isa(), mesh, &whole);
      const TestMesh sorted = reordered(mesh, order);
      Outputs by_range;
      by_range.allocate(scene, kVertices);
      const OutputStreams out = by_range.streams();
      // One pose for every count: the plans share the palette layout.
      PlanOptions options;
      options.isa = isa();
      Pose pose;
      for (uint32_t k = 1; k <= kMaxInfluences; ++k) {
        SceneDesc range_scene = scene;
        range_scene.influences = k;
        Plan plan;
        ASSERT_TRUE(Plan::create(range_scene, options, &plan));
        if (k == 1) {
          ASSERT_TRUE(plan.prepare(sorted.frame(range_scene), &pose));
        }
        Binding binding;
        ASSERT_TRUE(plan.bind(sorted.streams(range_scene), out, kVertices, &binding));
        ASSERT_TRUE(plan.run(pose, binding, ranges.first[k], ranges.count[k]));
        ++runs;
      }
      auto same = [&](const std::vector<float>* a, const std::vector<float>* b, int n) {
        for (int c = 0; c < n; ++c) {
          for (size_t i = 0; i < kVertices; ++i) {
            if (std::memcmp(&a[c][order[i]], &b[c][i], sizeof(float)) != 0) {
              ADD_FAILURE() << isaName(isa()) << " " << precisionName(p) << " u16 " << u16
                            << ": component " << c << " of vertex " << order[i] << " ("
                            << usedBy(order[i]) << " influences): " << a[c][order[i]] << " whole, "
                            << b[c][i] << " by range";
              return;
            }
          }
        }
      };
      same(whole.position, by_range.position, 3);
      same(whole.clip, by_range.clip, 4);
      same(whole.normal, by_range.normal, 3);
      same(whole.texcoord, by_range.texcoord, static_cast<int>(scene.texcoord_count));
    }
  }
  std::printf("[ kernels ] %s: %d range runs, the eight-influence bits every time\n",
              isaName(isa()), runs);
}

INSTANTIATE_TEST_SUITE_P(Isa, InfluenceRangesTest, ::testing::ValuesIn(kAllIsas), isaParamName);

TEST(InfluenceRanges, BadArgumentsAreErrors) {
  RuntimeSwitches s;
  SceneDesc scene =
      makeScene(6, NormalKind::kNone, TexGenKind::kNone, Precision::kExact, s, kBones);
  const TestMesh mesh = makeMesh(10, kBones, false, kSeed);
  std::vector<uint32_t> order(10, 77);
  InfluenceRanges ranges;
  ranges.count[3] = 99;
  auto expectRejected = [&](const SceneDesc& sc, const InputStreams& in, uint32_t* o,
                            InfluenceRanges* r, ErrorCode code, const char* field) {
    const Status st = sortByInfluenceCount(sc, in, 10, o, r);
    EXPECT_EQ(st.code, code) << st.field << ": " << st.message;
    EXPECT_STREQ(st.field, field);
    EXPECT_EQ(order[0], 77u);  // nothing written
    EXPECT_EQ(ranges.count[3], 99u);
  };
  expectRejected(scene, mesh.streams(scene), nullptr, &ranges, ErrorCode::kNullStream, "order");
  expectRejected(scene, mesh.streams(scene), order.data(), nullptr, ErrorCode::kNullStream,
                 "ranges");
  SceneDesc implicit = scene;
  implicit.weight_mode = WeightMode::kImplicitLast;
  expectRejected(implicit, mesh.streams(implicit), order.data(), &ranges, ErrorCode::kInvalidScene,
                 "scene.weight_mode");
  SceneDesc unskinned = makeScene(0, NormalKind::kNone, TexGenKind::kNone, Precision::kExact, s, 0);
  expectRejected(unskinned, mesh.streams(unskinned), order.data(), &ranges,
                 ErrorCode::kInvalidScene, "scene.influences");
  InputStreams short_weight = mesh.streams(scene);
  short_weight.weight[5].size = 9;
  expectRejected(scene, short_weight, order.data(), &ranges, ErrorCode::kShortStream,
                 "in.weight[5]");
  // Vertices whose weights are all zero use one influence (and skin to zero); ten vertices are
  // fewer than kInfluenceRangeAlignment: the one range is the last, in the original order.
  std::vector<float> zeros(10, 0.0f);
  InputStreams all_zero = mesh.streams(scene);
  for (uint32_t j = 0; j < 6; ++j) all_zero.weight[j] = {zeros.data(), 10};
  ASSERT_TRUE(sortByInfluenceCount(scene, all_zero, 10, order.data(), &ranges));
  EXPECT_EQ(ranges.first[kMaxInfluences], 0u);
  EXPECT_EQ(ranges.count[kMaxInfluences], 10u);
  for (uint32_t v = 0; v < 10; ++v) EXPECT_EQ(order[v], v);
}

}  // namespace
}  // namespace vertexpipe::kernel_test
