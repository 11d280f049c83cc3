// SPDX-License-Identifier: MIT
// The stage choice and the block loop. Built with baseline flags: it only moves pointers and
// copies tails; every stage it calls was compiled for the ISA the plan chose.
#include "pipeline.h"

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <cstring>
#include <utility>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define VERTEXPIPE_HAVE_STREAMING_STORES 1
#endif

namespace vertexpipe::detail {

using kernels::NormalSource;
using kernels::PrecisionMode;
using kernels::TexGenStage;

StageKey stageKey(const SceneDesc& scene) {
  StageKey key;
  key.influences = scene.influences;
  const bool reflects = scene.texgen == TexGen::kReflection || scene.texgen == TexGen::kSphereMap;
  const bool local = scene.viewer == Viewer::kLocal;
  key.tangent = (scene.outputs & (kOutputTangent | kOutputBitangent)) != 0;
  key.orthogonalize_tangent = key.tangent && scene.orthogonalize_tangent;
  key.normalize_tangent = key.tangent && scene.normalize_tangent;
  key.bitangent = (scene.outputs & kOutputBitangent) != 0;
  key.tangent_stage = key.orthogonalize_tangent || key.normalize_tangent || key.bitangent;
  const bool normals = (scene.outputs & kOutputNormal) != 0 || reflects ||
                       scene.texgen == TexGen::kCameraSpaceNormal || key.orthogonalize_tangent ||
                       key.bitangent;
  if (normals) {
    key.normal_source = scene.normal_matrix == NormalMatrixMode::kBoneMatrix
                            ? NormalSource::kBoneMatrix
                            : NormalSource::kNormalMatrix;
    key.normalize = scene.normalize;
  }
  key.clip = (scene.outputs & kOutputClip) != 0;
  key.bounds = scene.bounds == BoundsSpace::kCamera;
  key.position_needed = (scene.outputs & kOutputPosition) != 0 || key.clip ||
                        scene.texgen == TexGen::kCameraSpacePosition || (reflects && local) ||
                        key.bounds || key.tangent;
  switch (scene.texgen) {
    case TexGen::kNone:
      key.texgen = TexGenStage::kNone;
      break;
    case TexGen::kPassThrough:
      key.texgen = TexGenStage::kPassThrough;
      break;
    case TexGen::kCameraSpaceNormal:
      key.texgen = TexGenStage::kCameraNormal;
      break;
    case TexGen::kCameraSpacePosition:
      key.texgen = TexGenStage::kCameraPosition;
      break;
    case TexGen::kReflection:
      key.texgen = local ? TexGenStage::kReflectLocal : TexGenStage::kReflectOrthogonal;
      break;
    case TexGen::kSphereMap:
      key.texgen = local ? TexGenStage::kSphereLocal : TexGenStage::kSphereOrthogonal;
      break;
  }
  key.shading = key.normalize || key.clip || key.texgen != TexGenStage::kNone;
  const bool root = kernels::shadingTakesRoot(key.texgen, key.normalize) ||
                    kernels::tangentTakesRoot(key.normalize_tangent);
  const auto requested = static_cast<PrecisionMode>(scene.precision);
  key.precision =
      root || requested == PrecisionMode::kDeterministic ? requested : PrecisionMode::kExact;
  key.fma = key.precision != PrecisionMode::kDeterministic;
  if (scene.morph.targets > 0) {
    key.morph_positions = scene.morph.positions;
    key.morph_normals = scene.morph.normals;
    key.morph_tangents = scene.morph.tangents;
  }
  return key;
}

Pipeline makePipeline(const kernels::StageTable& table, const StageKey& key,
                      const SceneDesc& scene) {
  Pipeline p;
  p.width = table.width;
  p.key = key;
  const int fma = key.fma ? 1 : 0;
  const int precision = static_cast<int>(key.precision);
  // A scene that reads neither P_c nor N_c (a pass-through texture coordinate alone) needs no
  // transform.
  if (key.position_needed || key.normal_source != NormalSource::kNone) {
    p.transform = table.transform[kernels::transformSlot(key.influences)]
                                 [static_cast<int>(key.normal_source)][fma];
  }
  if (key.shading) {
    p.shading = table.shading[static_cast<int>(key.texgen)][key.normalize ? 1 : 0][precision];
  }
  if (key.bounds) p.bounds = table.bounds;
  if (key.morph_positions || key.morph_normals || key.morph_tangents) {
    p.morph = table.morph[fma];
    p.morph_sparse = scene.morph.form == MorphForm::kSparse;
    p.morph_renormalize = scene.morph.renormalize;
  }
  if (key.tangent_stage) {
    p.tangent =
        table.tangent[key.orthogonalize_tangent ? 1 : 0][key.normalize_tangent ? 1 : 0][precision];
  }
  p.texcoord_count = scene.texcoord_count;
  if (scene.influences > 0) {
    if (scene.index_type == IndexType::kU16) p.flags |= kernels::kFlagIndexU16;
    if (scene.weight_mode == WeightMode::kImplicitLast) p.flags |= kernels::kFlagImplicitLast;
  }
  if (scene.handedness == Handedness::kRight) p.flags |= kernels::kFlagRightHanded;
  if (scene.projected && scene.divide_per_vertex) p.flags |= kernels::kFlagDividePerVertex;
  if ((scene.outputs & kOutputNormal) != 0 || key.orthogonalize_tangent || key.bitangent) {
    p.flags |= kernels::kFlagWriteNormal;
  }
  if (key.tangent && scene.tangent_sign == TangentSign::kFlipWhenMirrored) {
    p.flags |= kernels::kFlagFlipMirrored;
  }
  p.span_words = table.span_words;
  for (int w = 0; w < kernels::kMaxGroupWords; ++w) {
    p.unpack[w] = table.unpack[w];
    p.pack[w] = table.pack[w];
    p.span_bytes[w] = table.span_bytes[w];
  }
  return p;
}

namespace {

// Intermediate arrays of one block, for the results no output stream holds.
struct BlockScratch {
  alignas(64) float camera_position[3][kBlockVertices];
  alignas(64) float camera_normal[3][kBlockVertices];
  // T_c and w of a scene without a tangent output (the bitangent's) or with a strided one: those
  // run in strided-sized blocks, which keeps this 8 KiB smaller on the stack.
  alignas(64) float camera_tangent[4][kStridedBlockVertices];
};

// ---------------------------------------------------------------------------------------------
// Morph targets: the pose's targets of non-zero weight, resolved against the binding once per
// run; per block, the morphed arrays stand in for the inputs the transform reads.

static_assert(kernels::kMaxMorphTargets == static_cast<int>(kMaxMorphTargets), "one bound");

struct MorphRun {
  alignas(64) float morphed[kernels::kMorphComponents][kBlockVertices];
  kernels::MorphTargetArgs targets[kernels::kMaxMorphTargets];
  size_t entries[kernels::kMaxMorphTargets];  // sparse: each target's index count
  kernels::MorphArgs args;
  bool positions = false, normals = false, tangents = false;
};

// Whether the run morphs: a morph stage and a target of non-zero weight, or the renormalization
// (which applies whatever the weights, so that N' does not change as a weight reaches 0).
bool morphs(const Pipeline& p, const kernels::FrameData& frame) {
  return p.morph != nullptr && (frame.morph_count > 0 || p.morph_renormalize);
}

// The targets of a run starting at vertex `first`: each sparse target's entries begin at the
// first index >= first.
void beginMorph(const Pipeline& p, const kernels::FrameData& frame, const InputStreams& in,
                size_t first, MorphRun* run) {
  run->positions = p.key.morph_positions;
  run->normals = p.key.morph_normals;
  run->tangents = p.key.morph_tangents;
  for (uint32_t j = 0; j < frame.morph_count; ++j) {
    const MorphTarget& target = in.morph_targets[frame.morph_target[j]];
    kernels::MorphTargetArgs& t = run->targets[j];
    t = kernels::MorphTargetArgs{};
    for (int c = 0; c < 3; ++c) {
      if (run->positions) t.delta[c] = target.position[c].data;
      if (run->normals) t.delta[3 + c] = target.normal[c].data;
      if (run->tangents) t.delta[6 + c] = target.tangent[c].data;
    }
    t.weight = frame.morph_weight[j];
    if (p.morph_sparse) {
      const uint32_t* index = target.index.data;
      run->entries[j] = target.index.size;
      t.index = index;
      t.begin = t.end =
          static_cast<size_t>(std::lower_bound(index, index + target.index.size, first) - index);
    }
  }
  run->args.targets = run->targets;
  run->args.target_count = frame.morph_count;
  run->args.sparse = p.morph_sparse;
  run->args.renormalize = p.morph_renormalize;
}

// The block [first, first + count), the one after the previous block: the morphed arrays stand
// in for the inputs, and each sparse target's entries advance to those of the block (at most
// `count` of them: the indices are strictly increasing).
void morphBlock(MorphRun* run, size_t first, size_t count, kernels::BlockArgs* args) {
  kernels::MorphArgs& m = run->args;
  auto redirect = [&](const float** inputs, int set) {
    for (int c = 0; c < 3; ++c) {
      m.base[3 * set + c] = inputs[c];
      m.morphed[3 * set + c] = run->morphed[3 * set + c];
      inputs[c] = run->morphed[3 * set + c];
    }
  };
  if (run->positions) redirect(args->position, 0);
  if (run->normals) redirect(args->normal, 1);
  if (run->tangents) redirect(args->tangent, 2);  // x, y, z; w is read from the caller's stream
  m.first_vertex = first;
  if (m.sparse) {
    for (uint32_t j = 0; j < m.target_count; ++j) {
      kernels::MorphTargetArgs& t = run->targets[j];
      t.begin = t.end;
      const uint32_t* limit = t.index + std::min(run->entries[j], t.begin + count);
      t.end =
          static_cast<size_t>(std::lower_bound(t.index + t.begin, limit, first + count) - t.index);
    }
  }
  args->morph = &m;
}

// The padded tail [first, first + valid): every target goes through the sparse path, a dense
// one with entries for the valid lanes only, so that nothing past the range is read.
void morphTail(MorphRun* run, size_t first, size_t valid, uint32_t* lanes,
               kernels::BlockArgs* args) {
  kernels::MorphArgs& m = run->args;
  if (!m.sparse) {
    for (size_t i = 0; i < valid; ++i) lanes[i] = static_cast<uint32_t>(first + i);
    for (uint32_t j = 0; j < m.target_count; ++j) {
      kernels::MorphTargetArgs& t = run->targets[j];
      for (const float*& d : t.delta) {
        if (d != nullptr) d += first;
      }
      t.index = lanes;
      t.begin = t.end = 0;
      run->entries[j] = valid;
    }
    m.sparse = true;
  }
  morphBlock(run, first, valid, args);
}

// ---------------------------------------------------------------------------------------------
// Strided streams: grouped once per run, unpacked into and packed from packed block arrays.

constexpr size_t kSB = kStridedBlockVertices;

// Packed copies of a block's strided streams, and the outputs waiting to be packed.
struct StridedScratch {
  alignas(64) float position[3][kSB], normal[3][kSB], texcoord[2][kSB], tangent[4][kSB];
  alignas(64) float weight[kernels::kMaxInfluences][kSB];
  alignas(64) float out_clip[4][kSB], out_texcoord[4][kSB], out_bitangent[3][kSB];
  alignas(64) uint16_t index_u16[kernels::kMaxInfluences][kSB];
  alignas(64) uint8_t index_u8[kernels::kMaxInfluences][kSB];
  // Four 8-bit indices as one word per vertex, unpacked with the floats around them and read
  // as words by the transform.
  alignas(64) float index_words[kernels::kMaxInfluences / 4][kSB];
  alignas(64) float gap[kSB];  // the words of an input group that no stream reads
};

// The words of an input group (up to the ISA's span: inputs of any attribute and the gaps
// between them) or the 1..4 floats of an output group that sit side by side in every vertex.
// Where the one store per vertex of an output group (span_bytes) may write past the group.
enum class WideStore : uint8_t {
  kNever,
  kAlways,         // it covers exactly the group
  kWithinTheRange  // the group tiles its vertex: it runs into the next vertices, which are
                   // written after it, but not past the last vertex of the run
};

struct FloatGroup {
  char* base = nullptr;  // word 0 of vertex 0
  size_t stride = 0;
  int components = 0;        // words of an input group, floats of an output group
  size_t wide_vertices = 0;  // vertices whose one load stays within the streams (inputs)
  WideStore wide_store = WideStore::kNever;  // outputs
  // Inputs: the first group of its vertex buffer (the groups of one buffer lie within one
  // stride of the first, so the first's vertices span the buffer's lines).
  bool leads_buffer = false;
  float* packed[kernels::kMaxGroupWords] = {};  // their block arrays
};

// Strided bone indices: four 8-bit indices side by side from influence 0 or 4 (glTF's
// JOINTS_0; JOINTS_0 and JOINTS_1 when adjacent are two words) are unpacked as words, with the
// floats next to them, and the transform reads them as words (BlockArgs::index_words); others
// are copied one by one.
struct IndexGroup {
  const char* base = nullptr;
  size_t stride = 0;
  size_t size = 0;        // the shortest of its streams
  int count = 0;          // indices side by side
  int first = 0;          // the influence of the first
  bool as_words = false;  // unpacked as words
  void* packed[kernels::kMaxInfluences] = {};
};

// At most one group per float stream: the input and output float streams of Input/OutputStreams.
constexpr int kMaxGroups = 3 + 3 + 2 + kernels::kMaxInfluences + 4 + 3 + 4 + 3 + 4 + 4 + 3;

struct StridedLayout {
  FloatGroup inputs[kMaxGroups];
  int input_groups = 0;
  IndexGroup indices[kernels::kMaxInfluences];
  int index_groups = 0;
  bool wide_indices = false;                                     // uint16
  const uint8_t* index_words[kernels::kMaxInfluences / 4] = {};  // BlockArgs::index_words
  FloatGroup outputs[kMaxGroups];
  int output_groups = 0;
  bool streamed_inputs = false;   // a strided input buffer longer than kStreamedBytes
  bool streamed_outputs = false;  // a strided output buffer longer than kStreamedBytes
  // The packed stand-ins the stages read and write instead of the strided streams.
  InputStreams in;
  OutputStreams out;
};

// One strided float stream and the block array that stands in for it.
struct StridedFloat {
  char* at;
  size_t stride;
  size_t size;
  float* array;
};

// Collects the strided streams among `streams` (n components; the empty ones are not used) and
// points the stand-in streams at the block arrays.
template <class T, size_t kLength>
void collectStrided(const Stream<T>* streams, int n, float (*arrays)[kLength], Stream<T>* stand_in,
                    StridedFloat* list, int* count) {
  for (int c = 0; c < n; ++c) {
    const Stream<T>& s = streams[c];
    if (s.data == nullptr || packed(s)) continue;
    char* at = const_cast<char*>(reinterpret_cast<const char*>(s.data));
    list[(*count)++] = {at, s.stride, s.size, arrays[c]};
    stand_in[c] = {arrays[c], kSB};
  }
}

void sortByStrideAndAddress(StridedFloat* list, int count) {
  std::sort(list, list + count, [](const StridedFloat& a, const StridedFloat& b) {
    return a.stride != b.stride ? a.stride < b.stride : a.at < b.at;
  });
}

// Whether one of the streams spans more than kStreamedBytes, which makes its buffer one that
// lives in memory (a stream's elements lie within its buffer).
bool anyStreamed(const StridedFloat* list, int count) {
  for (int k = 0; k < count; ++k) {
    if (list[k].size > kStreamedBytes / list[k].stride) return true;
  }
  return false;
}

// Forms input groups: the words of every vertex that one load of the ISA's span reaches from
// the group's first word, whatever attribute each belongs to; a word between them that no
// stream reads goes to `gap`. An interleaved vertex of position, normal, four weights and four
// 8-bit indices (44 bytes) is two groups (8 + 3 words) on AVX2 and AVX-512, three (4 + 4 + 3) on
// SSE4.1. Marks the first group of each vertex buffer.
void formInputGroups(const Pipeline& p, StridedFloat* list, int count, float* gap,
                     FloatGroup* groups, int* group_count) {
  sortByStrideAndAddress(list, count);
  FloatGroup* open = nullptr;
  size_t open_size = 0;
  for (int k = 0; k < count; ++k) {
    const StridedFloat& f = list[k];
    // Word index of f in the open group (members that overlap one another, which inputs may,
    // or are not a whole number of words apart start a group of their own).
    const size_t offset = open != nullptr ? static_cast<size_t>(f.at - open->base) : 0;
    const bool joins = open != nullptr && open->stride == f.stride && offset % 4 == 0 &&
                       offset / 4 >= static_cast<size_t>(open->components) &&
                       offset / 4 < static_cast<size_t>(p.span_words);
    if (!joins) {
      open = &groups[(*group_count)++];
      *open = FloatGroup{};
      open->base = f.at;
      open->stride = f.stride;
      open_size = f.size;
    }
    const int word = joins ? static_cast<int>(offset / 4) : 0;
    while (open->components < word) open->packed[open->components++] = gap;
    open->packed[open->components++] = f.array;
    open_size = std::min(open_size, f.size);
    // The group's readable bytes end with its last word of the shortest stream's last vertex
    // (bind() checked that each holds vertex_count elements).
    const size_t end = (open_size - 1) * open->stride + 4 * static_cast<size_t>(open->components);
    const size_t load = p.span_bytes[open->components - 1];
    open->wide_vertices = end < load ? 0 : (end - load) / open->stride + 1;
  }
  // Sorted by stride and address: the groups of one vertex buffer are consecutive.
  const FloatGroup* lead = nullptr;
  for (int g = 0; g < *group_count; ++g) {
    FloatGroup& group = groups[g];
    group.leads_buffer =
        lead == nullptr || group.stride != lead->stride ||
        reinterpret_cast<uintptr_t>(group.base) - reinterpret_cast<uintptr_t>(lead->base) >=
            lead->stride;
    if (group.leads_buffer) lead = &group;
  }
}

// Forms output groups of up to span_words floats that sit side by side in every vertex, and
// says where each group's one store per vertex may write more than the group's own bytes:
// never onto a word between outputs, which may belong to the caller, nor onto bytes already
// written. Past a group come a gap, another group of its vertex (a full span before it, whose
// store was exactly its bytes), or the next vertex's first group, packed before it: only a
// group that is its whole vertex has the bytes past it still to write.
void formOutputGroups(const Pipeline& p, StridedFloat* list, int count, FloatGroup* groups,
                      int* group_count) {
  sortByStrideAndAddress(list, count);
  const int first_group = *group_count;
  FloatGroup* open = nullptr;
  for (int k = 0; k < count; ++k) {
    const StridedFloat& f = list[k];
    const bool joins = open != nullptr && open->stride == f.stride &&
                       open->components < p.span_words && open->base + 4 * open->components == f.at;
    if (!joins) {
      open = &groups[(*group_count)++];
      *open = FloatGroup{};
      open->base = f.at;
      open->stride = f.stride;
    }
    open->packed[open->components++] = f.array;
  }
  for (int g = first_group; g < *group_count; ++g) {
    FloatGroup& group = groups[g];
    const size_t own = 4 * static_cast<size_t>(group.components);
    if (p.span_bytes[group.components - 1] == own) {
      group.wide_store = WideStore::kAlways;
    } else if (own == group.stride) {
      // The vertex is this group's alone (bind() rejects outputs that overlap).
      group.wide_store = WideStore::kWithinTheRange;
    }
  }
}

template <class T, size_t kLength>
void groupIndices(const Stream<const T>* streams, T (*arrays)[kLength], Stream<const T>* stand_in,
                  StridedLayout* layout) {
  IndexGroup* open = nullptr;
  for (int j = 0; j < kernels::kMaxInfluences; ++j) {
    const Stream<const T>& s = streams[j];
    if (s.data == nullptr || packed(s)) {
      open = nullptr;
      continue;
    }
    const char* at = reinterpret_cast<const char*>(s.data);
    if (open == nullptr || open->stride != s.stride || open->base + sizeof(T) * open->count != at) {
      open = &layout->indices[layout->index_groups++];
      *open = IndexGroup{at, s.stride, s.size, 0, j, false, {}};
    }
    open->size = std::min(open->size, s.size);
    open->packed[open->count++] = arrays[j];
    stand_in[j] = {arrays[j], kSB};
    layout->wide_indices = sizeof(T) == sizeof(uint16_t);
  }
}

bool anyStrided(const Binding& b) {
  bool strided = false;
  auto check = [&](const auto& streams) {
    for (const auto& s : streams) strided |= s.data != nullptr && !packed(s);
  };
  check(b.in.position), check(b.in.normal), check(b.in.texcoord), check(b.in.bone_index_u8);
  check(b.in.bone_index_u16), check(b.in.weight), check(b.in.tangent);
  check(b.out.position), check(b.out.clip), check(b.out.normal), check(b.out.texcoord);
  check(b.out.tangent), check(b.out.bitangent);
  return strided;
}

// The layout of a binding with at least one strided stream. P_c, N_c and T_c go to the block
// scratch when their outputs are strided (the stages write them there anyway).
void stridedLayout(const Pipeline& p, const Binding& b, StridedScratch& s, BlockScratch& blocks,
                   StridedLayout* layout) {
  layout->in = b.in;
  layout->out = b.out;
  StridedFloat list[kMaxGroups];
  int count = 0;
  collectStrided(b.in.position, 3, s.position, layout->in.position, list, &count);
  collectStrided(b.in.normal, 3, s.normal, layout->in.normal, list, &count);
  collectStrided(b.in.texcoord, 2, s.texcoord, layout->in.texcoord, list, &count);
  collectStrided(b.in.weight, kernels::kMaxInfluences, s.weight, layout->in.weight, list, &count);
  collectStrided(b.in.tangent, 4, s.tangent, layout->in.tangent, list, &count);
  groupIndices(b.in.bone_index_u8, s.index_u8, layout->in.bone_index_u8, layout);
  groupIndices(b.in.bone_index_u16, s.index_u16, layout->in.bone_index_u16, layout);
  // Four 8-bit indices make a word: unpacked with the input groups, and read as words by the
  // transform instead of the index arrays. A group's word w holds influences first + 4 w..,
  // which BlockArgs::index_words addresses by influence / 4: so a group that starts elsewhere
  // than influence 0 or 4 is copied one by one.
  int words = 0;
  for (int g = 0; g < layout->index_groups && !layout->wide_indices; ++g) {
    IndexGroup& group = layout->indices[g];
    if (group.count % 4 != 0 || group.first % 4 != 0) continue;
    group.as_words = true;
    for (int w = 0; w < group.count / 4; ++w) {
      char* at = const_cast<char*>(group.base) + 4 * w;
      list[count++] = {at, group.stride, group.size, s.index_words[words]};
      layout->index_words[group.first / 4 + w] =
          reinterpret_cast<const uint8_t*>(s.index_words[words++]);
    }
    for (int j = group.first; j < group.first + group.count; ++j) layout->in.bone_index_u8[j] = {};
  }
  formInputGroups(p, list, count, s.gap, layout->inputs, &layout->input_groups);
  layout->streamed_inputs = anyStreamed(list, count);
  count = 0;
  collectStrided(b.out.position, 3, blocks.camera_position, layout->out.position, list, &count);
  collectStrided(b.out.clip, 4, s.out_clip, layout->out.clip, list, &count);
  collectStrided(b.out.normal, 3, blocks.camera_normal, layout->out.normal, list, &count);
  collectStrided(b.out.texcoord, 4, s.out_texcoord, layout->out.texcoord, list, &count);
  collectStrided(b.out.tangent, 4, blocks.camera_tangent, layout->out.tangent, list, &count);
  collectStrided(b.out.bitangent, 3, s.out_bitangent, layout->out.bitangent, list, &count);
  formOutputGroups(p, list, count, layout->outputs, &layout->output_groups);
  layout->streamed_outputs = anyStreamed(list, count);
}

// ---------------------------------------------------------------------------------------------
// Write-once outputs: blocks are packed into a staging buffer laid out like the destination
// (same offset within a cache line), and every whole line is copied out with non-temporal
// stores, in address order; the partial line at the end of a block waits for the next block.

constexpr size_t kLine = 64;

struct WholeLineWriter {
  // A vertex of whole-line outputs tiles its stride: at most every output float, 84 bytes.
  alignas(64) char staging[kLine + kSB * 4 * (3 + 4 + 3 + 4 + 4 + 3)];
  char* dest = nullptr;  // destination of staging[offset]
  size_t offset = 0;     // where the bytes not yet written start (< kLine)
  size_t filled = 0;     // bytes staged past `offset`

  void begin(char* destination) {
    dest = destination;
    offset = reinterpret_cast<uintptr_t>(destination) % kLine;
    filled = 0;
  }
  char* stage() { return staging + offset + filled; }

  // Writes out every whole line staged so far; keeps the last partial one. Only the range's
  // first line can start before the range (dest unaligned): ordinary stores for its part.
  void drain() {
    char* from = staging + offset;
    size_t bytes = filled;
    if (offset != 0) {
      const size_t head = std::min(bytes, kLine - offset);
      std::memcpy(dest, from, head);
      from += head, dest += head, bytes -= head;
    }
    const size_t lines = bytes / kLine;
#if defined(VERTEXPIPE_HAVE_STREAMING_STORES)
    // Local pointers: the streaming stores could alias the members, which would then be
    // reloaded for every store.
    const __m128i* source = reinterpret_cast<const __m128i*>(from);
    __m128i* target = reinterpret_cast<__m128i*>(dest);
    for (size_t line = 0; line < lines; ++line, source += 4, target += 4) {
      const __m128i a = _mm_load_si128(source), b = _mm_load_si128(source + 1);
      const __m128i c = _mm_load_si128(source + 2), d = _mm_load_si128(source + 3);
      _mm_stream_si128(target, a);
      _mm_stream_si128(target + 1, b);
      _mm_stream_si128(target + 2, c);
      _mm_stream_si128(target + 3, d);
    }
#else
    std::memcpy(dest, from, lines * kLine);
#endif
    from += lines * kLine, dest += lines * kLine, bytes -= lines * kLine;
    std::memmove(staging + (reinterpret_cast<uintptr_t>(dest) % kLine), from, bytes);
    offset = reinterpret_cast<uintptr_t>(dest) % kLine;
    filled = bytes;
  }
  // The last partial line, with ordinary stores, and the fence that orders the streaming
  // stores before whatever the caller does next (a GPU submit, another thread's read).
  void finish() {
    std::memcpy(dest, staging + offset, filled);
#if defined(VERTEXPIPE_HAVE_STREAMING_STORES)
    _mm_sfence();
#endif
  }
};

// ---------------------------------------------------------------------------------------------

template <class T, size_t N>
void offsetInto(const Stream<T> (&from)[N], size_t first, T* (&to)[N]) {
  for (size_t c = 0; c < N; ++c) to[c] = from[c].data == nullptr ? nullptr : from[c].data + first;
}

// The block [first, first + count) of packed streams: inputs and outputs offset into them, P_c
// and N_c written straight into the output streams when the scene outputs them (the shading
// stage reads them back from there, still in L1), else into the scratch.
kernels::BlockArgs blockArgs(const Pipeline& p, const InputStreams& in, const OutputStreams& out,
                             BlockScratch& scratch, size_t first, size_t count, float* box) {
  kernels::BlockArgs b;
  b.bounds = box;
  offsetInto(in.position, first, b.position);
  offsetInto(in.normal, first, b.normal);
  offsetInto(in.texcoord, first, b.texcoord);
  offsetInto(in.bone_index_u8, first, b.index_u8);
  offsetInto(in.bone_index_u16, first, b.index_u16);
  offsetInto(in.weight, first, b.weight);
  offsetInto(in.tangent, first, b.tangent);
  offsetInto(out.clip, first, b.out_clip);
  offsetInto(out.texcoord, first, b.out_texcoord);
  offsetInto(out.bitangent, first, b.out_bitangent);
  float* out_position[3];
  float* out_normal[3];
  float* out_tangent[4];
  offsetInto(out.position, first, out_position);
  offsetInto(out.normal, first, out_normal);
  offsetInto(out.tangent, first, out_tangent);
  for (int c = 0; c < 4 && p.key.tangent; ++c) {
    b.camera_tangent[c] = out_tangent[c] != nullptr ? out_tangent[c] : scratch.camera_tangent[c];
  }
  for (int c = 0; c < 3; ++c) {
    if (p.key.position_needed) {
      b.camera_position[c] =
          out_position[c] != nullptr ? out_position[c] : scratch.camera_position[c];
    }
    if (p.key.normal_source != NormalSource::kNone) {
      b.camera_normal[c] = out_normal[c] != nullptr ? out_normal[c] : scratch.camera_normal[c];
    }
  }
  b.count = count;
  b.influences = p.key.influences;
  b.texcoord_count = p.texcoord_count;
  b.flags = p.flags;
  return b;
}

// The stages over one block. In a padded tail only the first `valid` lanes are vertices: their
// P_c is copied over the padding lanes' before the bounds stage, so the box sees each valid
// vertex once or more and no padding (a duplicate changes no minimum or maximum).
void runStages(const Pipeline& p, const kernels::FrameData& frame, const kernels::BlockArgs& b,
               size_t valid) {
  if (b.morph != nullptr) p.morph(frame, b);
  if (p.transform != nullptr) p.transform(frame, b);
  if (p.shading != nullptr) p.shading(frame, b);
  if (p.tangent != nullptr) p.tangent(frame, b);
  if (p.bounds != nullptr) {
    for (int c = 0; c < 3; ++c) {
      float* position = b.camera_position[c];
      std::fill(position + valid, position + b.count, position[0]);
    }
    p.bounds(frame, b);
  }
}
void runStages(const Pipeline& p, const kernels::FrameData& frame, const kernels::BlockArgs& b) {
  runStages(p, frame, b, b.count);
}

inline constexpr size_t kMaxWidth = 16;

template <class T>
const char* elementAt(const Stream<T>& s, size_t i) {
  return reinterpret_cast<const char*>(s.data) + i * strideOf(s);
}

// The last count % width vertices: their inputs are copied into a zeroed lane group, the
// stages run on it as on any block, and only the valid results are copied out. Padding lanes
// read index 0 and weight 0 (finite values) and their results are dropped.
void runTail(const Pipeline& p, const kernels::FrameData& frame, const InputStreams& in,
             const OutputStreams& out, size_t first, size_t valid, BlockScratch& scratch,
             float* box, MorphRun* morph) {
  struct TailScratch {
    float position[3][kMaxWidth], normal[3][kMaxWidth], texcoord[2][kMaxWidth];
    float tangent[4][kMaxWidth];
    float weight[kernels::kMaxInfluences][kMaxWidth];
    uint8_t index_u8[kernels::kMaxInfluences][kMaxWidth];
    uint16_t index_u16[kernels::kMaxInfluences][kMaxWidth];
    float out_position[3][kMaxWidth], out_clip[4][kMaxWidth], out_normal[3][kMaxWidth];
    float out_texcoord[4][kMaxWidth], out_tangent[4][kMaxWidth], out_bitangent[3][kMaxWidth];
  } tail{};
  InputStreams padded_in;
  OutputStreams padded_out;
  auto copyIn = [&](const auto* from, auto* to, auto(*buffer)[kMaxWidth], int n) {
    for (int c = 0; c < n; ++c) {
      if (from[c].data == nullptr) continue;
      for (size_t i = 0; i < valid; ++i) {
        std::memcpy(&buffer[c][i], elementAt(from[c], first + i), sizeof(buffer[c][i]));
      }
      to[c] = {buffer[c], kMaxWidth};
    }
  };
  copyIn(in.position, padded_in.position, tail.position, 3);
  copyIn(in.normal, padded_in.normal, tail.normal, 3);
  copyIn(in.texcoord, padded_in.texcoord, tail.texcoord, 2);
  copyIn(in.tangent, padded_in.tangent, tail.tangent, 4);
  copyIn(in.weight, padded_in.weight, tail.weight, kernels::kMaxInfluences);
  copyIn(in.bone_index_u8, padded_in.bone_index_u8, tail.index_u8, kernels::kMaxInfluences);
  copyIn(in.bone_index_u16, padded_in.bone_index_u16, tail.index_u16, kernels::kMaxInfluences);
  auto redirect = [&](const Stream<float>* to, Stream<float>* padded, float(*buffer)[kMaxWidth],
                      int n) {
    for (int c = 0; c < n; ++c) {
      if (to[c].data != nullptr) padded[c] = {buffer[c], kMaxWidth};
    }
  };
  redirect(out.position, padded_out.position, tail.out_position, 3);
  redirect(out.clip, padded_out.clip, tail.out_clip, 4);
  redirect(out.normal, padded_out.normal, tail.out_normal, 3);
  redirect(out.texcoord, padded_out.texcoord, tail.out_texcoord, 4);
  redirect(out.tangent, padded_out.tangent, tail.out_tangent, 4);
  redirect(out.bitangent, padded_out.bitangent, tail.out_bitangent, 3);
  kernels::BlockArgs args =
      blockArgs(p, padded_in, padded_out, scratch, 0, static_cast<size_t>(p.width), box);
  uint32_t lanes[kMaxWidth];
  if (morph != nullptr) morphTail(morph, first, valid, lanes, &args);
  runStages(p, frame, args, valid);
  auto copyOut = [&](const Stream<float>* to, const float(*buffer)[kMaxWidth], int n) {
    for (int c = 0; c < n; ++c) {
      if (to[c].data == nullptr) continue;
      for (size_t i = 0; i < valid; ++i) {
        std::memcpy(const_cast<char*>(elementAt(to[c], first + i)), &buffer[c][i], sizeof(float));
      }
    }
  };
  copyOut(out.position, tail.out_position, 3);
  copyOut(out.clip, tail.out_clip, 4);
  copyOut(out.normal, tail.out_normal, 3);
  copyOut(out.texcoord, tail.out_texcoord, 4);
  copyOut(out.tangent, tail.out_tangent, 4);
  copyOut(out.bitangent, tail.out_bitangent, 3);
}

// Indices of kCount influences side by side: one load of the group per vertex, split in
// registers (unrolled, so the destination pointers stay in registers too).
template <class T, int kCount>
void copyIndices(const IndexGroup& group, size_t first, size_t count) {
  const char* from = group.base + first * group.stride;
  const size_t stride = group.stride;
  T* to[kCount];
#pragma GCC unroll 8
  for (int j = 0; j < kCount; ++j) to[j] = static_cast<T*>(group.packed[j]);
  for (size_t i = 0; i < count; ++i) {
    T vertex[kCount];
    std::memcpy(vertex, from + i * stride, sizeof vertex);
#pragma GCC unroll 8
    for (int j = 0; j < kCount; ++j) to[j][i] = vertex[j];
  }
}

template <class T, int... kCounts>
void copyIndexGroup(const IndexGroup& group, size_t first, size_t count,
                    std::integer_sequence<int, kCounts...>) {
  using Copy = void (*)(const IndexGroup&, size_t, size_t);
  static constexpr Copy kCopy[] = {&copyIndices<T, kCounts + 1>...};
  kCopy[group.count - 1](group, first, count);
}
template <class T>
void copyIndexGroup(const IndexGroup& group, size_t first, size_t count) {
  copyIndexGroup<T>(group, first, count,
                    std::make_integer_sequence<int, kernels::kMaxInfluences>{});
}

void unpackBlock(const Pipeline& p, const StridedLayout& layout, size_t first, size_t count) {
  for (int g = 0; g < layout.input_groups; ++g) {
    const FloatGroup& group = layout.inputs[g];
    const size_t wide = group.wide_vertices > first ? group.wide_vertices - first : 0;
    p.unpack[group.components - 1](group.base + first * group.stride, group.stride, count, wide,
                                   group.packed);
  }
  for (int g = 0; g < layout.index_groups; ++g) {
    const IndexGroup& group = layout.indices[g];
    if (group.as_words) continue;  // unpacked with the input groups
    if (layout.wide_indices) {
      copyIndexGroup<uint16_t>(layout.indices[g], first, count);
    } else {
      copyIndexGroup<uint8_t>(layout.indices[g], first, count);
    }
  }
}

// Asks for the lines of vertices [first, first + count) of every strided input buffer, to arrive
// while the stages work on the block before. A prefetch reads nothing architecturally and
// cannot fault; these ask for the lines of the buffers' own vertices (of which the first and
// last may extend past the buffer, as the buffer's own first and last lines do). Always
// inlined: GCC's mod/ref analysis counts a prefetch as no effect at all and drops every call of
// a function that only prefetches.
[[gnu::always_inline]] inline void prefetchBlock(const StridedLayout& layout, size_t first,
                                                 size_t count) {
  constexpr uintptr_t kLineMask = ~uintptr_t{kLine - 1};
  for (int g = 0; g < layout.input_groups; ++g) {
    const FloatGroup& group = layout.inputs[g];
    if (!group.leads_buffer) continue;
    const uintptr_t begin = reinterpret_cast<uintptr_t>(group.base) + first * group.stride;
    const uintptr_t from = begin & kLineMask;
    const size_t lines = (begin + count * group.stride - from + kLine - 1) / kLine;
    for (size_t k = 0; k < lines; ++k) {
      __builtin_prefetch(reinterpret_cast<const void*>(from + k * kLine), 0, 3);
    }
  }
}

// Packs the block's outputs to the destination, or into `lines`' staging where the outputs
// go out as whole lines (its staging vertex 0 stands for the block's first vertex). `end`: the
// run's last vertex + 1, past which no store may write.
void packBlock(const Pipeline& p, const StridedLayout& layout, size_t first, size_t count,
               size_t end, char* vertex_base, char* staging) {
  for (int g = 0; g < layout.output_groups; ++g) {
    const FloatGroup& group = layout.outputs[g];
    char* to = staging != nullptr ? staging + (group.base - vertex_base)
                                  : group.base + first * group.stride;
    size_t wide = 0;
    if (group.wide_store == WideStore::kAlways) {
      wide = count;
    } else if (group.wide_store == WideStore::kWithinTheRange) {
      // Vertex i's store ends at i * stride + span_bytes from the block's first vertex.
      const size_t bytes_left = (end - first) * group.stride;
      const size_t store = p.span_bytes[group.components - 1];
      wide = bytes_left < store ? 0 : (bytes_left - store) / group.stride + 1;
    }
    p.pack[group.components - 1](group.packed, count, wide, to, group.stride);
  }
}

// The block arguments that move with the block: those of the caller's packed streams (the
// block arrays that stand in for strided streams stay where they are). Found once per run, so
// that each block sets these pointers only, instead of copying the arguments and testing
// every stream again.
class MovingStreams {
 public:
  MovingStreams(const Binding& b, const kernels::BlockArgs& at_zero, kernels::BlockArgs* args) {
    add(&inputs_, args->position, at_zero.position, b.in.position);
    add(&inputs_, args->normal, at_zero.normal, b.in.normal);
    add(&inputs_, args->texcoord, at_zero.texcoord, b.in.texcoord);
    add(&index_u8_, args->index_u8, at_zero.index_u8, b.in.bone_index_u8);
    add(&index_u16_, args->index_u16, at_zero.index_u16, b.in.bone_index_u16);
    add(&inputs_, args->weight, at_zero.weight, b.in.weight);
    add(&inputs_, args->tangent, at_zero.tangent, b.in.tangent);
    add(&outputs_, args->out_clip, at_zero.out_clip, b.out.clip);
    add(&outputs_, args->out_texcoord, at_zero.out_texcoord, b.out.texcoord);
    add(&outputs_, args->out_bitangent, at_zero.out_bitangent, b.out.bitangent);
    // P_c, N_c and T_c are the caller's packed outputs, or the block scratch (blockArgs()).
    add(&outputs_, args->camera_position, at_zero.camera_position, b.out.position);
    add(&outputs_, args->camera_normal, at_zero.camera_normal, b.out.normal);
    add(&outputs_, args->camera_tangent, at_zero.camera_tangent, b.out.tangent);
  }
  // The arguments of the block at vertex `at`.
  void moveTo(size_t at) const {
    inputs_.moveTo(at), index_u8_.moveTo(at), index_u16_.moveTo(at), outputs_.moveTo(at);
  }

 private:
  template <class T>
  struct List {
    static constexpr int kCapacity = 32;  // the most pointers of one type in BlockArgs (add())
    T** slot[kCapacity];
    T* at_zero[kCapacity];
    int count = 0;
    void moveTo(size_t at) const {
      for (int k = 0; k < count; ++k) *slot[k] = at_zero[k] + at;
    }
  };
  // Each stream array of Input/OutputStreams with its BlockArgs slots, the same length.
  template <class T, class S, size_t kStreams>
  static void add(List<T>* list, T* (&slots)[kStreams], T* const (&at_zero)[kStreams],
                  const Stream<S> (&streams)[kStreams]) {
    assert(list->count + static_cast<int>(kStreams) <= List<T>::kCapacity);
    for (size_t c = 0; c < kStreams; ++c) {
      if (streams[c].data == nullptr || !packed(streams[c])) continue;
      list->slot[list->count] = &slots[c];
      list->at_zero[list->count++] = at_zero[c];
    }
  }
  List<const float> inputs_;
  List<const uint8_t> index_u8_;
  List<const uint16_t> index_u16_;
  List<float> outputs_;
};

// The block arguments of a strided run at its vertex 0: the packed stand-ins for its strided
// streams, and the bone indices it reads as words.
kernels::BlockArgs stridedBlockArgs(const Pipeline& p, const StridedLayout& layout,
                                    BlockScratch& scratch, float* box) {
  kernels::BlockArgs b = blockArgs(p, layout.in, layout.out, scratch, 0, kSB, box);
  for (int w = 0; w < kernels::kMaxInfluences / 4; ++w) {
    b.index_words[w] = layout.index_words[w];
    if (b.index_words[w] != nullptr) b.flags |= kernels::kFlagIndexWords;
  }
  return b;
}

void runStrided(const Pipeline& p, const kernels::FrameData& frame, const Binding& binding,
                size_t first, size_t count, BlockScratch& scratch, float* box, MorphRun* morph) {
  StridedScratch strided;
  StridedLayout layout;
  stridedLayout(p, binding, strided, scratch, &layout);
  char* vertex_base = nullptr;
  size_t vertex_stride = 0;
  WholeLineWriter* lines = nullptr;
  WholeLineWriter line_writer;
  if (binding.whole_lines && wholeLineLayout(binding.out, &vertex_base, &vertex_stride)) {
    lines = &line_writer;
    lines->begin(vertex_base + first * vertex_stride);
  }
  const size_t width = static_cast<size_t>(p.width);
  const size_t full = count - count % width;
  const kernels::BlockArgs at_zero = stridedBlockArgs(p, layout, scratch, box);
  kernels::BlockArgs args = at_zero;
  const MovingStreams moving(binding, at_zero, &args);
  // Buffers in memory take half blocks: the unpack's burst of loads and the pack's of stores,
  // shorter, wait less for memory. Each block's input lines are also asked for one block ahead,
  // so that the unpack finds them in L1 instead of waiting for a burst of misses. Buffers in the
  // caches, and outputs through the whole-line writer (its copy and partial line per block),
  // take full blocks (docs/benchmark.md, "Strided block size", "Strided inputs from memory",
  // "Full blocks in the caches").
  const bool half = layout.streamed_inputs || (lines == nullptr && layout.streamed_outputs);
  const size_t block = half ? kSB / 2 : kSB;
  static_assert(kSB / 2 % kMaxWidth == 0, "blocks hold whole lane groups");
  for (size_t done = 0; done < full; done += block) {
    const size_t n = std::min(block, full - done);
    const size_t at = first + done;
    unpackBlock(p, layout, at, n);
    if (layout.streamed_inputs && done + n < full) {
      prefetchBlock(layout, at + n, std::min(block, full - done - n));
    }

    // The morph stage redirects the inputs it morphs, from the arguments of vertex 0.
    if (morph != nullptr) args = at_zero;
    args.count = n;
    moving.moveTo(at);
    if (morph != nullptr) morphBlock(morph, at, n, &args);
    runStages(p, frame, args);
    if (lines != nullptr) {
      packBlock(p, layout, at, n, first + count, vertex_base, lines->stage());
      lines->filled += n * vertex_stride;
      lines->drain();
    } else {
      packBlock(p, layout, at, n, first + count, nullptr, nullptr);
    }
  }
  if (lines != nullptr) {
    lines->finish();
  }
  if (full < count) {
    runTail(p, frame, binding.in, binding.out, first + full, count - full, scratch, box, morph);
  }
}

}  // namespace

bool wholeLineLayout(const OutputStreams& out, char** vertex, size_t* stride) {
  if (out.memory != OutputStreams::Memory::kWriteOnce) return false;
  char* lowest = nullptr;
  size_t common_stride = 0, bytes = 0;
  bool same_stride = true;
  auto visit = [&](const Stream<float>* streams, int n) {
    for (int c = 0; c < n; ++c) {
      if (streams[c].data == nullptr) continue;
      char* at = reinterpret_cast<char*>(streams[c].data);
      if (lowest == nullptr || at < lowest) lowest = at;
      const size_t s = strideOf(streams[c]);
      if (common_stride == 0) common_stride = s;
      same_stride &= s == common_stride;
      bytes += sizeof(float);
    }
  };
  visit(out.position, 3), visit(out.clip, 4), visit(out.normal, 3), visit(out.texcoord, 4);
  visit(out.tangent, 4), visit(out.bitangent, 3);
  // bind() rejected overlapping outputs, so elements of `bytes` in total that all lie within
  // one stride of the lowest one tile it exactly when they add up to the stride.
  if (lowest == nullptr || !same_stride || bytes != common_stride) return false;
  bool within = true;
  auto inside = [&](const Stream<float>* streams, int n) {
    for (int c = 0; c < n; ++c) {
      if (streams[c].data == nullptr) continue;
      within &= reinterpret_cast<char*>(streams[c].data) + sizeof(float) <= lowest + common_stride;
    }
  };
  inside(out.position, 3), inside(out.clip, 4), inside(out.normal, 3), inside(out.texcoord, 4);
  inside(out.tangent, 4), inside(out.bitangent, 3);
  if (!within) return false;
  *vertex = lowest;
  *stride = common_stride;
  return true;
}

namespace {

// The block loop; `morph` is the run's morph targets, or null without a morph stage.
void runBlocksWith(const Pipeline& p, const kernels::FrameData& frame, const Binding& binding,
                   size_t first, size_t count, float* box, MorphRun* morph) {
  BlockScratch scratch;
  if (anyStrided(binding)) {
    runStrided(p, frame, binding, first, count, scratch, box, morph);
    return;
  }
  const size_t width = static_cast<size_t>(p.width);
  const size_t full = count - count % width;
  // A transform alone writes only output streams: it needs no blocks, and their setup would be
  // a fifth of the fastest paths' time. The bounds stage needs them: it reads P_c back from L1
  // (and from the block scratch when P_c is not an output); so does the morph stage, whose
  // results the transform reads back. T_c without a tangent output lives in the block scratch,
  // sized for strided blocks.
  const bool tangent_scratch = p.key.tangent && binding.out.tangent[0].data == nullptr;
  const bool blocks =
      p.shading != nullptr || p.bounds != nullptr || p.tangent != nullptr || morph != nullptr;
  const size_t block = tangent_scratch ? kSB : blocks ? kBlockVertices : full;
  for (size_t done = 0; done < full; done += block) {
    const size_t n = std::min(block, full - done);
    kernels::BlockArgs args = blockArgs(p, binding.in, binding.out, scratch, first + done, n, box);
    if (morph != nullptr) morphBlock(morph, first + done, n, &args);
    runStages(p, frame, args);
  }
  if (full < count) {
    runTail(p, frame, binding.in, binding.out, first + full, count - full, scratch, box, morph);
  }
}

// A frame of its own for the morph state (about 25 KiB), so that a run without morph targets
// does not have it on its stack.
[[gnu::noinline]] void runMorphed(const Pipeline& p, const kernels::FrameData& frame,
                                  const Binding& binding, size_t first, size_t count, float* box) {
  MorphRun morph;
  beginMorph(p, frame, binding.in, first, &morph);
  runBlocksWith(p, frame, binding, first, count, box, &morph);
}

void runBlocks(const Pipeline& p, const kernels::FrameData& frame, const Binding& binding,
               size_t first, size_t count, float* box) {
  if (morphs(p, frame)) {
    runMorphed(p, frame, binding, first, count, box);
  } else {
    runBlocksWith(p, frame, binding, first, count, box, nullptr);
  }
}

}  // namespace

void runPipeline(const Pipeline& p, const kernels::FrameData& frame, const Binding& binding,
                 size_t first, size_t count, Bounds* bounds) {
  static_assert(kBlockVertices % kMaxWidth == 0, "blocks hold whole lane groups of every ISA");
  static_assert(kStridedBlockVertices % kMaxWidth == 0, "strided blocks too");
  if (bounds == nullptr) {
    runBlocks(p, frame, binding, first, count, nullptr);
    return;
  }
  const Bounds empty;
  float box[6] = {empty.min[0], empty.min[1], empty.min[2],
                  empty.max[0], empty.max[1], empty.max[2]};
  runBlocks(p, frame, binding, first, count, box);
  // Which of +0 and -0 a comparison keeps depends on the order the lanes met them, which differs
  // between ISAs and ranges: a zero bound is made +0 so that every ISA and split gives the same
  // bits.
  for (float& v : box) v = v == 0.0f ? 0.0f : v;
  for (int c = 0; c < 3; ++c) {
    bounds->min[c] = box[c];
    bounds->max[c] = box[3 + c];
  }
}

}  // namespace vertexpipe::detail
