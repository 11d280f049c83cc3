// SPDX-License-Identifier: MIT
// The 16-lane AVX-512F type. Same operations as lane_scalar.h, lane by lane; rsqrt14 is the
// estimate.
#pragma once

#include <cstddef>
#include <cstdint>

#include <immintrin.h>

#include "kernels/static_for.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

struct Lane {
  static constexpr int kWidth = 16;
  static constexpr bool kHasFma = true;
  // Record chunks blended per pass (stage_transform.h): 16 accumulators per chunk: two would take all 32
  // ZMM registers (records with normals use the half vectors instead).
  static constexpr int kChunksPerPass = 1;
  // Half vectors (8 floats): a 24-float record is one full and one half vector (stage_transform.h,
  // blendFirstOneAndHalf below).
  static constexpr bool kHalfVectors = true;

  struct F {
    __m512 v;
  };
  using Mask = __mmask16;
  struct H {
    __m256 v;
  };

  static F set1(float x) { return F{_mm512_set1_ps(x)}; }
  static F zero() { return F{_mm512_setzero_ps()}; }
  static F load(const float* p) { return F{_mm512_loadu_ps(p)}; }
  static void store(float* p, F x) { _mm512_storeu_ps(p, x.v); }

  // The blend steps of stage_transform.h, acc = w * record and acc += w * record, each one weight
  // broadcast and one multiply(-add) per vector with the record as its memory operand, written
  // as one asm statement. GCC 12 splits the loads out of the intrinsic multiply-adds and
  // hoists them above the blend of earlier lanes, more live vectors than the 32 registers,
  // so a positions-only blend spilled more than it computed: this form measured 1.75 times
  // faster there, and 2 to 4 per cent with normals (docs/benchmark.md). kFused false: a
  // multiply, then an add, as madd<false>.
  static constexpr bool kHasBlendSteps = true;
  static F blendFirst(const float* weight, const float* record) {
    __m512 sum;
    asm("vbroadcastss %[w], %[sum]\n\t"
        "vmulps %[record], %[sum], %[sum]"
        : [sum] "=&v"(sum)
        : [w] "m"(*weight), [record] "m"(*reinterpret_cast<const __m512*>(record)));
    return F{sum};
  }
  template <bool kFused>
  static F blendNext(F sum, const float* weight, const float* record) {
    __m512 w;
    if constexpr (kFused) {
      asm("vbroadcastss %[w_in], %[w]\n\t"
          "vfmadd231ps %[record], %[w], %[sum]"
          : [sum] "+v"(sum.v), [w] "=&v"(w)
          : [w_in] "m"(*weight), [record] "m"(*reinterpret_cast<const __m512*>(record)));
    } else {
      asm("vbroadcastss %[w_in], %[w]\n\t"
          "vmulps %[record], %[w], %[w]\n\t"
          "vaddps %[w], %[sum], %[sum]"
          : [sum] "+v"(sum.v), [w] "=&v"(w)
          : [w_in] "m"(*weight), [record] "m"(*reinterpret_cast<const __m512*>(record)));
    }
    return sum;
  }
  // The same for a record of one and a half vectors (floats [0, 16) and [16, 24)) with one
  // broadcast for both: %g and %t name the 512- and 256-bit views of one register. Registers used
  // at 256 bits are held to ymm0-15 ("x"): ymm16-31 need AVX-512VL, which the plan does not
  // require.
  static void blendFirstOneAndHalf(const float* weight, const float* record, F& full, H& half) {
    __m512 w;
    asm("vbroadcastss %[w_in], %g[w]\n\t"
        "vmulps %[record], %g[w], %g[full]\n\t"
        "vmulps %[record_half], %t[w], %t[half]"
        : [full] "=&v"(full.v), [half] "=&x"(half.v), [w] "=&x"(w)
        : [w_in] "m"(*weight), [record] "m"(*reinterpret_cast<const __m512*>(record)),
          [record_half] "m"(*reinterpret_cast<const __m256*>(record + kWidth)));
  }
  template <bool kFused>
  static void blendNextOneAndHalf(const float* weight, const float* record, F& full, H& half) {
    __m512 w;
    if constexpr (kFused) {
      asm("vbroadcastss %[w_in], %g[w]\n\t"
          "vfmadd231ps %[record], %g[w], %g[full]\n\t"
          "vfmadd231ps %[record_half], %t[w], %t[half]"
          : [full] "+v"(full.v), [half] "+x"(half.v), [w] "=&x"(w)
          : [w_in] "m"(*weight), [record] "m"(*reinterpret_cast<const __m512*>(record)),
            [record_half] "m"(*reinterpret_cast<const __m256*>(record + kWidth)));
    } else {
      __m512 product;
      asm("vbroadcastss %[w_in], %g[w]\n\t"
          "vmulps %[record], %g[w], %g[product]\n\t"
          "vaddps %g[product], %g[full], %g[full]\n\t"
          "vmulps %[record_half], %t[w], %t[product]\n\t"
          "vaddps %t[product], %t[half], %t[half]"
          : [full] "+v"(full.v), [half] "+x"(half.v), [w] "=&x"(w), [product] "=&x"(product)
          : [w_in] "m"(*weight), [record] "m"(*reinterpret_cast<const __m512*>(record)),
            [record_half] "m"(*reinterpret_cast<const __m256*>(record + kWidth)));
    }
  }
  // [low | high] (AVX-512F has no 32x8 insert; the 64x4 one moves the same bits).
  static F joinHalves(H low, H high) {
    return F{_mm512_castpd_ps(_mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_castps_pd(low.v)),
                                                 _mm256_castps_pd(high.v), 1))};
  }

  static F add(F a, F b) { return F{_mm512_add_ps(a.v, b.v)}; }
  static F sub(F a, F b) { return F{_mm512_sub_ps(a.v, b.v)}; }
  static F mul(F a, F b) { return F{_mm512_mul_ps(a.v, b.v)}; }
  static F div(F a, F b) { return F{_mm512_div_ps(a.v, b.v)}; }
  template <bool kFused>
  static F madd(F a, F b, F c) {
    if constexpr (kFused) {
      return F{_mm512_fmadd_ps(a.v, b.v, c.v)};
    } else {
      return F{_mm512_add_ps(_mm512_mul_ps(a.v, b.v), c.v)};
    }
  }
  template <bool kFused>
  static F nmadd(F a, F b, F c) {
    if constexpr (kFused) {
      return F{_mm512_fnmadd_ps(a.v, b.v, c.v)};
    } else {
      return F{_mm512_sub_ps(c.v, _mm512_mul_ps(a.v, b.v))};
    }
  }
  static F sqrt(F a) { return F{_mm512_sqrt_ps(a.v)}; }
  static F rsqrtEstimate(F a) { return F{_mm512_rsqrt14_ps(a.v)}; }
  static F abs(F a) { return F{_mm512_abs_ps(a.v)}; }
  static F max(F a, F b) { return F{_mm512_max_ps(a.v, b.v)}; }
  static Mask equal(F a, F b) { return _mm512_cmp_ps_mask(a.v, b.v, _CMP_EQ_OQ); }
  static F select(Mask m, F a, F b) { return F{_mm512_mask_blend_ps(m, b.v, a.v)}; }

  static F exponentScale(F m) {
    const __m512i exponent = _mm512_srli_epi32(
        _mm512_and_si512(_mm512_castps_si512(m.v), _mm512_set1_epi32(0x7F800000)), 23);
    const __m512i scale_exponent =
        _mm512_max_epi32(_mm512_sub_epi32(_mm512_set1_epi32(254), exponent), _mm512_set1_epi32(1));
    return F{_mm512_castsi512_ps(_mm512_slli_epi32(scale_exponent, 23))};
  }

  template <uint32_t kStride>
  static void recordOffsets(const uint8_t* indices, uint32_t last, uint32_t* out) {
    const __m128i packed = _mm_loadu_si128(reinterpret_cast<const __m128i*>(indices));
    storeOffsets<kStride>(_mm512_cvtepu8_epi32(packed), last, out);
  }
  template <uint32_t kStride>
  static void recordOffsets(const uint16_t* indices, uint32_t last, uint32_t* out) {
    const __m256i packed = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(indices));
    storeOffsets<kStride>(_mm512_cvtepu16_epi32(packed), last, out);
  }
  template <uint32_t kStride>
  static void storeOffsets(__m512i index, uint32_t last, uint32_t* out) {
    const __m512i clamped = _mm512_min_epu32(index, _mm512_set1_epi32(static_cast<int>(last)));
    _mm512_storeu_si512(out,
                        _mm512_mullo_epi32(clamped, _mm512_set1_epi32(static_cast<int>(kStride))));
  }

  // Two 8x8 transposes side by side: rows[l] = [8 floats of lane l | 8 floats of lane l + 8]
  // for l < 8 -> rows[c] = component c of lanes 0..15, in lane order.
  [[gnu::always_inline]] static inline void transposeHalves(F* rows) {
    __m512 t[8], u[8];
    staticFor<4>([&](auto k) __attribute__((always_inline)) {
      t[2 * k] = _mm512_unpacklo_ps(rows[2 * k].v, rows[2 * k + 1].v);
      t[2 * k + 1] = _mm512_unpackhi_ps(rows[2 * k].v, rows[2 * k + 1].v);
    });
    staticFor<2>([&](auto k) __attribute__((always_inline)) {
      u[4 * k] = _mm512_shuffle_ps(t[4 * k], t[4 * k + 2], 0x44);
      u[4 * k + 1] = _mm512_shuffle_ps(t[4 * k], t[4 * k + 2], 0xEE);
      u[4 * k + 2] = _mm512_shuffle_ps(t[4 * k + 1], t[4 * k + 3], 0x44);
      u[4 * k + 3] = _mm512_shuffle_ps(t[4 * k + 1], t[4 * k + 3], 0xEE);
    });
    // u[4k + q], 128-bit blocks: component q then q + 4 of lanes 4k..4k+3, then the same for
    // lanes 8 + 4k... Interleave the blocks of u[q] (lanes 0..3) and u[4 + q] (lanes 4..7).
    const __m512i even_blocks =
        _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27);
    const __m512i odd_blocks =
        _mm512_setr_epi32(4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31);
    staticFor<4>([&](auto q) __attribute__((always_inline)) {
      rows[q].v = _mm512_permutex2var_ps(u[q], even_blocks, u[4 + q]);
      rows[4 + q].v = _mm512_permutex2var_ps(u[q], odd_blocks, u[4 + q]);
    });
  }

  // 16x16 transpose: rows[l] = 16 floats of lane l -> rows[c] = component c of the 16 lanes.
  // Always inlined and unrolled at compile time: otherwise the rows go through memory.
  [[gnu::always_inline]] static inline void transposeSquare(F* rows) {
    __m512 t[16], u[16];
    staticFor<8>([&](auto k) __attribute__((always_inline)) {
      t[2 * k] = _mm512_unpacklo_ps(rows[2 * k].v, rows[2 * k + 1].v);
      t[2 * k + 1] = _mm512_unpackhi_ps(rows[2 * k].v, rows[2 * k + 1].v);
    });
    staticFor<4>([&](auto k) __attribute__((always_inline)) {
      const __m512d a = _mm512_castps_pd(t[4 * k]), b = _mm512_castps_pd(t[4 * k + 1]);
      const __m512d c = _mm512_castps_pd(t[4 * k + 2]), d = _mm512_castps_pd(t[4 * k + 3]);
      u[4 * k] = _mm512_castpd_ps(_mm512_unpacklo_pd(a, c));
      u[4 * k + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(a, c));
      u[4 * k + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(b, d));
      u[4 * k + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(b, d));
    });
    // u[4g + q]: components q, q+4, q+8, q+12 (one per 128-bit lane) of lanes 4g..4g+3.
    staticFor<4>([&](auto q) __attribute__((always_inline)) {
      const __m512 v1 = _mm512_shuffle_f32x4(u[q], u[4 + q], 0x44);
      const __m512 v2 = _mm512_shuffle_f32x4(u[q], u[4 + q], 0xEE);
      const __m512 v3 = _mm512_shuffle_f32x4(u[8 + q], u[12 + q], 0x44);
      const __m512 v4 = _mm512_shuffle_f32x4(u[8 + q], u[12 + q], 0xEE);
      rows[q].v = _mm512_shuffle_f32x4(v1, v3, 0x88);
      rows[4 + q].v = _mm512_shuffle_f32x4(v1, v3, 0xDD);
      rows[8 + q].v = _mm512_shuffle_f32x4(v2, v4, 0x88);
      rows[12 + q].v = _mm512_shuffle_f32x4(v2, v4, 0xDD);
    });
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
