// SPDX-License-Identifier: MIT
// The morph stage: glTF morph targets before skinning. For each component set the scene morphs
// (position, normal, tangent x, y, z), it writes P' = P + sum_k w_k dP_k (and N', T' likewise)
// of a block into block arrays (MorphArgs::morphed) that the transform stage then reads in place
// of the caller's inputs, and, if asked, normalizes N' and T'. Only the targets of non-zero weight
// reach the stage (Plan::prepare() compacts them), in ascending target order, which is the order of
// the sum.
//
// Dense targets: one pass over the block, lane group by lane group, each component's sum kept
// in a register across the targets (one load and one multiply-add per target and component,
// nothing stored until the last target). Sparse targets: the block's inputs are copied, then
// each target's entries in the block (their range found by the pipeline: the indices are
// strictly increasing, checked by bind()) are added in place, one float at a time. Both add
// the same products in the same order with the same fusing, so a vertex gets the same bits
// from a target stored either way. Specialised on the multiply-add policy only: the form,
// the sets and the renormalization are run-time switches of the block.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "kernels/stage_table.h"
#include "kernels/static_for.h"
#include "kernels/vector_math.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

template <class L, bool kFmaWanted>
struct MorphStage {
  using F = typename L::F;
  using M = VectorMath<L, kFmaWanted>;
  static constexpr bool kFma = M::kFma;
  static constexpr size_t kWidth = static_cast<size_t>(L::kWidth);
  // Renormalization is the exact normalization whatever the scene's precision (its cost is
  // small next to the targets'), deterministic where multiply-adds are not fused.
  using Normalize =
      PreciseMath<L, kFmaWanted ? PrecisionMode::kExact : PrecisionMode::kDeterministic>;

  // One multiply-add on one float, fused exactly where the lane type's madd() is.
  static inline float madd1(float a, float b, float c) {
    if constexpr (kFma) {
      return std::fma(a, b, c);
    } else {
      return a * b + c;
    }
  }

  static void dense(const MorphArgs& m, int set, size_t count) {
    const float* base[3];
    float* out[3];
    const float* delta[kMaxMorphTargets][3];
    float weight[kMaxMorphTargets];
    const uint32_t targets = m.target_count;
    for (int c = 0; c < 3; ++c) {
      base[c] = m.base[3 * set + c];
      out[c] = m.morphed[3 * set + c];
    }
    for (uint32_t k = 0; k < targets; ++k) {
      for (int c = 0; c < 3; ++c) delta[k][c] = m.targets[k].delta[3 * set + c] + m.first_vertex;
      weight[k] = m.targets[k].weight;
    }
    for (size_t i = 0; i < count; i += kWidth) {
      F sum[3];
      staticFor<3>([&](auto c) { sum[c] = L::load(base[c] + i); });
      for (uint32_t k = 0; k < targets; ++k) {
        const F w = L::set1(weight[k]);
        staticFor<3>([&](auto c) { sum[c] = M::madd(w, L::load(delta[k][c] + i), sum[c]); });
      }
      staticFor<3>([&](auto c) { L::store(out[c] + i, sum[c]); });
    }
  }

  static void sparse(const MorphArgs& m, int set, size_t count) {
    float* out[3];
    for (int c = 0; c < 3; ++c) {
      out[c] = m.morphed[3 * set + c];
      std::memcpy(out[c], m.base[3 * set + c], count * sizeof(float));
    }
    for (uint32_t k = 0; k < m.target_count; ++k) {
      const MorphTargetArgs& t = m.targets[k];
      const float* delta[3] = {t.delta[3 * set], t.delta[3 * set + 1], t.delta[3 * set + 2]};
      for (size_t e = t.begin; e < t.end; ++e) {
        const size_t v = t.index[e] - m.first_vertex;
        for (int c = 0; c < 3; ++c) out[c][v] = madd1(t.weight, delta[c][e], out[c][v]);
      }
    }
  }

  static void run(const FrameData&, const BlockArgs& block) {
    const MorphArgs& m = *block.morph;
    for (int set = 0; set < kMorphSets; ++set) {
      if (m.morphed[3 * set] == nullptr) continue;
      if (m.sparse) {
        sparse(m, set, block.count);
      } else {
        dense(m, set, block.count);
      }
    }
    if (!m.renormalize) return;
    for (int set : {kMorphNormalSet, kMorphTangentSet}) {
      float* const* d = m.morphed + 3 * set;
      if (d[0] == nullptr) continue;
      for (size_t i = 0; i < block.count; i += kWidth) {
        F x = L::load(d[0] + i), y = L::load(d[1] + i), z = L::load(d[2] + i);
        Normalize::normalize(x, y, z);
        L::store(d[0] + i, x);
        L::store(d[1] + i, y);
        L::store(d[2] + i, z);
      }
    }
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
