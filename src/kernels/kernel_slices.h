// SPDX-License-Identifier: MIT
// How one ISA's StageTable is put together. The stages are built in a few objects per ISA (the
// same kernel_<isa>.cpp compiled with the ISA's flags and -DVERTEXPIPE_KERNEL_PART=p: one part
// per transform variant (0..4 influences and the run-time count above), one for the shading stage),
// which keeps every compile short and lets -j2 overlap them; each part exports its slice of the
// table as a constant. The table object (kernel_<isa>.cpp without that define) is built with
// baseline flags and only copies the slices' function pointers, so looking up the table of an ISA
// the CPU lacks never executes one of its instructions.
#pragma once

#include "kernels/stage_table.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

inline constexpr int kShadingPart =
    kTransformVariants;  // parts 0..5: the transforms of transformSlot() k

struct TransformSlice {
  StageFn fn[kNormalSources][2];
};
struct ShadingSlice {
  int width;
  StageFn fn[kTexGenStages][2][kPrecisions];
  int span_words;  // the format stages ride in the shading part
  UnpackFn unpack[kMaxGroupWords];
  PackFn pack[kMaxGroupWords];
  uint8_t span_bytes[kMaxGroupWords];
  StageFn bounds;                      // so does the bounds stage
  StageFn morph[2];                    // and the morph stage, [fma]
  StageFn tangent[2][2][kPrecisions];  // and the tangent stage
};

template <int kInfluences>
const TransformSlice& transformSlice();
template <>
const TransformSlice& transformSlice<0>();
template <>
const TransformSlice& transformSlice<1>();
template <>
const TransformSlice& transformSlice<2>();
template <>
const TransformSlice& transformSlice<3>();
template <>
const TransformSlice& transformSlice<4>();
template <>
const TransformSlice& transformSlice<5>();
const ShadingSlice& shadingSlice();

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
