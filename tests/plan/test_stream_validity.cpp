// SPDX-License-Identifier: MIT
// Plan::bind() validation: every stream of three scenes made null, short, or given when unused,
// one at a time; overlaps; byte sizes that overflow. Each error names the stream.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "plan_test_util.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

using plantest::MeshBuffers;

// Calls f(name, stream) for every stream of `in` and `out`, in the order of the structs.
template <class F>
void forEachStream(InputStreams& in, OutputStreams& out, F&& f) {
  auto each = [&f](const char* group, auto& streams) {
    int i = 0;
    for (auto& s : streams) f(std::string(group) + "[" + std::to_string(i++) + "]", s);
  };
  each("in.position", in.position);
  each("in.normal", in.normal);
  each("in.texcoord", in.texcoord);
  each("in.bone_index_u8", in.bone_index_u8);
  each("in.bone_index_u16", in.bone_index_u16);
  each("in.weight", in.weight);
  each("in.tangent", in.tangent);
  each("out.position", out.position);
  each("out.clip", out.clip);
  each("out.normal", out.normal);
  each("out.texcoord", out.texcoord);
  each("out.tangent", out.tangent);
  each("out.bitangent", out.bitangent);
}

constexpr int kStreamCount = 3 + 3 + 2 + 3 * kMaxInfluences + 4 + 3 + 4 + 3 + 4 + 4 + 3;

// Storage for streams a scene does not use, big enough for any vertex count used here.
template <class T>
T* spareStorage() {
  static std::remove_const_t<T> storage[256] = {};
  return storage;
}

struct Case {
  const char* name;
  SceneDesc scene;
};

std::vector<Case> scenes() {
  std::vector<Case> cases;
  {
    SceneDesc s;  // every input of one index width, every output
    s.influences = kMaxInfluences;
    s.bone_count = 8;
    s.texgen = TexGen::kPassThrough;
    s.texcoord_count = 4;
    s.outputs = kOutputPosition | kOutputClip | kOutputNormal | kOutputTexcoord | kOutputTangent |
                kOutputBitangent;
    cases.push_back({"everything", s});
  }
  {
    SceneDesc s;  // a bitangent alone: tangents and normals in, no normal out
    s.outputs = kOutputPosition | kOutputBitangent;
    cases.push_back({"bitangent-only", s});
  }
  {
    SceneDesc s;  // the minimum: positions in, positions out
    cases.push_back({"minimal", s});
  }
  {
    SceneDesc s;  // uint16 indices, implicit last weight, two texcoords
    s.influences = 3;
    s.index_type = IndexType::kU16;
    s.weight_mode = WeightMode::kImplicitLast;
    s.bone_count = 300;
    s.texgen = TexGen::kCameraSpacePosition;
    s.outputs = kOutputNormal | kOutputTexcoord;
    cases.push_back({"u16-implicit", s});
  }
  {
    SceneDesc s;  // the run-time influence count: six u16 influences, five weights stored
    s.influences = 6;
    s.index_type = IndexType::kU16;
    s.weight_mode = WeightMode::kImplicitLast;
    s.bone_count = 300;
    s.outputs = kOutputPosition | kOutputNormal;
    cases.push_back({"u16-implicit-6", s});
  }
  return cases;
}

class StreamValidity : public ::testing::TestWithParam<Case> {
 protected:
  static constexpr size_t kVertices = 37;
  void SetUp() override {
    PlanOptions o;
    o.isa = Isa::kScalar;
    ASSERT_TRUE(Plan::create(GetParam().scene, o, &plan_));
  }
  Plan plan_;
};

TEST_P(StreamValidity, CompleteStreamsBind) {
  MeshBuffers mesh(GetParam().scene, kVertices);
  Binding binding;
  const Status s = plan_.bind(mesh.in(), mesh.out(), kVertices, &binding);
  ASSERT_TRUE(s.ok()) << s.field << ": " << s.message;
  EXPECT_EQ(binding.vertex_count, kVertices);
  EXPECT_NE(binding.plan_id, 0u);
  // Longer streams than the vertex count are fine.
  EXPECT_TRUE(plan_.bind(mesh.in(), mesh.out(), kVertices - 5, &binding));
}

// requiredStreams() is the public statement of the rule this file checks bind() against with
// its own (plan_test_util.h): the two agree stream by stream, and streamNames() names them.
TEST_P(StreamValidity, RequiredStreamsAreTheOnesBindNeeds) {
  MeshBuffers mesh(GetParam().scene, kVertices);
  InputStreams in = mesh.in();
  OutputStreams out = mesh.out();
  const StreamSet need = requiredStreams(GetParam().scene);
  const bool* flags[] = {need.in.position,      need.in.normal,         need.in.texcoord,
                         need.in.bone_index_u8, need.in.bone_index_u16, need.in.weight,
                         need.in.tangent,       need.out.position,      need.out.clip,
                         need.out.normal,       need.out.texcoord,      need.out.tangent,
                         need.out.bitangent};
  constexpr int k = kMaxInfluences;
  const int counts[] = {3, 3, 2, k, k, k, 4, 3, 4, 3, 4, 4, 3};
  std::vector<bool> required;
  for (int g = 0; g < 13; ++g) {
    for (int c = 0; c < counts[g]; ++c) required.push_back(flags[g][c]);
  }
  std::vector<std::string> given_names;
  size_t index = 0;
  forEachStream(in, out, [&](const std::string& name, const auto& stream) {
    EXPECT_EQ(stream.data != nullptr, static_cast<bool>(required[index])) << name;
    if (stream.data != nullptr) given_names.push_back(name);
    ++index;
  });
  const char* names[kStreamCount];
  const size_t n = streamNames(need, names, kStreamCount);
  ASSERT_EQ(n, given_names.size());
  for (size_t i = 0; i < n; ++i) EXPECT_EQ(given_names[i], names[i]);
  EXPECT_EQ(streamNames(need, nullptr, 0), n);  // counts without writing
}

TEST_P(StreamValidity, EachStreamNullShortOrUnexpected) {
  MeshBuffers mesh(GetParam().scene, kVertices);
  OutputStreams outputs = mesh.out();
  int needed_count = 0;
  for (int target = 0; target < kStreamCount; ++target) {
    // Null, short, and (for unused streams) present: one scope per stream and fault.
    for (int fault = 0; fault < 2; ++fault) {
      InputStreams in = mesh.in();
      OutputStreams out = outputs;
      std::string name;
      bool needed = false;
      ErrorCode expected = ErrorCode::kOk;
      uint64_t expected_value = 0;
      int index = 0;
      forEachStream(in, out, [&](const std::string& stream_name, auto& stream) {
        if (index++ != target) return;
        name = stream_name;
        needed = stream.data != nullptr;
        if (needed && fault == 0) {
          stream.data = nullptr;
          expected = ErrorCode::kNullStream;
        } else if (needed) {
          stream.size = kVertices - 1;
          expected = ErrorCode::kShortStream;
          expected_value = kVertices - 1;
        } else if (fault == 0) {
          using T = std::remove_pointer_t<decltype(stream.data)>;
          stream.data = spareStorage<T>();
          stream.size = kVertices;
          expected = ErrorCode::kUnexpectedStream;
          expected_value = kVertices;
        } else {
          stream.size = 3;  // a size without data is a setup bug too
          expected = ErrorCode::kUnexpectedStream;
          expected_value = 3;
        }
      });
      if (fault == 0 && needed) ++needed_count;
      Binding binding;
      binding.vertex_count = 12345;
      const Status s = plan_.bind(in, out, kVertices, &binding);
      SCOPED_TRACE(name + (fault == 0 ? " fault 0" : " fault 1"));
      EXPECT_EQ(s.code, expected) << errorCodeName(s.code) << " " << s.field;
      EXPECT_EQ(name, s.field);
      EXPECT_EQ(s.value, expected_value);
      EXPECT_EQ(binding.vertex_count, 12345u) << "a failed bind must not touch the binding";
    }
  }
  EXPECT_GT(needed_count, 0);
}

INSTANTIATE_TEST_SUITE_P(Scenes, StreamValidity, ::testing::ValuesIn(scenes()),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           std::string n = param_info.param.name;
                           for (char& c : n) c = c == '-' ? '_' : c;
                           return n;
                         });

class BindChecks : public ::testing::Test {
 protected:
  static constexpr size_t kVertices = 40;
  void SetUp() override {
    scene_.influences = 4;
    scene_.bone_count = 4;
    scene_.texgen = TexGen::kCameraSpaceNormal;
    scene_.texcoord_count = 4;
    scene_.outputs = kOutputPosition | kOutputNormal | kOutputTexcoord;
    PlanOptions o;
    o.isa = Isa::kScalar;
    ASSERT_TRUE(Plan::create(scene_, o, &plan_));
  }
  Status bind(const InputStreams& in, const OutputStreams& out, size_t n = kVertices) {
    Binding b;
    return plan_.bind(in, out, n, &b);
  }
  SceneDesc scene_;
  Plan plan_;
};

TEST_F(BindChecks, OutputOnInput) {
  MeshBuffers mesh(scene_, kVertices);
  OutputStreams out = mesh.out();
  out.position[0] = {const_cast<float*>(mesh.position[0].data()), kVertices};
  const Status s = bind(mesh.in(), out);
  EXPECT_EQ(s.code, ErrorCode::kAliasing);
  EXPECT_STREQ(s.field, "out.position[0]");
  EXPECT_STREQ(s.message, "overlaps in.position[0]");
}

TEST_F(BindChecks, OutputOnOutputByOneElement) {
  MeshBuffers mesh(scene_, kVertices);
  std::vector<float> shared(2 * kVertices);
  OutputStreams out = mesh.out();
  out.position[1] = {shared.data(), kVertices};
  out.normal[2] = {shared.data() + kVertices - 1, kVertices};
  Status s = bind(mesh.in(), out);
  EXPECT_EQ(s.code, ErrorCode::kAliasing);
  EXPECT_STREQ(s.field, "out.normal[2]");
  EXPECT_STREQ(s.message, "overlaps out.position[1]");
  // Adjacent but not overlapping is fine.
  out.normal[2] = {shared.data() + kVertices, kVertices};
  s = bind(mesh.in(), out);
  EXPECT_TRUE(s.ok()) << s.field << ": " << s.message;
  // Only the bound vertices count: with fewer vertices the same streams no longer overlap.
  out.normal[2] = {shared.data() + kVertices / 2, kVertices};
  EXPECT_EQ(bind(mesh.in(), out).code, ErrorCode::kAliasing);
  EXPECT_TRUE(bind(mesh.in(), out, kVertices / 2));
}

TEST_F(BindChecks, OutputOnByteSizedIndices) {
  MeshBuffers mesh(scene_, kVertices);
  std::vector<float> shared(2 * kVertices);
  InputStreams in = mesh.in();
  OutputStreams out = mesh.out();
  // The indices occupy bytes [12, 12 + 40) of `shared`, i.e. floats 3..12.
  in.bone_index_u8[2] = {reinterpret_cast<const uint8_t*>(shared.data() + 3), kVertices};
  out.texcoord[3] = {shared.data() + 12, kVertices};
  Status s = bind(in, out);
  EXPECT_EQ(s.code, ErrorCode::kAliasing);
  EXPECT_STREQ(s.field, "out.texcoord[3]");
  EXPECT_STREQ(s.message, "overlaps in.bone_index_u8[2]");
  out.texcoord[3] = {shared.data() + 13, kVertices};
  EXPECT_TRUE(bind(in, out));
}

TEST_F(BindChecks, InputsMayShareMemory) {
  MeshBuffers mesh(scene_, kVertices);
  InputStreams in = mesh.in();
  in.normal[1] = in.normal[0];  // read-only streams may alias each other
  in.weight[3] = in.position[2];
  EXPECT_TRUE(bind(in, mesh.out()));
}

TEST_F(BindChecks, ZeroVerticesStillNeedsEveryStream) {
  MeshBuffers mesh(scene_, kVertices);
  InputStreams in = mesh.in();
  EXPECT_TRUE(bind(in, mesh.out(), 0));
  in.weight[2] = {};
  const Status s = bind(in, mesh.out(), 0);
  EXPECT_EQ(s.code, ErrorCode::kNullStream);
  EXPECT_STREQ(s.field, "in.weight[2]");
  // Overlap cannot matter when nothing is touched.
  OutputStreams out = mesh.out();
  out.position[0] = out.position[1];
  EXPECT_TRUE(bind(mesh.in(), out, 0));
}

TEST_F(BindChecks, VertexCountOverflowsBytes) {
  MeshBuffers mesh(scene_, kVertices);
  const Status s = bind(mesh.in(), mesh.out(), SIZE_MAX / sizeof(float) + 1);
  EXPECT_EQ(s.code, ErrorCode::kSizeOverflow);
  EXPECT_STREQ(s.field, "vertex_count");
}

TEST_F(BindChecks, StreamPastTheEndOfTheAddressSpace) {
  // Never dereferenced: bind() only does arithmetic on the address.
  MeshBuffers mesh(scene_, kVertices);
  InputStreams in = mesh.in();
  const uintptr_t near_top = (UINTPTR_MAX - 64) & ~uintptr_t{63};
  in.position[1] = {reinterpret_cast<const float*>(near_top), SIZE_MAX / 8};
  const Status s = bind(in, mesh.out());
  EXPECT_EQ(s.code, ErrorCode::kSizeOverflow);
  EXPECT_STREQ(s.field, "in.position[1]");
}

TEST_F(BindChecks, StrideMustBeAMultipleOfTheElementSize) {
  MeshBuffers mesh(scene_, kVertices);
  std::vector<float> wide(8 * kVertices);
  InputStreams in = mesh.in();
  in.weight[1] = {wide.data(), kVertices, 6};
  Status s = bind(in, mesh.out());
  EXPECT_EQ(s.code, ErrorCode::kInvalidStride);
  EXPECT_STREQ(s.field, "in.weight[1]");
  EXPECT_EQ(s.value, 6u);
  in.weight[1] = {wide.data(), kVertices, 8};
  EXPECT_TRUE(bind(in, mesh.out()));
  // One-byte indices take any stride; an explicit stride equal to the element size is packed.
  in.bone_index_u8[0] = {reinterpret_cast<const uint8_t*>(wide.data()), kVertices, 3};
  in.position[0].stride = sizeof(float);
  EXPECT_TRUE(bind(in, mesh.out()));
}

// Outputs of one interleaved vertex share a stride and never a byte; bind() tells them apart
// by their offsets within the stride.
TEST_F(BindChecks, InterleavedOutputsOverlapOnlyWhereTheirBytesDo) {
  MeshBuffers mesh(scene_, kVertices);
  constexpr size_t kStride = 10 * sizeof(float);  // position, normal, 4 texcoords
  std::vector<float> vertex(10 * kVertices);
  char* base = reinterpret_cast<char*>(vertex.data());
  auto at = [&](size_t offset) { return reinterpret_cast<float*>(base + offset); };
  OutputStreams out;
  for (int c = 0; c < 3; ++c) out.position[c] = {at(4 * c), kVertices, kStride};
  for (int c = 0; c < 3; ++c) out.normal[c] = {at(12 + 4 * c), kVertices, kStride};
  for (int c = 0; c < 4; ++c) out.texcoord[c] = {at(24 + 4 * c), kVertices, kStride};
  EXPECT_TRUE(bind(mesh.in(), out));

  OutputStreams same_offset = out;
  same_offset.normal[1] = {at(4), kVertices, kStride};  // on position[1]
  Status s = bind(mesh.in(), same_offset);
  EXPECT_EQ(s.code, ErrorCode::kAliasing);
  EXPECT_STREQ(s.field, "out.normal[1]");
  EXPECT_STREQ(s.message, "overlaps out.position[1]");

  OutputStreams straddling = out;
  straddling.texcoord[3] = {at(38), kVertices, kStride};  // bytes 38..41: into the next vertex
  s = bind(mesh.in(), straddling);
  EXPECT_EQ(s.code, ErrorCode::kAliasing);
  EXPECT_STREQ(s.field, "out.texcoord[3]");
  EXPECT_STREQ(s.message, "overlaps out.position[0]");

  // Streams of different strides over one span count as overlapping.
  OutputStreams other_stride = out;
  other_stride.texcoord[3] = {at(36), kVertices / 2, 2 * kStride};
  EXPECT_EQ(bind(mesh.in(), other_stride, kVertices / 2).code, ErrorCode::kAliasing);
}

TEST_F(BindChecks, InvalidPlanOrBinding) {
  MeshBuffers mesh(scene_, kVertices);
  Plan empty;
  Binding b;
  EXPECT_EQ(empty.bind(mesh.in(), mesh.out(), kVertices, &b).code, ErrorCode::kPlanNotReady);
  const Status s = plan_.bind(mesh.in(), mesh.out(), kVertices, nullptr);
  EXPECT_FALSE(s.ok());
  EXPECT_STREQ(s.field, "binding");
}

}  // namespace
}  // namespace vertexpipe
