// SPDX-License-Identifier: MIT
// Strided streams on every ISA: interleaved inputs and outputs in several vertex layouts give
// the same bytes as the packed streams of the same plan (the format stages only move data),
// for every vertex count and range; nothing is read past the last element of an interleaved
// buffer (guard pages) and nothing between output elements is written; write-once outputs that
// tile a vertex take the whole-line path and write the same bytes. Interleaved inputs larger
// than the caches take the streamed path (half blocks, the next block prefetched): the same
// bytes again, and nothing past the buffer read there either.
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "kernel_test_util.h"
#include "pipeline.h"  // kStreamedBytes

namespace vertexpipe::kernel_test {
namespace {

constexpr uint32_t kBones = 64;
constexpr uint64_t kSeed = 0x57d1de;
constexpr unsigned char kUntouched = 0xA5;

// The scenes: the full pipeline with every output, u16 implicit weights with the orthogonal
// sphere map and 4 texture outputs, an unskinned pass-through (texture coordinates read), the
// bone-matrix positions + normals transform alone (no shading stage), and the run-time
// influence count: eight u8 influences (glTF's JOINTS_0 and JOINTS_1 side by side: one index
// group of eight, two weight groups of four) and six u16 ones with an implied last weight.
// Tangents ride along: the full pipeline writes tangent and bitangent (Gram-Schmidt on), the
// second scene a bitangent alone (its T_c in the block scratch), the bone-matrix transform an
// unnormalized tangent straight from the transform.
std::vector<SceneDesc> stridedScenes() {
  std::vector<SceneDesc> scenes;
  RuntimeSwitches s;
  s.out_clip = true;
  SceneDesc full = makeScene(4, NormalKind::kTransformNormalize, TexGenKind::kReflectLocal,
                             Precision::kRefined, s, kBones);
  full.outputs |= kOutputNormal | kOutputTangent | kOutputBitangent;
  full.orthogonalize_tangent = true;
  scenes.push_back(full);
  s = RuntimeSwitches{};
  s.index_u16 = true;
  s.implicit_last = true;
  s.texcoord_count = 4;
  SceneDesc sphere = makeScene(3, NormalKind::kTransform, TexGenKind::kSphereOrthogonal,
                               Precision::kExact, s, kBones);
  sphere.outputs |= kOutputBitangent;
  scenes.push_back(sphere);
  s = RuntimeSwitches{};
  s.texcoord_count = 3;
  scenes.push_back(makeScene(0, NormalKind::kNone, TexGenKind::kPassThrough,
                             Precision::kDeterministic, s, kBones));
  s = RuntimeSwitches{};
  s.bone_matrix = true;
  SceneDesc skin =
      makeScene(4, NormalKind::kTransform, TexGenKind::kNone, Precision::kFast, s, kBones);
  skin.outputs = kOutputPosition | kOutputNormal | kOutputTangent;
  skin.normalize_tangent = false;
  scenes.push_back(skin);
  s = RuntimeSwitches{};
  SceneDesc eight = makeScene(8, NormalKind::kTransformNormalize, TexGenKind::kNone,
                              Precision::kRefined, s, kBones);
  eight.outputs = kOutputPosition | kOutputNormal;
  scenes.push_back(eight);
  s.index_u16 = true;
  s.implicit_last = true;
  scenes.push_back(
      makeScene(6, NormalKind::kNone, TexGenKind::kNone, Precision::kExact, s, kBones));
  return scenes;
}

// Where each stream's element sits in an interleaved vertex; kAbsent for streams the scene
// does not use.
constexpr size_t kAbsent = ~size_t{0};
struct InputLayout {
  size_t stride = 0;
  size_t position[3], normal[3], texcoord[2], index[kMaxInfluences], weight[kMaxInfluences],
      tangent[4];
};
struct OutputLayout {
  size_t stride = 0;  // 0: packed outputs
  size_t position[3], clip[4], normal[3], texcoord[4], tangent[4], bitangent[3];
};

enum class InputKind {
  kGltf,       // position, normal, uv, weights, joints in that order, components side by side
  kReversed,   // attributes in reverse order after 8 bytes of something else, JOINTS_1 apart
  kScattered,  // every component apart, position z y x: no groups, one component each
};
enum class OutputKind {
  kTight,   // position, normal, clip, texcoord side by side: tiles the vertex
  kGapped,  // 4 bytes between attributes that no stream owns
  kPacked,  // one array per component
};

// Assigns offsets to the streams `need` marks, attribute by attribute, in `order`.
class OffsetAssigner {
 public:
  OffsetAssigner(size_t start, size_t gap) : next_(start), gap_(gap) {}
  void attribute(size_t* offsets, const bool* needed, int n, size_t element, bool reversed) {
    next_ = (next_ + 3) / 4 * 4;  // attributes start 4-byte aligned, as glTF requires
    bool any = false;
    for (int k = 0; k < n; ++k) {
      const int c = reversed ? n - 1 - k : k;
      offsets[c] = kAbsent;
      if (!needed[c]) continue;
      offsets[c] = next_;
      next_ += element + (reversed ? gap_ : 0);
      any = true;
    }
    if (any) next_ += gap_;
  }
  size_t end() const { return next_; }

 private:
  size_t next_;
  size_t gap_;
};

size_t roundUp(size_t n, size_t to) { return (n + to - 1) / to * to; }

InputLayout inputLayout(const SceneDesc& scene, InputKind kind) {
  const StreamSet need = requiredStreams(scene);
  const bool u16 = scene.index_type == IndexType::kU16;
  const bool* index_need = u16 ? need.in.bone_index_u16 : need.in.bone_index_u8;
  const size_t index_bytes = u16 ? 2 : 1;
  InputLayout l;
  const bool scattered = kind == InputKind::kScattered;
  OffsetAssigner a(kind == InputKind::kReversed ? 8 : 0, scattered ? 4 : 0);
  auto floats = [&](size_t* offsets, const bool* needed, int n) {
    a.attribute(offsets, needed, n, 4, scattered);
  };
  if (kind == InputKind::kReversed) {
    // JOINTS_0 and JOINTS_1 apart, the weights between them: two index groups, the second from
    // influence 4.
    a.attribute(l.index, index_need, 4, index_bytes, false);
    floats(l.weight, need.in.weight, kMaxInfluences);
    a.attribute(l.index + 4, index_need + 4, kMaxInfluences - 4, index_bytes, false);
    floats(l.texcoord, need.in.texcoord, 2);
    floats(l.tangent, need.in.tangent, 4);
    floats(l.normal, need.in.normal, 3);
    floats(l.position, need.in.position, 3);
  } else {
    floats(l.position, need.in.position, 3);
    floats(l.normal, need.in.normal, 3);
    floats(l.tangent, need.in.tangent, 4);
    floats(l.texcoord, need.in.texcoord, 2);
    floats(l.weight, need.in.weight, kMaxInfluences);
    a.attribute(l.index, index_need, kMaxInfluences, index_bytes, false);
  }
  l.stride = roundUp(a.end(), 4);
  return l;
}

OutputLayout outputLayout(const SceneDesc& scene, OutputKind kind) {
  OutputLayout l;
  const StreamSet need = requiredStreams(scene);
  OffsetAssigner a(0, kind == OutputKind::kGapped ? 4 : 0);
  a.attribute(l.position, need.out.position, 3, 4, false);
  a.attribute(l.normal, need.out.normal, 3, 4, false);
  a.attribute(l.clip, need.out.clip, 4, 4, false);
  a.attribute(l.texcoord, need.out.texcoord, 4, 4, false);
  a.attribute(l.tangent, need.out.tangent, 4, 4, false);
  a.attribute(l.bitangent, need.out.bitangent, 3, 4, false);
  l.stride = kind == OutputKind::kPacked ? 0 : a.end();
  return l;
}

// One past the last byte of the last vertex's elements: the bytes the streams own, no more.
template <size_t N>
size_t lastByte(const size_t (&offsets)[N], size_t element, size_t end) {
  for (size_t o : offsets) {
    if (o != kAbsent) end = std::max(end, o + element);
  }
  return end;
}
size_t vertexBytes(const InputLayout& l, size_t index_bytes) {
  size_t end = 0;
  end = lastByte(l.position, 4, end), end = lastByte(l.normal, 4, end);
  end = lastByte(l.texcoord, 4, end), end = lastByte(l.weight, 4, end);
  end = lastByte(l.tangent, 4, end);
  return lastByte(l.index, index_bytes, end);
}
size_t vertexBytes(const OutputLayout& l) {
  size_t end = 0;
  end = lastByte(l.position, 4, end), end = lastByte(l.normal, 4, end);
  end = lastByte(l.clip, 4, end), end = lastByte(l.tangent, 4, end);
  end = lastByte(l.bitangent, 4, end);
  return lastByte(l.texcoord, 4, end);
}
// The buffer of `count` vertices ends with the last element's last byte.
size_t bufferBytes(size_t count, size_t stride, size_t vertex_bytes) {
  return count == 0 ? 0 : (count - 1) * stride + vertex_bytes;
}

// Interleaves the mesh's inputs into `buffer` (bufferBytes() long) and returns the streams.
InputStreams interleave(const TestMesh& mesh, const SceneDesc& scene, const InputLayout& l,
                        unsigned char* buffer) {
  const InputStreams packed = mesh.streams(scene);
  InputStreams in;
  auto place = [&](const auto* from, auto* to, const size_t* offsets, int n) {
    for (int c = 0; c < n; ++c) {
      if (offsets[c] == kAbsent) continue;
      using T = std::remove_const_t<std::remove_pointer_t<decltype(from[c].data)>>;
      for (size_t i = 0; i < mesh.count; ++i) {
        std::memcpy(buffer + i * l.stride + offsets[c], &from[c].data[i], sizeof(T));
      }
      to[c] = {reinterpret_cast<const T*>(buffer + offsets[c]), mesh.count, l.stride};
    }
  };
  place(packed.position, in.position, l.position, 3);
  place(packed.normal, in.normal, l.normal, 3);
  place(packed.texcoord, in.texcoord, l.texcoord, 2);
  place(packed.weight, in.weight, l.weight, kMaxInfluences);
  place(packed.tangent, in.tangent, l.tangent, 4);
  if (scene.index_type == IndexType::kU16) {
    place(packed.bone_index_u16, in.bone_index_u16, l.index, kMaxInfluences);
  } else {
    place(packed.bone_index_u8, in.bone_index_u8, l.index, kMaxInfluences);
  }
  return in;
}

OutputStreams interleavedOutputs(const OutputLayout& l, size_t count, unsigned char* buffer) {
  OutputStreams out;
  auto place = [&](Stream<float>* to, const size_t* offsets, int n) {
    for (int c = 0; c < n; ++c) {
      if (offsets[c] != kAbsent) {
        to[c] = {reinterpret_cast<float*>(buffer + offsets[c]), count, l.stride};
      }
    }
  };
  place(out.position, l.position, 3);
  place(out.clip, l.clip, 4);
  place(out.normal, l.normal, 3);
  place(out.texcoord, l.texcoord, 4);
  place(out.tangent, l.tangent, 4);
  place(out.bitangent, l.bitangent, 3);
  return out;
}

// The floats a run wrote, stream by stream, for comparison with the packed run.
std::vector<float> gather(const OutputStreams& out, size_t count) {
  std::vector<float> values;
  auto take = [&](const Stream<float>* streams, int n) {
    for (int c = 0; c < n; ++c) {
      if (streams[c].data == nullptr) continue;
      for (size_t i = 0; i < count; ++i) {
        float v;
        std::memcpy(&v, &streams[c][i], sizeof v);
        values.push_back(v);
      }
    }
  };
  take(out.position, 3), take(out.clip, 4), take(out.normal, 3), take(out.texcoord, 4);
  take(out.tangent, 4), take(out.bitangent, 3);
  return values;
}

bool sameBytes(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

Plan makePlan(const SceneDesc& scene, Isa isa, const TestMesh& mesh) {
  PlanOptions options;
  options.isa = isa;
  Plan plan;
  EXPECT_TRUE(Plan::create(scene, options, &plan));
  EXPECT_TRUE(plan.setFrame(mesh.frame(scene)));
  return plan;
}

// The plan of `scene` for a mesh of `count` vertices and what it writes to packed streams: the
// bytes every strided run of it must reproduce.
struct PackedRun {
  TestMesh mesh;
  Plan plan;
  std::vector<float> want;
};
PackedRun packedRun(const SceneDesc& scene, Isa isa, size_t count) {
  PackedRun run{makeMesh(count, kBones, scene.handedness == Handedness::kRight, kSeed), {}, {}};
  run.plan = makePlan(scene, isa, run.mesh);
  Outputs packed;
  packed.allocate(scene, count);
  OutputStreams out = packed.streams();
  EXPECT_TRUE(run.plan.run(run.mesh.streams(scene), out, count));
  run.want = gather(out, count);
  return run;
}

using Strided = PerIsa;

const char* inputName(InputKind k) {
  return k == InputKind::kGltf ? "gltf" : k == InputKind::kReversed ? "reversed" : "scattered";
}
const char* outputName(OutputKind k) {
  return k == OutputKind::kTight ? "tight" : k == OutputKind::kGapped ? "gapped" : "packed";
}

// Every layout pair and output memory, every count around the lane widths and the block size,
// run whole and as three ranges, in guarded buffers whose last byte is the last element's.
TEST_P(Strided, SameBytesAsPackedStreamsWithinGuardedBuffers) {
  const size_t counts[] = {0, 1, 2, 3, 5, 8, 15, 16, 17, 33, 49, 127, 128, 129, 300, 1001};
  const InputKind inputs[] = {InputKind::kGltf, InputKind::kReversed, InputKind::kScattered};
  const OutputKind outputs[] = {OutputKind::kTight, OutputKind::kGapped, OutputKind::kPacked};
  const OutputStreams::Memory memories[] = {OutputStreams::Memory::kCached,
                                            OutputStreams::Memory::kWriteOnce};
  int runs = 0, whole_line_runs = 0;
  for (const SceneDesc& scene : stridedScenes()) {
    for (size_t count : counts) {
      const PackedRun reference = packedRun(scene, isa(), count);
      const TestMesh& mesh = reference.mesh;
      const Plan& plan = reference.plan;
      const std::vector<float>& want = reference.want;
      const size_t index_bytes = scene.index_type == IndexType::kU16 ? 2 : 1;
      for (InputKind ik : inputs) {
        const InputLayout il = inputLayout(scene, ik);
        GuardedRegion in_region(bufferBytes(count, il.stride, vertexBytes(il, index_bytes)));
        auto* in_buffer = static_cast<unsigned char*>(in_region.data());
        ASSERT_NE(in_buffer, nullptr);
        const InputStreams in = interleave(mesh, scene, il, in_buffer);
        for (OutputKind ok : outputs) {
          const OutputLayout ol = outputLayout(scene, ok);
          for (OutputStreams::Memory memory : memories) {
            const std::string what =
                std::string(isaName(isa())) + " " + plan.describe() + " in " + inputName(ik) +
                " out " + outputName(ok) +
                (memory == OutputStreams::Memory::kWriteOnce ? " write-once" : "") + " count " +
                std::to_string(count);
            Outputs packed_storage;
            OutputStreams out;
            std::unique_ptr<GuardedRegion> out_region;
            unsigned char* out_buffer = nullptr;
            size_t out_bytes = 0;
            if (ol.stride == 0) {
              packed_storage.allocate(scene, count);
              out = packed_storage.streams();
            } else {
              out_bytes = bufferBytes(count, ol.stride, vertexBytes(ol));
              out_region = std::make_unique<GuardedRegion>(out_bytes);
              out_buffer = static_cast<unsigned char*>(out_region->data());
              ASSERT_NE(out_buffer, nullptr);
              std::memset(out_buffer, kUntouched, out_bytes);
              out = interleavedOutputs(ol, count, out_buffer);
            }
            out.memory = memory;
            Binding binding;
            ASSERT_TRUE(plan.bind(in, out, count, &binding)) << what;
            const bool tiles = ok == OutputKind::kTight;
            EXPECT_EQ(binding.whole_lines, tiles && memory == OutputStreams::Memory::kWriteOnce)
                << what;
            whole_line_runs += binding.whole_lines ? 1 : 0;
            // Three ranges, the first and last off any lane or line boundary.
            const size_t cut1 = count / 3 + 1 < count ? count / 3 + 1 : count;
            const size_t cut2 = cut1 + (count - cut1) / 2;
            ASSERT_TRUE(plan.run(binding, 0, cut1)) << what;
            ASSERT_TRUE(plan.run(binding, cut2, count - cut2)) << what;
            ASSERT_TRUE(plan.run(binding, cut1, cut2 - cut1)) << what;
            EXPECT_TRUE(sameBytes(gather(out, count), want)) << what;
            if (ok == OutputKind::kGapped) {
              // The bytes between attributes belong to no stream: never written.
              for (size_t i = 0; i + 1 < count; ++i) {
                for (size_t b = 0; b < ol.stride; ++b) {
                  bool owned = false;
                  auto owns = [&](const size_t* offsets, int n) {
                    for (int c = 0; c < n; ++c) {
                      owned |= offsets[c] != kAbsent && b >= offsets[c] && b < offsets[c] + 4;
                    }
                  };
                  owns(ol.position, 3), owns(ol.clip, 4), owns(ol.normal, 3);
                  owns(ol.texcoord, 4), owns(ol.tangent, 4), owns(ol.bitangent, 3);
                  if (!owned) {
                    ASSERT_EQ(out_buffer[i * ol.stride + b], kUntouched)
                        << what << ": vertex " << i << " byte " << b;
                  }
                }
              }
            }
            ++runs;
          }
        }
      }
    }
  }
  std::printf("[ kernels ] %s: %d strided runs (%d whole-line), the packed bytes every time\n",
              isaName(isa()), runs, whole_line_runs);
}

// An interleaved input buffer just over kStreamedBytes, the full pipeline, tiled outputs
// cached and write-once: the whole mesh as one run and as three ranges cut off the block and
// lane boundaries, and the last 77 vertices alone (a range near the buffer's guarded end).
TEST_P(Strided, InputsFromMemorySameBytesAsPackedStreams) {
  const SceneDesc scene = stridedScenes().front();
  const InputLayout il = inputLayout(scene, InputKind::kGltf);
  const size_t count = detail::kStreamedBytes / il.stride + 1001;
  const PackedRun reference = packedRun(scene, isa(), count);
  const Plan& plan = reference.plan;
  const std::vector<float>& want = reference.want;
  GuardedRegion in_region(bufferBytes(count, il.stride, vertexBytes(il, 1)));
  auto* in_buffer = static_cast<unsigned char*>(in_region.data());
  ASSERT_NE(in_buffer, nullptr);
  const InputStreams in = interleave(reference.mesh, scene, il, in_buffer);
  ASSERT_GT(count * il.stride, detail::kStreamedBytes);
  const OutputLayout ol = outputLayout(scene, OutputKind::kTight);
  for (OutputStreams::Memory memory :
       {OutputStreams::Memory::kCached, OutputStreams::Memory::kWriteOnce}) {
    const std::string what = std::string(isaName(isa())) + " " + plan.describe() +
                             (memory == OutputStreams::Memory::kWriteOnce ? " write-once" : "");
    GuardedRegion out_region(bufferBytes(count, ol.stride, vertexBytes(ol)));
    auto* out_buffer = static_cast<unsigned char*>(out_region.data());
    ASSERT_NE(out_buffer, nullptr);
    OutputStreams out = interleavedOutputs(ol, count, out_buffer);
    out.memory = memory;
    Binding binding;
    ASSERT_TRUE(plan.bind(in, out, count, &binding)) << what;
    ASSERT_TRUE(plan.run(binding, 0, count)) << what;
    EXPECT_TRUE(sameBytes(gather(out, count), want)) << what << ", one run";
    std::memset(out_buffer, kUntouched, bufferBytes(count, ol.stride, vertexBytes(ol)));
    const size_t cut1 = count / 3 + 5, cut2 = 2 * count / 3 + 70;
    ASSERT_TRUE(plan.run(binding, cut2, count - cut2)) << what;
    ASSERT_TRUE(plan.run(binding, 0, cut1)) << what;
    ASSERT_TRUE(plan.run(binding, cut1, cut2 - cut1)) << what;
    EXPECT_TRUE(sameBytes(gather(out, count), want)) << what << ", three ranges";
    std::memset(out_buffer, kUntouched, bufferBytes(count, ol.stride, vertexBytes(ol)));
    ASSERT_TRUE(plan.run(binding, count - 77, 77)) << what;
    const std::vector<float> tail = gather(out, count);
    const size_t floats_per_stream = count;
    bool same = true;
    for (size_t k = 0; k < tail.size(); ++k) {
      if (k % floats_per_stream >= count - 77) same &= std::memcmp(&tail[k], &want[k], 4) == 0;
    }
    EXPECT_TRUE(same) << what << ", the last 77 vertices";
  }
}

INSTANTIATE_TEST_SUITE_P(Isa, Strided, ::testing::ValuesIn(kAllIsas), isaParamName);

}  // namespace
}  // namespace vertexpipe::kernel_test
