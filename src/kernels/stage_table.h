// SPDX-License-Identifier: MIT
// The contract between the plan (src/plan.cpp, src/pipeline.cpp) and the per-ISA stages. Plain
// C++ only: this header is included by translation units built with different ISA flags, so it
// holds types, constexpr functions and extern declarations, and no inline code that could be
// emitted with AVX-512 instructions and then picked by the linker for everyone.
//
// A stage is one step of the vertex pipeline over a block of vertices: it reads the arrays the
// earlier stages (or the caller's input streams) hold and writes its own. Each stage is
// specialised at compile time on its own switches only, so a new stage, or a new variant of
// one, adds its few instantiations to the total instead of multiplying the table
// (docs/architecture.md).
#pragma once

#include <cstddef>
#include <cstdint>

namespace vertexpipe {
enum class Isa : uint8_t;
}

namespace vertexpipe::kernels {

inline constexpr int kMaxInfluences = 8;  // vertexpipe::kMaxInfluences
// The transform stage is specialised on 0..kFixedInfluences influences; the counts above share
// one variant (kRunTimeInfluences) that blends the first kFixedInfluences as the
// kFixedInfluences variant does and the rest in a loop over BlockArgs::influences.
inline constexpr int kFixedInfluences = 4;
inline constexpr int kRunTimeInfluences = kFixedInfluences + 1;
inline constexpr int kTransformVariants = kRunTimeInfluences + 1;  // 0..4 and the run-time one
constexpr int transformSlot(uint32_t influences) {
  return influences <= kFixedInfluences ? static_cast<int>(influences) : kRunTimeInfluences;
}

// Which rows transform the normal in the transform stage.
enum class NormalSource : uint8_t {
  kNone,          // no normal: the record is the 3x4 matrix alone
  kBoneMatrix,    // the blended 3x4 matrix's own 3x3 (rigid bones): the record is the 3x4 alone
  kNormalMatrix,  // a separate 3x3 per bone (the inverse transpose) stored after the 3x4
};
inline constexpr int kNormalSources = 3;

// Same order and values as vertexpipe::Precision.
enum class PrecisionMode : uint8_t { kFast, kRefined, kExact, kDeterministic };
inline constexpr int kPrecisions = 4;

// The shading stage's texgen modes.
enum class TexGenStage : uint8_t {
  kNone,
  kPassThrough,
  kCameraNormal,
  kCameraPosition,
  kReflectLocal,
  kReflectOrthogonal,
  kSphereLocal,
  kSphereOrthogonal,
};
inline constexpr int kTexGenStages = 8;

constexpr bool texGenNeedsNormal(TexGenStage t) {
  return t == TexGenStage::kCameraNormal || t == TexGenStage::kReflectLocal ||
         t == TexGenStage::kReflectOrthogonal || t == TexGenStage::kSphereLocal ||
         t == TexGenStage::kSphereOrthogonal;
}
constexpr bool texGenNeedsPosition(TexGenStage t) {
  return t == TexGenStage::kCameraPosition || t == TexGenStage::kReflectLocal ||
         t == TexGenStage::kSphereLocal;
}
// A square root or a divide, where the precision mode changes the math.
constexpr bool shadingTakesRoot(TexGenStage t, bool normalize) {
  return normalize || t == TexGenStage::kReflectLocal || t == TexGenStage::kSphereLocal ||
         t == TexGenStage::kSphereOrthogonal;
}
// The tangent stage takes a root only to normalize (its Gram-Schmidt divide is IEEE in every mode).
constexpr bool tangentTakesRoot(bool normalize) { return normalize; }

// Per-bone records in the prepared palette, in floats, rows row-major so that one influence's
// record is a few contiguous loads that the stages transpose in registers instead of gathering
// component by component:
//   [0..11]  rows 0..2 of the 3x4 matrix view * bone:  m00 m01 m02 m03  m10 ... m23
//   [12..23] kNormalMatrix only: rows 0..2 of the normal matrix, each padded with a 0
//   the rest of the stride: zeros, loaded by the wide lanes and never used in the math
// A record without a normal matrix is one 64-byte cache line; with one, two. Records are
// aligned to their stride in a 64-byte aligned palette, so no record load crosses a line.
inline constexpr int kMatrixFloats = 12;
inline constexpr int kNormalRowsOffset = 12;
inline constexpr int kRecordFloatsWithNormalMatrix = 24;
constexpr int recordFloats(NormalSource source) {
  return source == NormalSource::kNormalMatrix ? kRecordFloatsWithNormalMatrix : kMatrixFloats;
}
constexpr int recordStride(NormalSource source) {
  return source == NormalSource::kNormalMatrix ? 32 : 16;
}

// Morph targets (stage_morph.h). Component sets of three floats, in this order: position, normal,
// tangent (x, y, z: its w is not morphed).
inline constexpr int kMaxMorphTargets = 64;  // vertexpipe::kMaxMorphTargets
inline constexpr int kMorphSets = 3;
inline constexpr int kMorphNormalSet = 1, kMorphTangentSet = 2;
inline constexpr int kMorphComponents = 3 * kMorphSets;

// Prepared by Plan::setFrame() (or Plan::prepare()); read-only while the stages run.
struct FrameData {
  const float* palette = nullptr;  // bone_count records of recordStride() floats, 64-byte aligned
  uint32_t bone_count = 0;         // >= 1 when skinning; indices clamp to bone_count - 1
  // influences == 0: the record of view * world, with its normal-matrix rows
  alignas(64) float model_view[32];
  alignas(64) float projection[16];  // rows of the projection matrix, row-major
  alignas(64) float texture[16];     // rows of the texture matrix, row-major
  // The morph targets of non-zero weight, in ascending target order: target number and weight.
  uint32_t morph_count = 0;
  uint8_t morph_target[kMaxMorphTargets] = {};
  float morph_weight[kMaxMorphTargets] = {};
};

// One morph target of non-zero weight, as the morph stage reads it for a block.
struct MorphTargetArgs {
  // Component c's deltas (null where the target has none): dense, the delta of vertex 0 of the
  // stream (the stage adds MorphArgs::first_vertex); sparse, the delta of entry 0.
  const float* delta[kMorphComponents] = {};
  const uint32_t* index = nullptr;  // sparse: the vertex of each entry, strictly increasing
  size_t begin = 0, end = 0;        // sparse: the entries of this block's vertices
  float weight = 0.0f;
};

// What the morph stage of a block reads and writes. `morphed` are block arrays, and the
// transform reads them through BlockArgs::position, normal and tangent (x, y, z) in place of the
// caller's inputs.
struct MorphArgs {
  const float* base[kMorphComponents] = {};  // the block's inputs (null for a set not morphed)
  float* morphed[kMorphComponents] = {};     // their morphed copies, elements [0, count)
  const MorphTargetArgs* targets = nullptr;  // target_count of them, target order ascending
  uint32_t target_count = 0;
  size_t first_vertex = 0;   // the stream index of the block's element 0
  bool sparse = false;       // scatter each target's entries instead of a dense pass
  bool renormalize = false;  // normalize the morphed normal and tangent (the sets morphed)
};

// Run-time flags of a call (bit set): each is a branch taken the same way for a whole call.
enum CallFlags : uint32_t {
  kFlagIndexU16 = 1u << 0,         // bone indices are uint16 (else uint8)
  kFlagImplicitLast = 1u << 1,     // last weight = 1 - sum of the stored ones
  kFlagRightHanded = 1u << 2,      // f = (0,0,-1), sphere map uses (Rz + 1) and t = 1/2 + Ry/m
  kFlagDividePerVertex = 1u << 3,  // projected texcoords divided by component n-1 per vertex
  // N_c is an output, or the tangent stage reads it: the shading stage stores it normalized
  kFlagWriteNormal = 1u << 4,
  kFlagFlipMirrored = 1u << 5,  // tangent w = -w where the blended 3x3 has det < 0
  kFlagIndexWords = 1u << 6,    // some 8-bit bone indices come as words (BlockArgs::index_words)
};

// One block of `count` vertices, `count` a multiple of the ISA's width (the pipeline sends
// tails through a padded scratch, src/pipeline.cpp). Every pointer points at the block's first
// vertex; a stage reads and writes exactly elements [0, count) of the arrays it uses. An array
// is either a caller's stream or the pipeline's block scratch: stages cannot tell, and need not.
struct BlockArgs {
  // The caller's inputs.
  const float* position[3] = {};
  const float* normal[3] = {};
  const float* texcoord[2] = {};
  const uint8_t* index_u8[kMaxInfluences] = {};
  const uint16_t* index_u16[kMaxInfluences] = {};
  // Four 8-bit indices side by side in each vertex, unpacked from an interleaved vertex as one
  // 32-bit word a vertex: index j of vertex i is byte 4 i + j % 4 of index_words[j / 4], where
  // that is not null (then index_u8[j] is; kFlagIndexWords says whether any is set).
  const uint8_t* index_words[kMaxInfluences / 4] = {};
  const float* weight[kMaxInfluences] = {};
  const float* tangent[4] = {};  // x, y, z, w
  // Written by the transform stage: P_c (null when nothing needs it) and N_c (null without a
  // normal); the shading stage reads them and, normalizing an output N_c, rewrites it.
  float* camera_position[3] = {};
  float* camera_normal[3] = {};
  // Written by the transform stage when the scene has tangents (null otherwise): T_c, the tangent
  // by the blended 3x3, and its w after the sign rule; the tangent stage rewrites T_c in place.
  float* camera_tangent[4] = {};
  float* out_bitangent[3] = {};  // the tangent stage's bitangent output (null: not written)
  // The clip-space and texture-coordinate outputs (texcoord_count of them).
  float* out_clip[4] = {};
  float* out_texcoord[4] = {};
  // The bounds stage's running box of P_c: min x, y, z then max x, y, z (null without the
  // stage). It folds the block in; the pipeline starts it empty and writes it out.
  float* bounds = nullptr;
  // The morph stage's targets and arrays (null without the stage).
  const MorphArgs* morph = nullptr;
  size_t count = 0;
  uint32_t influences = 0;      // 0..kMaxInfluences: the run-time count of kRunTimeInfluences
  uint32_t texcoord_count = 2;  // 2..4
  uint32_t flags = 0;           // CallFlags
};

using StageFn = void (*)(const FrameData& frame, const BlockArgs& block);

// The format stages, for strided streams (an interleaved vertex). A group is consecutive 32-bit
// words of every vertex: word w of vertex i at base + i * stride + 4 w. Unpack copies `count`
// vertices of a group of 1..span_words words (floats, or four 8-bit bone indices as one word)
// into one packed array per word (the block scratch the other stages read); pack copies
// 1..span_words packed float arrays into a group. Unpack reads span_bytes[words - 1] bytes from
// each vertex's first word (one load per vertex) for its first `wide_count` vertices (the
// caller's streams must hold them) and only the group's own bytes after that. Pack writes
// span_bytes[components - 1] bytes from each vertex's first word (one store per vertex, in
// increasing vertex order) for its first `wide_count` vertices, the bytes past the group being
// ones the caller writes afterwards, and exactly the group's own bytes after that. `count` is
// any number of vertices; the table holds one function per word or component count (index
// count - 1).
using UnpackFn = void (*)(const char* base, size_t stride, size_t count, size_t wide_count,
                          float* const* words);
using PackFn = void (*)(const float* const* components, size_t count, size_t wide_count, char* base,
                        size_t stride);
inline constexpr int kMaxGroupWords = 8;  // of a group: the widest ISA's span

// The stages one ISA provides. A variant that does not exist (influences 0 with bone records)
// holds the one that does the same work; the transform is indexed by transformSlot(); a lane type
// without FMA points both FMA slots at its only variant, and a precision that changes nothing in a
// stage without a root at the exact one. `fma` is 1 where multiply-adds may be fused (every
// precision but kDeterministic).
struct StageTable {
  Isa isa;    // the ISA this table's code was compiled for: a link-time self-check
  int width;  // vertices per lane group: blocks are multiples of it
  StageFn transform[kTransformVariants][kNormalSources][2];
  StageFn shading[kTexGenStages][2][kPrecisions];  // [texgen][normalize][precision]
  StageFn tangent[2][2][kPrecisions];              // [orthogonalize][normalize][precision]
  int span_words;  // the most words an input group holds on this ISA (<= kMaxGroupWords)
  UnpackFn unpack[kMaxGroupWords];  // [words - 1], up to span_words
  PackFn pack[kMaxGroupWords];      // [components - 1], up to span_words
  uint8_t span_bytes[kMaxGroupWords];
  StageFn bounds;    // the box of P_c (SceneDesc::bounds): one variant
  StageFn morph[2];  // morph targets before the transform: [fma]
};

// One getter per ISA translation unit. Only the ones built are defined: CMake sets
// VERTEXPIPE_HAVE_SSE41 / _AVX2 / _AVX512 (to 1) on the core library for those it compiled,
// and the plan references no other getter (VERTEXPIPE_SCALAR_ONLY builds the scalar one only).
const StageTable& tableScalar();
const StageTable& tableSse41();
const StageTable& tableAvx2();
const StageTable& tableAvx512();

}  // namespace vertexpipe::kernels
