// SPDX-License-Identifier: MIT
// The arithmetic every stage shares, written once against the lane type L of the including
// translation unit: the multiply-add policy, dot products, normalization per precision mode and
// the sphere-map formula (docs/semantics.md, decisions 4 to 6).
//
// Order of operations is fixed and written out (madd chains from the constant term up), so
// deterministic mode, which only turns fusing off, is bit-identical on every lane type.
#pragma once

#include "kernels/stage_table.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

template <class L, bool kFmaWanted>
struct VectorMath {
  using F = typename L::F;
  static constexpr bool kFma = L::kHasFma && kFmaWanted;

  [[gnu::always_inline]] static inline F madd(F a, F b, F c) {
    return L::template madd<kFma>(a, b, c);
  }
  [[gnu::always_inline]] static inline F nmadd(F a, F b, F c) {
    return L::template nmadd<kFma>(a, b, c);
  }
  [[gnu::always_inline]] static inline F dot3(F ax, F ay, F az, F bx, F by, F bz) {
    return madd(az, bz, madd(ay, by, L::mul(ax, bx)));
  }
  // row[0] * x + row[1] * y + row[2] * z + row[3]
  [[gnu::always_inline]] static inline F affineRow(const float* row, F x, F y, F z) {
    return madd(L::set1(row[2]), z,
                madd(L::set1(row[1]), y, madd(L::set1(row[0]), x, L::set1(row[3]))));
  }
};

// Precision-dependent math; P is the stage's precision mode.
template <class L, PrecisionMode P>
struct PreciseMath : VectorMath<L, P != PrecisionMode::kDeterministic> {
  using Base = VectorMath<L, P != PrecisionMode::kDeterministic>;
  using F = typename L::F;
  using Base::dot3;
  using Base::madd;
  using Base::nmadd;
  static constexpr bool kEstimate = P == PrecisionMode::kFast || P == PrecisionMode::kRefined;

  // 1 / sqrt(length2) from the estimate, with one Newton-Raphson step in refined mode:
  // r' = r * (1.5 - 0.5 * a * r * r).
  [[gnu::always_inline]] static inline F inverseRoot(F length2) {
    F inverse = L::rsqrtEstimate(length2);
    if constexpr (P == PrecisionMode::kRefined) {
      const F half_a = L::mul(L::set1(0.5f), length2);
      inverse = L::mul(inverse, nmadd(L::mul(half_a, inverse), inverse, L::set1(1.5f)));
    }
    return inverse;
  }

  // x / |x|; the zero vector stays zero.
  [[gnu::always_inline]] static inline void normalize(F& x, F& y, F& z) {
    const F zero = L::zero();
    if constexpr (kEstimate) {
      const F length2 = dot3(x, y, z, x, y, z);
      const F inverse = inverseRoot(length2);
      const auto is_zero = L::equal(length2, zero);
      x = L::select(is_zero, zero, L::mul(x, inverse));
      y = L::select(is_zero, zero, L::mul(y, inverse));
      z = L::select(is_zero, zero, L::mul(z, inverse));
    } else {
      // Scale by a power of two (exact) so that the largest component lands in [1, 4): no
      // overflow or underflow in the squares over the whole finite range, denormals included.
      const F largest = L::max(L::abs(x), L::max(L::abs(y), L::abs(z)));
      const F scale = L::exponentScale(largest);
      const F sx = L::mul(x, scale), sy = L::mul(y, scale), sz = L::mul(z, scale);
      const F length2 = dot3(sx, sy, sz, sx, sy, sz);
      const F inverse = L::div(L::set1(1.0f), L::sqrt(length2));
      // x * 0 is 0 for finite x and NaN for Inf or NaN: an Inf or NaN component poisons all three.
      const F poison = L::add(L::add(L::mul(x, zero), L::mul(y, zero)), L::mul(z, zero));
      const auto is_zero = L::equal(length2, zero);
      x = L::add(L::select(is_zero, zero, L::mul(sx, inverse)), poison);
      y = L::add(L::select(is_zero, zero, L::mul(sy, inverse)), poison);
      z = L::add(L::select(is_zero, zero, L::mul(sz, inverse)), poison);
    }
  }

  // The sphere map of R: s and t before the texture matrix. `sign` is +1 right-handed, -1 left.
  [[gnu::always_inline]] static inline void sphereMap(F sign, F rx, F ry, F rz, F& s, F& t) {
    const F half = L::set1(0.5f);
    // Left-handed uses (1 - Rz) and t = 1/2 - Ry/m; right-handed (Rz + 1) and t = 1/2 + Ry/m.
    // Multiplying by +-1 is exact, so both are the same IEEE operations as the formulas.
    const F q = L::add(L::mul(sign, rz), L::set1(1.0f));
    F x = rx, y = ry, w = q;
    F inverse_m;
    if constexpr (kEstimate) {
      const F length2 = dot3(x, y, w, x, y, w);
      inverse_m = L::mul(half, inverseRoot(length2));
      inverse_m = L::select(L::equal(length2, L::zero()), L::zero(), inverse_m);
    } else {
      const F largest = L::max(L::abs(x), L::max(L::abs(y), L::abs(w)));
      const F scale = L::exponentScale(largest);
      x = L::mul(x, scale);
      y = L::mul(y, scale);
      w = L::mul(w, scale);
      const F length = L::sqrt(dot3(x, y, w, x, y, w));
      inverse_m = L::select(L::equal(length, L::zero()), L::zero(), L::div(half, length));
    }
    // m == 0 gives inverse_m == 0 and so (1/2, 1/2).
    s = madd(x, inverse_m, half);
    t = madd(L::mul(sign, y), inverse_m, half);
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
