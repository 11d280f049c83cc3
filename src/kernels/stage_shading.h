// SPDX-License-Identifier: MIT
// The stages after the transform, each a plain SoA loop over a block: normalization of N_c,
// the reflection vector (and sphere map), the texture matrix, and the clip-space position. Each
// is specialised on its own switches only (precision, reflection mode, texture input shape,
// the multiply-add policy); counts, handedness and the per-vertex divide are run-time flags.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/stage_table.h"
#include "kernels/static_for.h"
#include "kernels/vector_math.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

// N_c / |N_c| in place (D3DRS_NORMALIZENORMALS).
template <class L, PrecisionStage P>
struct NormalizeStage {
  static void run(const FrameData& /*frame*/, const BlockArgs& block) {
    const BlockArgs b = block;  // see TransformStage::run
    using Math = PreciseMath<L, P>;
    for (size_t i = 0; i < b.count; i += L::kWidth) {
      auto x = L::load(b.camera_normal[0] + i), y = L::load(b.camera_normal[1] + i);
      auto z = L::load(b.camera_normal[2] + i);
      Math::normalize(x, y, z);
      L::store(b.camera_normal[0] + i, x);
      L::store(b.camera_normal[1] + i, y);
      L::store(b.camera_normal[2] + i, z);
    }
  }
};

// The camera-space reflection vector R from N_c (and P_c with a local viewer), or the sphere
// map (s, t) of it, into `generated`.
template <class L, ReflectionStage kMode, PrecisionStage P>
struct ReflectionStageKernel {
  static constexpr bool kLocal =
      kMode == ReflectionStage::kLocal || kMode == ReflectionStage::kSphereLocal;
  static constexpr bool kSphere =
      kMode == ReflectionStage::kSphereLocal || kMode == ReflectionStage::kSphereOrthogonal;

  static void run(const FrameData& /*frame*/, const BlockArgs& block) {
    const BlockArgs b = block;  // see TransformStage::run
    using Math = PreciseMath<L, P>;
    using F = typename L::F;
    const bool right_handed = (b.flags & kFlagRightHanded) != 0;
    for (size_t i = 0; i < b.count; i += L::kWidth) {
      const F nx = L::load(b.camera_normal[0] + i), ny = L::load(b.camera_normal[1] + i);
      const F nz = L::load(b.camera_normal[2] + i);
      F g[3];
      if constexpr (kLocal) {
        // R = I - 2 (N.I) N, I = nrm(P_c): the eye-to-vertex direction reflected.
        F ix = L::load(b.camera_position[0] + i), iy = L::load(b.camera_position[1] + i);
        F iz = L::load(b.camera_position[2] + i);
        Math::normalize(ix, iy, iz);
        const F d = Math::dot3(nx, ny, nz, ix, iy, iz);
        const F d2 = L::add(d, d);
        g[0] = Math::nmadd(d2, nx, ix);
        g[1] = Math::nmadd(d2, ny, iy);
        g[2] = Math::nmadd(d2, nz, iz);
      } else {
        // Orthogonal viewer: R = f - 2 (N.f) N with f = (0, 0, sign); N.f = sign * Nz exactly.
        const F sign = L::set1(right_handed ? -1.0f : 1.0f);
        const F d = L::mul(sign, nz);
        const F d2 = L::add(d, d);
        g[0] = Math::nmadd(d2, nx, L::zero());
        g[1] = Math::nmadd(d2, ny, L::zero());
        g[2] = Math::nmadd(d2, nz, sign);
      }
      if constexpr (kSphere) {
        Math::sphereMap(L::set1(right_handed ? 1.0f : -1.0f), g[0], g[1], g[2], g[0], g[1]);
        L::store(b.generated[0] + i, g[0]);
        L::store(b.generated[1] + i, g[1]);
      } else {
        staticFor<3>([&](auto c) { L::store(b.generated[c] + i, g[c]); });
      }
    }
  }
};

// The first texcoord_count components of T * t (D3DTTFF_COUNTn), optionally divided by the
// last per vertex (D3DTTFF_PROJECTED with the divide asked for).
template <class L, TextureInput kInput, bool kFmaWanted>
struct TextureMatrixStage {
  static void run(const FrameData& frame, const BlockArgs& block) {
    const BlockArgs b = block;  // see TransformStage::run
    using M = VectorMath<L, kFmaWanted>;
    using F = typename L::F;
    const uint32_t count = b.texcoord_count;
    const bool divide = (b.flags & kFlagDividePerVertex) != 0;
    for (size_t i = 0; i < b.count; i += L::kWidth) {
      const F g0 = L::load(b.texture_input[0] + i), g1 = L::load(b.texture_input[1] + i);
      F g2 = L::zero();
      if constexpr (kInput == TextureInput::kPoint) g2 = L::load(b.texture_input[2] + i);
      // Rows 0 and 1 always, 2 and 3 when the count asks for them. Every index into t is a
      // compile-time constant, so t stays in registers.
      F t[4] = {L::zero(), L::zero(), L::zero(), L::zero()};
      staticFor<4>([&](auto r) __attribute__((always_inline)) {
        if (r >= 2 && r >= count) return;
        const float* row = frame.texture + 4 * r;
        if constexpr (kInput == TextureInput::kUv) {
          t[r] = M::madd(L::set1(row[1]), g1, M::madd(L::set1(row[0]), g0, L::set1(row[2])));
        } else if constexpr (kInput == TextureInput::kSphere) {
          t[r] = M::madd(L::set1(row[1]), g1, M::madd(L::set1(row[0]), g0, L::set1(row[3])));
        } else {
          t[r] = M::affineRow(row, g0, g1, g2);
        }
      });
      if (divide) {
        // The first count - 1 components divided by the last, which becomes 1.
        const F last = count == 2 ? t[1] : count == 3 ? t[2] : t[3];
        staticFor<3>([&](auto r) __attribute__((always_inline)) {
          if (r + 1 < count) t[r] = L::div(t[r], last);
        });
        staticFor<4>([&](auto r) __attribute__((always_inline)) {
          if (r + 1 == count) t[r] = L::set1(1.0f);
        });
      }
      staticFor<4>([&](auto r) __attribute__((always_inline)) {
        if (r < count) L::store(b.out_texcoord[r] + i, t[r]);
      });
    }
  }
};

// Clip-space position Proj * [P_c, 1].
template <class L, bool kFmaWanted>
struct ClipStage {
  static void run(const FrameData& frame, const BlockArgs& block) {
    const BlockArgs b = block;  // see TransformStage::run
    using M = VectorMath<L, kFmaWanted>;
    for (size_t i = 0; i < b.count; i += L::kWidth) {
      const auto px = L::load(b.camera_position[0] + i), py = L::load(b.camera_position[1] + i);
      const auto pz = L::load(b.camera_position[2] + i);
      staticFor<4>([&](auto r) __attribute__((always_inline)) {
        L::store(b.out_clip[r] + i, M::affineRow(frame.projection + 4 * r, px, py, pz));
      });
    }
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
