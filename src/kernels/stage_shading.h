// SPDX-License-Identifier: MIT
// The shading stage: everything after the transform, in registers, one pass over the block's
// P_c and N_c: normalization of N_c, the clip-space position, the generated texture coordinate
// (camera-space normal or position, the reflection vector with a local or an orthogonal viewer,
// or its sphere map) and the texture matrix. Specialised on the texgen mode, on whether N_c is
// normalized and on the precision; the texture output count, the per-vertex divide, the
// handedness and which outputs are written are run-time flags.
//
// These steps are cheap next to skinning, and chained as separate passes over the block each
// would read back and store again what the one before had just stored: measured, that cost a
// third of the unskinned pipeline's speed on AVX-512 (docs/architecture.md). So they are one
// stage, specialised only on their own switches.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/stage_table.h"
#include "kernels/static_for.h"
#include "kernels/vector_math.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

template <class L, TexGenStage kTexGen, bool kNormalize, PrecisionMode P>
struct ShadingStage {
  struct Matrices {
    float texture[16];     // rows, row-major
    float projection[16];  // rows, row-major
  };
  using F = typename L::F;
  using Math = PreciseMath<L, P>;
  static constexpr int kWidth = L::kWidth;
  static constexpr bool kNeedsNormal = kNormalize || texGenNeedsNormal(kTexGen);
  static constexpr bool kSphere =
      kTexGen == TexGenStage::kSphereLocal || kTexGen == TexGenStage::kSphereOrthogonal;

  // The generated coordinate t = (g0, g1, g2, 1) before the texture matrix; pass-through is
  // (u, v, 1, 0) and the sphere map (s, t, 0, 1).
  [[gnu::always_inline]] static inline void generate(const BlockArgs& b, size_t i, const F* pc,
                                                     const F* nc, bool right_handed, F* g) {
    if constexpr (kTexGen == TexGenStage::kPassThrough) {
      g[0] = L::load(b.texcoord[0] + i);
      g[1] = L::load(b.texcoord[1] + i);
    } else if constexpr (kTexGen == TexGenStage::kCameraNormal) {
      for (int c = 0; c < 3; ++c) g[c] = nc[c];
    } else if constexpr (kTexGen == TexGenStage::kCameraPosition) {
      for (int c = 0; c < 3; ++c) g[c] = pc[c];
    } else if constexpr (kTexGen == TexGenStage::kReflectLocal ||
                         kTexGen == TexGenStage::kSphereLocal) {
      // R = I - 2 (N.I) N, I = nrm(P_c): the eye-to-vertex direction reflected.
      F ix = pc[0], iy = pc[1], iz = pc[2];
      Math::normalize(ix, iy, iz);
      const F d = Math::dot3(nc[0], nc[1], nc[2], ix, iy, iz);
      const F d2 = L::add(d, d);
      g[0] = Math::nmadd(d2, nc[0], ix);
      g[1] = Math::nmadd(d2, nc[1], iy);
      g[2] = Math::nmadd(d2, nc[2], iz);
    } else {
      // Orthogonal viewer: R = f - 2 (N.f) N with f = (0, 0, sign); N.f = sign * Nz exactly.
      const F sign = L::set1(right_handed ? -1.0f : 1.0f);
      const F d = L::mul(sign, nc[2]);
      const F d2 = L::add(d, d);
      g[0] = Math::nmadd(d2, nc[0], L::zero());
      g[1] = Math::nmadd(d2, nc[1], L::zero());
      g[2] = Math::nmadd(d2, nc[2], sign);
    }
    if constexpr (kSphere) {
      Math::sphereMap(L::set1(right_handed ? 1.0f : -1.0f), g[0], g[1], g[2], g[0], g[1]);
    }
  }

  // The first texcoord_count components of T * t (D3DTTFF_COUNTn), optionally divided by the
  // last per vertex (D3DTTFF_PROJECTED with the divide asked for).
  [[gnu::always_inline]] static inline void textureMatrix(const Matrices& frame, const BlockArgs& b,
                                                          size_t i, const F* g) {
    const uint32_t count = b.texcoord_count;
    // Rows 0 and 1 always, 2 and 3 when the count asks for them. Every index into t is a
    // compile-time constant, so t stays in registers.
    F t[4] = {L::zero(), L::zero(), L::zero(), L::zero()};
    staticFor<4>([&](auto r) __attribute__((always_inline)) {
      if (r >= 2 && r >= count) return;
      const float* row = frame.texture + 4 * r;
      if constexpr (kTexGen == TexGenStage::kPassThrough) {
        t[r] =
            Math::madd(L::set1(row[1]), g[1], Math::madd(L::set1(row[0]), g[0], L::set1(row[2])));
      } else if constexpr (kSphere) {
        t[r] =
            Math::madd(L::set1(row[1]), g[1], Math::madd(L::set1(row[0]), g[0], L::set1(row[3])));
      } else {
        t[r] = Math::affineRow(row, g[0], g[1], g[2]);
      }
    });
    if (b.flags & kFlagDividePerVertex) {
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

  // kClip: the clip-space position is written. A compile-time switch of the loop, as the
  // transform's P_c (stage_transform.h says why).
  template <bool kClip>
  static void loop(const Matrices& frame, const BlockArgs& b) {
    constexpr bool kNeedsPosition = kClip || texGenNeedsPosition(kTexGen);
    const bool right_handed = (b.flags & kFlagRightHanded) != 0;
    const bool write_normal = (b.flags & kFlagWriteNormal) != 0;
    for (size_t i = 0; i < b.count; i += kWidth) {
      F pc[3] = {L::zero(), L::zero(), L::zero()}, nc[3] = {L::zero(), L::zero(), L::zero()};
      if constexpr (kNeedsPosition) {
        staticFor<3>([&](auto c) { pc[c] = L::load(b.camera_position[c] + i); });
      }
      if constexpr (kNeedsNormal) {
        staticFor<3>([&](auto c) { nc[c] = L::load(b.camera_normal[c] + i); });
      }
      if constexpr (kNormalize) {
        Math::normalize(nc[0], nc[1], nc[2]);
        if (write_normal) staticFor<3>([&](auto c) { L::store(b.camera_normal[c] + i, nc[c]); });
      }
      if constexpr (kClip) {
        staticFor<4>([&](auto r) __attribute__((always_inline)) {
          L::store(b.out_clip[r] + i,
                   Math::affineRow(frame.projection + 4 * r, pc[0], pc[1], pc[2]));
        });
      }
      if constexpr (kTexGen != TexGenStage::kNone) {
        F g[3];
        generate(b, i, pc, nc, right_handed, g);
        textureMatrix(frame, b, i, g);
      }
    }
  }

  static void run(const FrameData& frame, const BlockArgs& block) {
    const BlockArgs b = block;  // see TransformStage::run
    // Local copies of the matrices, for the same reason: their broadcasts stay out of the loop.
    Matrices m;
    for (int i = 0; i < 16; ++i) {
      m.texture[i] = frame.texture[i];
      m.projection[i] = frame.projection[i];
    }
    if (b.out_clip[0] != nullptr) {
      loop<true>(m, b);
    } else {
      loop<false>(m, b);
    }
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
