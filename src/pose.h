// SPDX-License-Identifier: MIT
// Internal: a Pose's storage and the palette it holds (Plan::prepare()).
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/stage_table.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace detail {

struct StageKey;

// The palette layout a pose is prepared for: plans that agree on it can share poses.
struct PaletteLayout {
  uint32_t bone_count = 0;
  kernels::NormalSource source = kernels::NormalSource::kNone;
  NormalMatrixMode mode = NormalMatrixMode::kInverseTranspose;  // kInverseTranspose unless normals
  uint32_t morph_targets = 0;  // the weights a pose holds (SceneDesc::morph.targets)
  bool operator==(const PaletteLayout& o) const {
    return bone_count == o.bone_count && source == o.source && mode == o.mode &&
           morph_targets == o.morph_targets;
  }
  int recordStride() const { return kernels::recordStride(source); }
  size_t paletteFloats() const { return size_t{bone_count} * recordStride(); }
};

PaletteLayout paletteLayout(const SceneDesc& scene, const StageKey& key);

}  // namespace detail

struct Pose::Impl {
  kernels::FrameData frame;
  float* palette = nullptr;  // 64-byte aligned, owned
  size_t palette_floats = 0;
  detail::PaletteLayout layout;
  bool ready = false;

  ~Impl() { release(); }
  void release();
};

namespace detail {

// Gives `pose` storage for `layout`'s palette (allocating only if it has less). On failure the
// pose is unchanged.
Status reservePose(const PaletteLayout& layout, Pose::Impl** pose);

// Fills the storage reservePose() gave: the palette records V * B (with the normal rows the
// layout asks for), the model-view record V * W, the projection and texture rows, and the morph
// targets of non-zero weight. The frame's bone and weight counts must be the layout's, and its
// weights finite (Plan::prepare() checks them).
void fillPose(const FrameConstants& frame, const PaletteLayout& layout, Pose::Impl* pose);

}  // namespace detail
}  // namespace vertexpipe
