// SPDX-License-Identifier: MIT
// MeshBuffers: exactly the streams bind() wants for every kind of scene, each of the vertex
// count, 64-byte aligned, staggered by 320 bytes within the page, disjoint, zeroed; errors for
// bad scenes and sizes that do not fit; copyInputs() checked as bind() checks inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "plan_test_util.h"
#include "vertexpipe/mesh_buffers.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

// One stream of a MeshBuffers: where it starts and how many bytes its elements take.
struct Span {
  std::string name;
  uintptr_t begin;
  size_t bytes;
};

// Every non-empty stream, in the order the header numbers them for the stagger.
std::vector<Span> spansOf(const InputStreams& in, const OutputStreams& out) {
  std::vector<Span> spans;
  auto add = [&spans](const char* group, const auto* streams, int count) {
    for (int c = 0; c < count; ++c) {
      const auto& s = streams[c];
      if (s.data == nullptr && s.size == 0) continue;
      spans.push_back({std::string(group) + "[" + std::to_string(c) + "]",
                       reinterpret_cast<uintptr_t>(s.data), s.size * sizeof(*s.data)});
    }
  };
  add("in.position", in.position, 3);
  add("in.normal", in.normal, 3);
  add("in.texcoord", in.texcoord, 2);
  add("in.bone_index_u8", in.bone_index_u8, kMaxInfluences);
  add("in.bone_index_u16", in.bone_index_u16, kMaxInfluences);
  add("in.weight", in.weight, kMaxInfluences);
  add("in.tangent", in.tangent, 4);
  add("out.position", out.position, 3);
  add("out.clip", out.clip, 4);
  add("out.normal", out.normal, 3);
  add("out.texcoord", out.texcoord, 4);
  add("out.tangent", out.tangent, 4);
  add("out.bitangent", out.bitangent, 3);
  return spans;
}

// The streams the test's own statement of the rule (plan_test_util.h) says `scene` needs.
std::vector<std::string> expectedStreams(const SceneDesc& s) {
  std::vector<std::string> names;
  auto add = [&names](const char* group, uint32_t count) {
    for (uint32_t c = 0; c < count; ++c)
      names.push_back(std::string(group) + "[" + std::to_string(c) + "]");
  };
  add("in.position", 3);
  if (plantest::sceneReadsNormals(s)) add("in.normal", 3);
  if (s.texgen == TexGen::kPassThrough) add("in.texcoord", 2);
  add(s.index_type == IndexType::kU8 ? "in.bone_index_u8" : "in.bone_index_u16", s.influences);
  add("in.weight", plantest::sceneStoredWeights(s));
  if (plantest::sceneReadsTangents(s)) add("in.tangent", 4);
  if (s.outputs & kOutputPosition) add("out.position", 3);
  if (s.outputs & kOutputClip) add("out.clip", 4);
  if (s.outputs & kOutputNormal) add("out.normal", 3);
  if (s.outputs & kOutputTexcoord) add("out.texcoord", s.texcoord_count);
  if (s.outputs & kOutputTangent) add("out.tangent", 4);
  if (s.outputs & kOutputBitangent) add("out.bitangent", 3);
  return names;
}

// A spread of valid scenes: every influence count, index width and weight mode, every texgen
// with and without normals out, every texcoord count, clip on and off.
std::vector<SceneDesc> sceneSweep() {
  std::vector<SceneDesc> scenes;
  const TexGen texgens[] = {TexGen::kNone,
                            TexGen::kPassThrough,
                            TexGen::kCameraSpaceNormal,
                            TexGen::kCameraSpacePosition,
                            TexGen::kReflection,
                            TexGen::kSphereMap};
  for (uint32_t k = 0; k <= kMaxInfluences; ++k) {
    for (IndexType index : {IndexType::kU8, IndexType::kU16}) {
      for (WeightMode weights : {WeightMode::kExplicit, WeightMode::kImplicitLast}) {
        for (TexGen texgen : texgens) {
          for (uint32_t extra : {0u, kOutputNormal | kOutputClip}) {
            for (uint32_t texcoords : {2u, 3u, 4u}) {
              if (texgen == TexGen::kNone && texcoords != 2) continue;
              SceneDesc s;
              s.influences = k;
              s.bone_count = k > 0 ? 8 : 0;
              s.index_type = index;
              s.weight_mode = weights;
              s.texgen = texgen;
              s.texcoord_count = texcoords;
              s.outputs = kOutputPosition | extra;
              if (texgen != TexGen::kNone) s.outputs |= kOutputTexcoord;
              scenes.push_back(s);
            }
          }
        }
      }
    }
  }
  // Outputs without positions.
  SceneDesc normals_only;
  normals_only.outputs = kOutputNormal;
  scenes.push_back(normals_only);
  SceneDesc clip_only;
  clip_only.outputs = kOutputClip;
  scenes.push_back(clip_only);
  // Tangents: with every output, a bitangent alone, Gram-Schmidt without a normal output.
  SceneDesc tangents;
  tangents.influences = 2;
  tangents.bone_count = 8;
  tangents.outputs = kOutputPosition | kOutputNormal | kOutputTangent | kOutputBitangent;
  scenes.push_back(tangents);
  SceneDesc bitangent_only;
  bitangent_only.outputs = kOutputBitangent;
  scenes.push_back(bitangent_only);
  SceneDesc orthogonalized;
  orthogonalized.outputs = kOutputTangent;
  orthogonalized.orthogonalize_tangent = true;
  scenes.push_back(orthogonalized);
  return scenes;
}

std::string describeScene(const SceneDesc& s) {
  return "influences=" + std::to_string(s.influences) +
         " u16=" + std::to_string(s.index_type == IndexType::kU16) +
         " implicit=" + std::to_string(s.weight_mode == WeightMode::kImplicitLast) +
         " texgen=" + std::to_string(static_cast<int>(s.texgen)) +
         " texcoords=" + std::to_string(s.texcoord_count) + " outputs=" + std::to_string(s.outputs);
}

TEST(MeshBuffers, HoldsExactlyTheStreamsBindWants) {
  constexpr size_t kVertices = 1000;
  for (const SceneDesc& scene : sceneSweep()) {
    SCOPED_TRACE(describeScene(scene));
    MeshBuffers buffers;
    ASSERT_TRUE(MeshBuffers::create(scene, kVertices, &buffers));
    EXPECT_EQ(buffers.vertexCount(), kVertices);
    const std::vector<Span> spans = spansOf(buffers.inputs(), buffers.outputs());
    std::vector<std::string> names;
    for (const Span& s : spans) names.push_back(s.name);
    EXPECT_EQ(names, expectedStreams(scene));

    Plan plan;
    ASSERT_TRUE(Plan::create(scene, {}, &plan));
    Binding binding;
    const Status s = plan.bind(buffers.inputs(), buffers.outputs(), kVertices, &binding);
    EXPECT_TRUE(s.ok()) << s.field << ": " << s.message;
  }
}

TEST(MeshBuffers, StreamsAreSizedAlignedStaggeredAndDisjoint) {
  SceneDesc scene = plantest::fullScene(64);
  scene.outputs |= kOutputNormal | kOutputClip;
  // 100k vertices: the float streams span many pages, as in the meshes placement is for; 1000
  // and 3: streams shorter than a page; 0: empty but non-null.
  for (size_t n : {size_t{100'000}, size_t{1000}, size_t{3}, size_t{0}}) {
    SCOPED_TRACE("n=" + std::to_string(n));
    MeshBuffers buffers;
    ASSERT_TRUE(MeshBuffers::create(scene, n, &buffers));
    const std::vector<Span> spans = spansOf(buffers.inputs(), buffers.outputs());
    ASSERT_EQ(spans.size(), 3u + 3u + 4u + 4u + 3u + 4u + 3u + 2u);
    uintptr_t lowest = UINTPTR_MAX, highest = 0;
    for (size_t k = 0; k < spans.size(); ++k) {
      const Span& s = spans[k];
      SCOPED_TRACE(s.name);
      ASSERT_NE(s.begin, 0u);
      EXPECT_EQ(s.begin % kStreamAlignmentBytes, 0u);
      EXPECT_EQ(s.begin % kStreamPageBytes, k * kStreamStaggerBytes % kStreamPageBytes);
      lowest = std::min(lowest, s.begin);
      highest = std::max(highest, s.begin + std::max<size_t>(s.bytes, 1));
      for (size_t j = 0; j < k; ++j) {
        const Span& t = spans[j];
        // Even empty streams are distinct: each reserves at least one byte here.
        const uintptr_t s_end = s.begin + std::max<size_t>(s.bytes, 1);
        const uintptr_t t_end = t.begin + std::max<size_t>(t.bytes, 1);
        EXPECT_TRUE(s_end <= t.begin || t_end <= s.begin) << "overlaps " << t.name;
      }
    }
    EXPECT_LE(highest - lowest, buffers.allocatedBytes());
    EXPECT_EQ(buffers.inputs().position[0].size, n);
    EXPECT_EQ(buffers.outputs().texcoord[1].size, n);
    // The padding stays under a page per stream.
    size_t used = 0;
    for (const Span& s : spans) used += s.bytes;
    EXPECT_LT(buffers.allocatedBytes(), used + (spans.size() + 1) * kStreamPageBytes);

    Plan plan;
    ASSERT_TRUE(Plan::create(scene, {}, &plan));
    Binding binding;
    EXPECT_TRUE(plan.bind(buffers.inputs(), buffers.outputs(), n, &binding));
  }
}

TEST(MeshBuffers, SceneWithoutExtrasGetsPositionsOnly) {
  MeshBuffers buffers;
  ASSERT_TRUE(MeshBuffers::create(SceneDesc{}, 500, &buffers));
  const std::vector<Span> spans = spansOf(buffers.inputs(), buffers.outputs());
  std::vector<std::string> names;
  for (const Span& s : spans) names.push_back(s.name);
  EXPECT_EQ(names,
            (std::vector<std::string>{"in.position[0]", "in.position[1]", "in.position[2]",
                                      "out.position[0]", "out.position[1]", "out.position[2]"}));
  // Six streams of 2000 bytes, each in a page of its own at most.
  EXPECT_LE(buffers.allocatedBytes(), 6 * kStreamPageBytes);
}

TEST(MeshBuffers, StreamsStartZeroed) {
  MeshBuffers buffers;
  ASSERT_TRUE(MeshBuffers::create(plantest::fullScene(16), 777, &buffers));
  for (const Span& s : spansOf(buffers.inputs(), buffers.outputs())) {
    const unsigned char* bytes = reinterpret_cast<const unsigned char*>(s.begin);
    EXPECT_TRUE(std::all_of(bytes, bytes + s.bytes, [](unsigned char b) { return b == 0; }))
        << s.name;
  }
}

TEST(MeshBuffers, SizesThatDoNotFitAreErrors) {
  const SceneDesc scene = plantest::fullScene(64);
  MeshBuffers buffers;
  ASSERT_TRUE(MeshBuffers::create(scene, 10, &buffers));
  const InputStreams before = buffers.inputs();
  // One stream's bytes overflow; then each stream fits but the block does not; then the block
  // (64 bytes per vertex) fits in size_t but is larger than any object may be.
  for (size_t n : {SIZE_MAX, SIZE_MAX / 2, SIZE_MAX / 8, size_t{3} << 56}) {
    SCOPED_TRACE("n=" + std::to_string(n));
    const Status s = MeshBuffers::create(scene, n, &buffers);
    EXPECT_EQ(s.code, ErrorCode::kSizeOverflow);
    EXPECT_STREQ(s.field, "vertex_count");
    EXPECT_EQ(s.value, n);
  }
  // A failed create() leaves the buffers as they were.
  EXPECT_EQ(buffers.vertexCount(), 10u);
  EXPECT_EQ(buffers.inputs().position[0].data, before.position[0].data);
}

TEST(MeshBuffers, BadArgumentsAreErrors) {
  SceneDesc bad;
  bad.influences = kMaxInfluences + 1;
  MeshBuffers buffers;
  const Status s = MeshBuffers::create(bad, 10, &buffers);
  EXPECT_EQ(s.code, ErrorCode::kInvalidScene);
  EXPECT_STREQ(s.field, "scene.influences");
  EXPECT_EQ(buffers.vertexCount(), 0u);
  EXPECT_EQ(buffers.inputs().position[0].data, nullptr);
  EXPECT_FALSE(MeshBuffers::create(SceneDesc{}, 10, nullptr));

  // An empty MeshBuffers has nothing to copy into.
  plantest::MeshBuffers source(SceneDesc{}, 10);
  EXPECT_EQ(buffers.copyInputs(source.in()).code, ErrorCode::kPlanNotReady);
}

TEST(MeshBuffers, CopiedInputsRunLikeTheirSource) {
  SceneDesc scene = plantest::fullScene(64);
  scene.texgen = TexGen::kSphereMap;
  scene.index_type = IndexType::kU16;
  scene.weight_mode = WeightMode::kImplicitLast;
  scene.outputs |= kOutputNormal | kOutputClip;
  constexpr size_t kVertices = 1237;
  plantest::MeshBuffers source(scene, kVertices);
  const std::vector<glm::mat4> bones = plantest::makeBones(64);
  Plan plan;
  ASSERT_TRUE(Plan::create(scene, {}, &plan));
  ASSERT_TRUE(plan.setFrame(plantest::makeFrame(scene, bones)));
  ASSERT_TRUE(plan.run(source.in(), source.out(), kVertices));

  MeshBuffers buffers;
  ASSERT_TRUE(MeshBuffers::create(scene, kVertices, &buffers));
  ASSERT_TRUE(buffers.copyInputs(source.in()));
  ASSERT_TRUE(plan.run(buffers.inputs(), buffers.outputs(), kVertices));
  const OutputStreams got = buffers.outputs();
  const OutputStreams want = source.out();
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(0, std::memcmp(got.position[c].data, want.position[c].data, kVertices * 4));
    EXPECT_EQ(0, std::memcmp(got.normal[c].data, want.normal[c].data, kVertices * 4));
  }
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(0, std::memcmp(got.clip[c].data, want.clip[c].data, kVertices * 4));
  }
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(0, std::memcmp(got.texcoord[c].data, want.texcoord[c].data, kVertices * 4));
  }
  // Copying the buffers' own inputs onto themselves changes nothing.
  EXPECT_TRUE(buffers.copyInputs(buffers.inputs()));
  EXPECT_EQ(buffers.inputs().position[1].data[17], source.position[1][17]);
}

TEST(MeshBuffers, CopyInputsChecksTheSourceAsBindDoes) {
  const SceneDesc scene = plantest::fullScene(64);
  plantest::MeshBuffers source(scene, 100);
  MeshBuffers buffers;
  ASSERT_TRUE(MeshBuffers::create(scene, 100, &buffers));
  WritableInputStreams writable = buffers.writableInputs();
  writable.position[0].data[5] = 42.0f;

  InputStreams missing = source.in();
  missing.normal[2] = {};
  Status s = buffers.copyInputs(missing);
  EXPECT_EQ(s.code, ErrorCode::kNullStream);
  EXPECT_STREQ(s.field, "in.normal[2]");

  InputStreams extra = source.in();
  extra.texcoord[0] = {source.position[0].data(), 100};
  EXPECT_EQ(buffers.copyInputs(extra).code, ErrorCode::kUnexpectedStream);

  InputStreams shorter = source.in();
  shorter.weight[3].size = 99;
  s = buffers.copyInputs(shorter);
  EXPECT_EQ(s.code, ErrorCode::kShortStream);
  EXPECT_STREQ(s.field, "in.weight[3]");
  // Nothing was copied by the failed calls.
  EXPECT_EQ(buffers.inputs().position[0].data[5], 42.0f);
}

TEST(MeshBuffers, MovesOwnership) {
  MeshBuffers a;
  ASSERT_TRUE(MeshBuffers::create(plantest::fullScene(8), 300, &a));
  const float* position = a.inputs().position[0].data;
  const size_t bytes = a.allocatedBytes();
  MeshBuffers b(std::move(a));
  EXPECT_EQ(b.inputs().position[0].data, position);
  EXPECT_EQ(b.allocatedBytes(), bytes);
  EXPECT_EQ(b.scene().influences, 4u);
  EXPECT_EQ(a.inputs().position[0].data, nullptr);  // NOLINT(bugprone-use-after-move)
  EXPECT_EQ(a.allocatedBytes(), 0u);
  MeshBuffers c;
  ASSERT_TRUE(MeshBuffers::create(SceneDesc{}, 10, &c));
  c = std::move(b);
  EXPECT_EQ(c.inputs().position[0].data, position);
  EXPECT_EQ(c.vertexCount(), 300u);
}

}  // namespace
}  // namespace vertexpipe
