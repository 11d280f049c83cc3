// SPDX-License-Identifier: MIT
// The tangent stage: what a scene with tangents does after the transform (which wrote T_c, the
// tangent by the blended 3x3, and its handedness w) and after the shading stage (which left N_c
// normalized when the scene asks): Gram-Schmidt of T_c against N_c, the normalization of T_c and
// the bitangent cross(N_c, T_c) * w. Specialised on orthogonalization, normalization and the
// precision; whether the bitangent is written is a compile-time switch of the loop, chosen per
// call like the transform's P_c (stage_transform.h says why).
//
// A stage of its own rather than part of the shading stage: the shading variants (texgen x
// normalize x precision) would multiply by these switches. It reads back from L1 what the
// transform and the shading stage stored.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/stage_table.h"
#include "kernels/static_for.h"
#include "kernels/vector_math.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

template <class L, bool kOrthogonalize, bool kNormalize, PrecisionMode P>
struct TangentStage {
  using F = typename L::F;
  using Math = PreciseMath<L, P>;
  static constexpr int kWidth = L::kWidth;
  // What is left of T_c after the projection counts as nothing below this fraction of T_c
  // (largest components compared, so no square can overflow): a tangent along the normal.
  static constexpr float kParallelResidue = 1e-6f;

  [[gnu::always_inline]] static inline F largestMagnitude(const F* v) {
    return L::max(L::abs(v[0]), L::max(L::abs(v[1]), L::abs(v[2])));
  }

  // t - (n.t / n.n) n, zero where that leaves less than kParallelResidue of t (and where t is
  // zero); n = 0 leaves t. Any Inf or NaN in the result poisons all three components.
  [[gnu::always_inline]] static inline void orthogonalize(const F* n, F* t) {
    const F zero = L::zero();
    const F nn = Math::dot3(n[0], n[1], n[2], n[0], n[1], n[2]);
    const F nt = Math::dot3(n[0], n[1], n[2], t[0], t[1], t[2]);
    const F s = L::select(L::equal(nn, zero), zero, L::div(nt, nn));
    F p[3];
    staticFor<3>([&](auto c) { p[c] = Math::nmadd(s, n[c], t[c]); });
    const auto parallel =
        L::less(largestMagnitude(p), L::mul(L::set1(kParallelResidue), largestMagnitude(t)));
    const F poison = L::add(L::add(L::mul(p[0], zero), L::mul(p[1], zero)), L::mul(p[2], zero));
    staticFor<3>([&](auto c) { t[c] = L::add(L::select(parallel, zero, p[c]), poison); });
  }

  template <bool kBitangent>
  static void loop(const BlockArgs& b) {
    constexpr bool kNeedsNormal = kOrthogonalize || kBitangent;
    for (size_t i = 0; i < b.count; i += kWidth) {
      F t[3], n[3] = {L::zero(), L::zero(), L::zero()};
      staticFor<3>([&](auto c) { t[c] = L::load(b.camera_tangent[c] + i); });
      if constexpr (kNeedsNormal) {
        staticFor<3>([&](auto c) { n[c] = L::load(b.camera_normal[c] + i); });
      }
      if constexpr (kOrthogonalize) orthogonalize(n, t);
      if constexpr (kNormalize) Math::normalize(t[0], t[1], t[2]);
      if constexpr (kOrthogonalize || kNormalize) {
        staticFor<3>([&](auto c) { L::store(b.camera_tangent[c] + i, t[c]); });
      }
      if constexpr (kBitangent) {
        const F w = L::load(b.camera_tangent[3] + i);
        // cross(n, t) * w, each component the difference of two products then the sign.
        L::store(b.out_bitangent[0] + i, L::mul(Math::nmadd(n[2], t[1], L::mul(n[1], t[2])), w));
        L::store(b.out_bitangent[1] + i, L::mul(Math::nmadd(n[0], t[2], L::mul(n[2], t[0])), w));
        L::store(b.out_bitangent[2] + i, L::mul(Math::nmadd(n[1], t[0], L::mul(n[0], t[1])), w));
      }
    }
  }

  static void run(const FrameData& /*frame*/, const BlockArgs& block) {
    const BlockArgs b = block;  // see TransformStage::run
    if (b.out_bitangent[0] != nullptr) {
      loop<true>(b);
    } else {
      loop<false>(b);
    }
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
