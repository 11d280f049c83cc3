// SPDX-License-Identifier: MIT
// Internal: which stages a scene runs (chosen once, by Plan::create), and the loop that runs
// them over a range of vertices in L1-sized blocks (every run()).
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/stage_table.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::detail {

// The stages a valid scene needs, and their compile-time switches.
struct StageKey {
  uint32_t influences = 0;
  kernels::NormalSource normal_source = kernels::NormalSource::kNone;  // kNone: no N_c
  bool normalize = false;
  bool position_needed = false;  // P_c: an output, or the clip, texgen or bounds stage reads it
  bool clip = false;
  kernels::TexGenStage texgen = kernels::TexGenStage::kNone;
  bool shading = false;  // anything after the transform: normalize, clip or a texgen
  bool bounds = false;   // the box of P_c (SceneDesc::bounds)
  // The morph stage and the sets it morphs (SceneDesc::morph; none without targets).
  bool morph_positions = false;
  bool morph_normals = false;
  bool morph_tangents = false;
  // The transform writes T_c and w: the scene outputs a tangent or a bitangent (P_c is then
  // computed too, position_needed).
  bool tangent = false;
  bool orthogonalize_tangent = false;
  bool normalize_tangent = false;
  bool bitangent = false;
  bool tangent_stage = false;  // anything after the transform's T_c: the three above
  // The scene's precision, or kExact where no stage takes a root or a divide and the mode
  // would change nothing but the name (kDeterministic stays: it turns fusing off).
  kernels::PrecisionMode precision = kernels::PrecisionMode::kExact;
  bool fma = true;  // multiply-adds may be fused: every precision but kDeterministic
};
StageKey stageKey(const SceneDesc& scene);

// The chosen stages of one ISA, as function pointers; null where the scene skips the stage.
struct Pipeline {
  int width = 1;  // the ISA's lanes: blocks are multiples of it
  StageKey key;
  kernels::StageFn transform = nullptr;
  kernels::StageFn shading = nullptr;
  kernels::StageFn bounds = nullptr;
  kernels::StageFn morph = nullptr;  // before the transform (SceneDesc::morph.targets > 0)
  bool morph_sparse = false;
  bool morph_renormalize = false;
  kernels::StageFn tangent = nullptr;
  // The format stages of strided streams, by word or component count - 1 (always present).
  int span_words = 4;
  kernels::UnpackFn unpack[kernels::kMaxGroupWords] = {};
  kernels::PackFn pack[kernels::kMaxGroupWords] = {};
  uint8_t span_bytes[kernels::kMaxGroupWords] = {};
  uint32_t texcoord_count = 2;
  uint32_t flags = 0;  // kernels::CallFlags
};
// The pipeline of `key` from `table`; every stage the key needs is present in every table.
Pipeline makePipeline(const kernels::StageTable& table, const StageKey& key,
                      const SceneDesc& scene);

// Vertices per block when a shading stage follows the transform, or a morph stage precedes it:
// the intermediate arrays (P_c and N_c, 12 KiB; the morphed P, N and T, 18 KiB) stay in L1
// between the two.
inline constexpr size_t kBlockVertices = 512;

// Vertices per block when any stream is strided: the unpacked inputs and the outputs waiting
// to be packed (about 14 KiB more) stay in L1 too; strided outputs with cached stores take
// half of it (runStrided).
inline constexpr size_t kStridedBlockVertices = 128;

// A strided buffer longer than this (one of its streams: elements times stride) is taken to
// live in memory rather than the caches: as large as the L3 of a Zen 2 core complex and half of
// a Zen 5 one (cpuid does not give cache sizes on every machine, virtual ones included). Runs
// with such an input buffer take half blocks and prefetch the next block's input lines while
// the stages work on this one; runs with such an output buffer (cached stores) take half
// blocks (runStrided).
inline constexpr size_t kStreamedBytes = size_t{16} << 20;

// A stream's stride in bytes (0 means packed).
template <class T>
size_t strideOf(const Stream<T>& s) {
  return s.stride == 0 ? sizeof(T) : s.stride;
}
template <class T>
bool packed(const Stream<T>& s) {
  return s.stride == 0 || s.stride == sizeof(T);
}

// Whether bind() sends the outputs of `out` (the streams the scene writes, others empty)
// through the write-once path: out.memory asks for it and the streams tile one interleaved
// vertex. Then *vertex and *stride are the first vertex's first byte and the vertex size.
bool wholeLineLayout(const OutputStreams& out, char** vertex, size_t* stride);

// Runs every stage of `pipeline` over vertices [first, first + count) of a binding bind()
// accepted. Reads only within each input stream's readable bytes (vertexpipe.h) and writes
// exactly the output elements of the range, and, with the bounds stage, the range's box to
// *bounds (non-null exactly then).
void runPipeline(const Pipeline& pipeline, const kernels::FrameData& frame, const Binding& binding,
                 size_t first, size_t count, Bounds* bounds);

}  // namespace vertexpipe::detail
