// SPDX-License-Identifier: MIT
// The 8-lane AVX2 + FMA type. Same operations as lane_scalar.h, lane by lane; madd<true> is one
// vfmadd (a single rounding), madd<false> a multiply then an add, as on every other lane type.
#pragma once

#include <cstddef>
#include <cstdint>

#include <immintrin.h>

#include "kernels/static_for.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

struct Lane {
  static constexpr int kWidth = 8;
    static constexpr bool kHasFma = true;
  // Record chunks blended per pass (stage_transform.h): 8 accumulators per chunk: two chunks would take
  // all 16 YMM registers.
  static constexpr int kChunksPerPass = 1;
  // Half vectors (4 floats): a 12-float bone record is one full and one half vector
  // (stage_transform.h, blendFirstOneAndHalf below).
  static constexpr bool kHalfVectors = true;
  static constexpr bool kHasBlendSteps = false;  // stage_transform.h blends with load and madd

  struct F {
    __m256 v;
  };
  struct H {
    __m128 v;
  };
  using Mask = __m256;

  // The blend steps of a record of one and a half vectors (floats [0, 8) and [8, 12)), one
  // broadcast for both; kFused false: a multiply, then an add, as madd<false>.
  static void blendFirstOneAndHalf(const float* weight, const float* record, F& full, H& half) {
    const __m256 w = _mm256_broadcast_ss(weight);
    full.v = _mm256_mul_ps(w, _mm256_loadu_ps(record));
    half.v = _mm_mul_ps(_mm256_castps256_ps128(w), _mm_loadu_ps(record + kWidth));
  }
  template <bool kFused>
  static void blendNextOneAndHalf(const float* weight, const float* record, F& full, H& half) {
    const __m256 w = _mm256_broadcast_ss(weight);
    const __m128 w_half = _mm256_castps256_ps128(w);
    if constexpr (kFused) {
      full.v = _mm256_fmadd_ps(w, _mm256_loadu_ps(record), full.v);
      half.v = _mm_fmadd_ps(w_half, _mm_loadu_ps(record + kWidth), half.v);
    } else {
      full.v = _mm256_add_ps(_mm256_mul_ps(w, _mm256_loadu_ps(record)), full.v);
      half.v = _mm_add_ps(_mm_mul_ps(w_half, _mm_loadu_ps(record + kWidth)), half.v);
    }
  }
  static F joinHalves(H low, H high) { return F{_mm256_set_m128(high.v, low.v)}; }

  // Two 4x4 transposes side by side: rows[l] = [4 floats of lane l | 4 floats of lane l + 4]
  // for l < 4 -> rows[c] = component c of lanes 0..7, in lane order.
  [[gnu::always_inline]] static inline void transposeHalves(F* rows) {
    const __m256 t0 = _mm256_unpacklo_ps(rows[0].v, rows[1].v);
    const __m256 t1 = _mm256_unpackhi_ps(rows[0].v, rows[1].v);
    const __m256 t2 = _mm256_unpacklo_ps(rows[2].v, rows[3].v);
    const __m256 t3 = _mm256_unpackhi_ps(rows[2].v, rows[3].v);
    rows[0].v = _mm256_shuffle_ps(t0, t2, 0x44);
    rows[1].v = _mm256_shuffle_ps(t0, t2, 0xEE);
    rows[2].v = _mm256_shuffle_ps(t1, t3, 0x44);
    rows[3].v = _mm256_shuffle_ps(t1, t3, 0xEE);
  }

  static F set1(float x) { return F{_mm256_set1_ps(x)}; }
  static F zero() { return F{_mm256_setzero_ps()}; }
  static F load(const float* p) { return F{_mm256_loadu_ps(p)}; }
  static void store(float* p, F x) { _mm256_storeu_ps(p, x.v); }

  static F add(F a, F b) { return F{_mm256_add_ps(a.v, b.v)}; }
  static F sub(F a, F b) { return F{_mm256_sub_ps(a.v, b.v)}; }
  static F mul(F a, F b) { return F{_mm256_mul_ps(a.v, b.v)}; }
  static F div(F a, F b) { return F{_mm256_div_ps(a.v, b.v)}; }
  template <bool kFused>
  static F madd(F a, F b, F c) {
    if constexpr (kFused) {
      return F{_mm256_fmadd_ps(a.v, b.v, c.v)};
    } else {
      return F{_mm256_add_ps(_mm256_mul_ps(a.v, b.v), c.v)};
    }
  }
  template <bool kFused>
  static F nmadd(F a, F b, F c) {
    if constexpr (kFused) {
      return F{_mm256_fnmadd_ps(a.v, b.v, c.v)};
    } else {
      return F{_mm256_sub_ps(c.v, _mm256_mul_ps(a.v, b.v))};
    }
  }
  static F sqrt(F a) { return F{_mm256_sqrt_ps(a.v)}; }
  static F rsqrtEstimate(F a) { return F{_mm256_rsqrt_ps(a.v)}; }
  static F abs(F a) { return F{_mm256_andnot_ps(_mm256_set1_ps(-0.0f), a.v)}; }
  static F max(F a, F b) { return F{_mm256_max_ps(a.v, b.v)}; }
  static Mask equal(F a, F b) { return _mm256_cmp_ps(a.v, b.v, _CMP_EQ_OQ); }
  static F select(Mask m, F a, F b) { return F{_mm256_blendv_ps(b.v, a.v, m)}; }

  static F exponentScale(F m) {
    const __m256i exponent = _mm256_srli_epi32(
        _mm256_and_si256(_mm256_castps_si256(m.v), _mm256_set1_epi32(0x7F800000)), 23);
    const __m256i scale_exponent =
        _mm256_max_epi32(_mm256_sub_epi32(_mm256_set1_epi32(254), exponent), _mm256_set1_epi32(1));
    return F{_mm256_castsi256_ps(_mm256_slli_epi32(scale_exponent, 23))};
  }

  template <uint32_t kStride>
  static void recordOffsets(const uint8_t* indices, uint32_t last, uint32_t* out) {
    const __m128i packed = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(indices));
    storeOffsets<kStride>(_mm256_cvtepu8_epi32(packed), last, out);
  }
  template <uint32_t kStride>
  static void recordOffsets(const uint16_t* indices, uint32_t last, uint32_t* out) {
    const __m128i packed = _mm_loadu_si128(reinterpret_cast<const __m128i*>(indices));
    storeOffsets<kStride>(_mm256_cvtepu16_epi32(packed), last, out);
  }
  template <uint32_t kStride>
  static void storeOffsets(__m256i index, uint32_t last, uint32_t* out) {
    const __m256i clamped = _mm256_min_epu32(index, _mm256_set1_epi32(static_cast<int>(last)));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out),
                        _mm256_mullo_epi32(clamped, _mm256_set1_epi32(static_cast<int>(kStride))));
  }

  // 8x8 transpose: rows[l] = 8 floats of lane l -> rows[c] = component c of the 8 lanes.
  // Always inlined and unrolled at compile time: otherwise the rows go through memory.
  [[gnu::always_inline]] static inline void transposeSquare(F* rows) {
    __m256 t[8], u[8];
    staticFor<4>([&](auto k) __attribute__((always_inline)) {
      t[2 * k] = _mm256_unpacklo_ps(rows[2 * k].v, rows[2 * k + 1].v);
      t[2 * k + 1] = _mm256_unpackhi_ps(rows[2 * k].v, rows[2 * k + 1].v);
    });
    staticFor<2>([&](auto k) __attribute__((always_inline)) {
      u[4 * k] = _mm256_shuffle_ps(t[4 * k], t[4 * k + 2], 0x44);
      u[4 * k + 1] = _mm256_shuffle_ps(t[4 * k], t[4 * k + 2], 0xEE);
      u[4 * k + 2] = _mm256_shuffle_ps(t[4 * k + 1], t[4 * k + 3], 0x44);
      u[4 * k + 3] = _mm256_shuffle_ps(t[4 * k + 1], t[4 * k + 3], 0xEE);
    });
    // u[4k + q]: component q (low 128 bits) and q + 4 (high) of lanes 4k..4k+3.
    staticFor<4>([&](auto q) __attribute__((always_inline)) {
      rows[q].v = _mm256_permute2f128_ps(u[q], u[4 + q], 0x20);
      rows[4 + q].v = _mm256_permute2f128_ps(u[q], u[4 + q], 0x31);
    });
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
