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

// Vertices per block when a shading stage follows the transform: the intermediate arrays (P_c
// and N_c, 12 KiB) stay in L1 between the two.
inline constexpr size_t kBlockVertices = 512;

// Runs every stage of `pipeline` over vertices [first, first + count) of streams that bind()
// accepted. Reads exactly those elements of each non-null input and writes exactly those of
// each non-null output.
void runPipeline(const Pipeline& pipeline, const kernels::FrameData& frame, const InputStreams& in,
                 const OutputStreams& out, size_t first, size_t count);

}  // namespace vertexpipe::detail
