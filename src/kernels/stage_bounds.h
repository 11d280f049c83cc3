// SPDX-License-Identifier: MIT
// The bounds stage: folds a block's camera-space positions P_c (the arrays the transform stage
// wrote) into the running axis-aligned box BlockArgs::bounds, for culling. It reads P_c back
// while the block is still in L1 and writes nothing but the six floats of the box.
// Specialised on nothing: one variant per ISA.
#pragma once

#include <cstddef>

#include "kernels/stage_table.h"
#include "kernels/static_for.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

template <class L>
struct BoundsStage {
  using F = typename L::F;
  static constexpr size_t kWidth = static_cast<size_t>(L::kWidth);

  // The accumulator is always the second operand: min and max return their second operand when
  // either is NaN (minps, maxps and the scalar lane alike), so a NaN component of P_c leaves the
  // box as it was, on every ISA. The accumulators start from the box so far and so are never NaN.
  static void run(const FrameData&, const BlockArgs& block) {
    float* box = block.bounds;
    const float* position[3];
    F low[3], high[3];
    staticFor<3>([&](auto c) {
      position[c] = block.camera_position[c];
      low[c] = L::set1(box[c]);
      high[c] = L::set1(box[3 + c]);
    });
    for (size_t i = 0; i < block.count; i += kWidth) {
      staticFor<3>([&](auto c) {
        const F p = L::load(position[c] + i);
        low[c] = L::min(p, low[c]);
        high[c] = L::max(p, high[c]);
      });
    }
    // Across the lanes, in the same NaN-free comparisons.
    staticFor<3>([&](auto c) {
      float lanes_low[kWidth], lanes_high[kWidth];
      L::store(lanes_low, low[c]);
      L::store(lanes_high, high[c]);
      for (size_t l = 0; l < kWidth; ++l) {
        box[c] = lanes_low[l] < box[c] ? lanes_low[l] : box[c];
        box[3 + c] = lanes_high[l] > box[3 + c] ? lanes_high[l] : box[3 + c];
      }
    });
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
