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
  bool position_needed = false;  // P_c: an output, the clip stage or the texgen reads it
  bool clip = false;
  kernels::TexGenStage texgen = kernels::TexGenStage::kNone;
  bool shading = false;  // anything after the transform: normalize, clip or a texgen
  // The scene's precision, or kExact where no stage takes a root or a divide and the mode
  // would change nothing but the name (kDeterministic stays: it turns fusing off).
  kernels::PrecisionStage precision = kernels::PrecisionStage::kExact;
  bool fma = true;  // multiply-adds may be fused: every precision but kDeterministic
};
StageKey stageKey(const SceneDesc& scene);

// The chosen stages of one ISA, as function pointers; null where the scene skips the stage.
struct Pipeline {
  int width = 1;  // the ISA's lanes: blocks are multiples of it
  StageKey key;
  kernels::StageFn transform = nullptr;
  kernels::StageFn shading = nullptr;
  uint32_t texcoord_count = 2;
  uint32_t flags = 0;  // kernels::CallFlags
};
// The pipeline of `key` from `table`; every stage the key needs is present in every table.
Pipeline makePipeline(const kernels::StageTable& table, const StageKey& key,
                      const SceneDesc& scene);

// The caller's streams of one run, each at the range's first vertex (null: not used), and the
// range's length.
struct RunStreams {
  const float* position[3] = {};
  const float* normal[3] = {};
  const float* texcoord[2] = {};
  const uint8_t* index_u8[kernels::kMaxInfluences] = {};
  const uint16_t* index_u16[kernels::kMaxInfluences] = {};
  const float* weight[kernels::kMaxInfluences] = {};
  float* out_position[3] = {};
  float* out_clip[4] = {};
  float* out_normal[3] = {};
  float* out_texcoord[4] = {};
  size_t count = 0;
};

// Vertices per block when a shading stage follows the transform: the intermediate arrays (P_c
// and N_c, 12 KiB) stay in L1 between the two.
inline constexpr size_t kBlockVertices = 512;

// Runs every stage of `pipeline` over `streams.count` vertices. Reads exactly elements
// [0, count) of each non-null input and writes exactly those of each non-null output.
void runPipeline(const Pipeline& pipeline, const kernels::FrameData& frame,
                 const RunStreams& streams);

}  // namespace vertexpipe::detail
