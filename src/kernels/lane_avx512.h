// SPDX-License-Identifier: MIT
// The 16-lane AVX-512F type. Same operations as lane_scalar.h, lane by lane; rsqrt14 is the
// estimate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include <immintrin.h>

#include "kernels/static_for.h"
#include "kernels/store_first.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

struct Lane {
  static constexpr int kWidth = 16;
  // The skinning transform's scheduling choices, measured per ISA: see "Scheduling choices"
  // in stage_transform.h.
  static constexpr bool reloadsRowInputs(bool /*normal*/, bool /*wide_record*/, bool /*tangent*/) {
    return true;
  }
  static constexpr bool kOffsetsAhead = true;
  static constexpr bool kRowsByInput = false;
  static constexpr bool kPairedOffsets = true;
  static constexpr bool kOffsetsByPointer = false;
  static constexpr bool kHasFma = true;
  // Record chunks blended per pass (stage_transform.h): 16 accumulators per chunk: two would take
  // all 32 ZMM registers (records with normals use the half vectors instead).
  static constexpr int kChunksPerPass = 1;
  // Half vectors (8 floats): a 24-float record is one full and one half vector (stage_transform.h,
  // loadHalves below).
  static constexpr bool kHalfVectors = true;

  struct F {
    __m512 v;
  };
  using Mask = __mmask16;

  static F set1(float x) { return F{_mm512_set1_ps(x)}; }
  static F zero() { return F{_mm512_setzero_ps()}; }
  static F load(const float* p) { return F{_mm512_loadu_ps(p)}; }
  static void store(float* p, F x) { _mm512_storeu_ps(p, x.v); }

  // Bone indices -> record byte offsets (stage_transform.h): offsets[l] = min(index, last) <<
  // kShift of lane l, widened, clamped and scaled in one vector.
  template <int kShift>
  static void recordOffsets(const uint8_t* indices, uint32_t last, uint32_t* offsets) {
    storeOffsets<kShift>(
        _mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(indices))), last,
        offsets);
  }
  template <int kShift>
  static void recordOffsets(const uint16_t* indices, uint32_t last, uint32_t* offsets) {
    storeOffsets<kShift>(
        _mm512_cvtepu16_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(indices))), last,
        offsets);
  }
  // The same from four 8-bit indices side by side in each vertex (glTF's JOINTS_0), unpacked as
  // one 32-bit word a vertex: `byte` (0..3) of each of the kWidth words at `words`.
  template <int kShift>
  static void recordOffsets(const uint8_t* words, int byte, uint32_t last, uint32_t* offsets) {
    const __m512i shifted =
        _mm512_srl_epi32(_mm512_loadu_si512(words), _mm_cvtsi32_si128(8 * byte));
    storeOffsets<kShift>(_mm512_and_si512(shifted, _mm512_set1_epi32(0xff)), last, offsets);
  }
  template <int kShift>
  static void storeOffsets(__m512i indices, uint32_t last, uint32_t* offsets) {
    const __m512i clamped = _mm512_min_epu32(indices, _mm512_set1_epi32(static_cast<int>(last)));
    _mm512_storeu_si512(offsets, _mm512_slli_epi32(clamped, kShift));
  }

  // Each 128-bit block of the weights broadcast to all four: then the weight of lane l in every
  // lane is one in-lane shuffle.
  struct WeightSplats {
    __m512 block[4];
  };
  static WeightSplats weightSplats(F weights) {
    const __m512 w = weights.v;
    return {{_mm512_shuffle_f32x4(w, w, 0x00), _mm512_shuffle_f32x4(w, w, 0x55),
             _mm512_shuffle_f32x4(w, w, 0xAA), _mm512_shuffle_f32x4(w, w, 0xFF)}};
  }
  template <int kLane>
  static F splat(const WeightSplats& splats) {
    return F{_mm512_permute_ps(splats.block[kLane / 4], (kLane % 4) * 0x55)};
  }
  // [weight of lane p x 8 | weight of lane p + 8 x 8], for the half vectors of lanes p, p + 8.
  template <int kPair>
  static F splatPair(F weights, const WeightSplats& /*splats*/) {
    constexpr int kBlock = kPair / 4;
    constexpr int kSelect = kBlock | kBlock << 2 | (kBlock + 2) << 4 | (kBlock + 2) << 6;
    const __m512 blocks = _mm512_shuffle_f32x4(weights.v, weights.v, kSelect);
    return F{_mm512_permute_ps(blocks, (kPair % 4) * 0x55)};
  }
  // [8 floats at low | 8 floats at high]
  static F loadHalves(const float* low, const float* high) {
    const __m512d low_half = _mm512_castpd256_pd512(_mm256_castps_pd(_mm256_loadu_ps(low)));
    return F{
        _mm512_castpd_ps(_mm512_insertf64x4(low_half, _mm256_castps_pd(_mm256_loadu_ps(high)), 1))};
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
  static F min(F a, F b) { return F{_mm512_min_ps(a.v, b.v)}; }
  static Mask equal(F a, F b) { return _mm512_cmp_ps_mask(a.v, b.v, _CMP_EQ_OQ); }
  static Mask less(F a, F b) { return _mm512_cmp_ps_mask(a.v, b.v, _CMP_LT_OQ); }
  // The sign bit flipped; an integer xor, since _mm512_xor_ps needs AVX-512DQ.
  static F negate(F a) {
    return F{_mm512_castsi512_ps(
        _mm512_xor_si512(_mm512_castps_si512(a.v), _mm512_set1_epi32(INT32_MIN)))};
  }
  static F select(Mask m, F a, F b) { return F{_mm512_mask_blend_ps(m, b.v, a.v)}; }

  static F exponentScale(F m) {
    const __m512i exponent = _mm512_srli_epi32(
        _mm512_and_si512(_mm512_castps_si512(m.v), _mm512_set1_epi32(0x7F800000)), 23);
    const __m512i scale_exponent =
        _mm512_max_epi32(_mm512_sub_epi32(_mm512_set1_epi32(254), exponent), _mm512_set1_epi32(1));
    return F{_mm512_castsi512_ps(_mm512_slli_epi32(scale_exponent, 23))};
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

  // Four 4x4 transposes side by side, one per 128-bit block; its own inverse.
  [[gnu::always_inline]] static inline void transposeQuarters(F* rows) {
    const __m512 t0 = _mm512_unpacklo_ps(rows[0].v, rows[1].v);
    const __m512 t1 = _mm512_unpackhi_ps(rows[0].v, rows[1].v);
    const __m512 t2 = _mm512_unpacklo_ps(rows[2].v, rows[3].v);
    const __m512 t3 = _mm512_unpackhi_ps(rows[2].v, rows[3].v);
    rows[0].v = _mm512_shuffle_ps(t0, t2, 0x44);
    rows[1].v = _mm512_shuffle_ps(t0, t2, 0xEE);
    rows[2].v = _mm512_shuffle_ps(t1, t3, 0x44);
    rows[3].v = _mm512_shuffle_ps(t1, t3, 0xEE);
  }

  // Strided groups (stage_format.h): rows[w] = the word at base + l * stride + 4 w of lanes l,
  // for the kWords <= kSpanWords words of the group, from one load per lane of
  // spanBytes<kWords>() bytes (the caller guarantees they may be read): 16 bytes up to four
  // words, else 32. A 32-byte load takes the load slots of a 16-byte one, so a group of eight
  // words costs half the loads of two groups of four; 64-byte loads and a 16 x 16 transpose
  // were slower than groups of eight (docs/benchmark.md, "Format stages").
  static constexpr int kSpanWords = 8;
  template <int kWords>
  static constexpr uint8_t spanBytes() {
    return kWords <= 4 ? 16 : 32;
  }
  template <int kWords>
  [[gnu::always_inline]] static inline void loadRows(const char* base, size_t stride, F* rows) {
    const auto at = [&](int lane) { return reinterpret_cast<const float*>(base + lane * stride); };
    if constexpr (kWords <= 4) {
      // rows[l] holds lanes l, l + 4, l + 8, l + 12 in its four blocks.
      staticFor<4>([&](auto l) {
        __m512 v = _mm512_castps128_ps512(_mm_loadu_ps(at(l)));
        v = _mm512_insertf32x4(v, _mm_loadu_ps(at(l + 4)), 1);
        v = _mm512_insertf32x4(v, _mm_loadu_ps(at(l + 8)), 2);
        rows[l].v = _mm512_insertf32x4(v, _mm_loadu_ps(at(l + 12)), 3);
      });
      transposeQuarters(rows);
    } else {
      // Two lanes a row, in the order transposeOctets takes them.
      staticFor<4>([&](auto k) {
        const auto pair = [&](int a, int b) {  // insertf64x4: AVX-512F, unlike insertf32x8
          const __m512d low = _mm512_castpd256_pd512(_mm256_castps_pd(_mm256_loadu_ps(at(a))));
          return _mm512_castpd_ps(
              _mm512_insertf64x4(low, _mm256_castps_pd(_mm256_loadu_ps(at(b))), 1));
        };
        rows[k].v = pair(k, k + 4);
        rows[4 + k].v = pair(k + 8, k + 12);
      });
      transposeOctets(rows);
    }
  }
  // rows[k] = [lane k | lane k + 4] and rows[4 + k] = [lane 8 + k | lane 12 + k], 8 words each
  // -> rows[w] = word w of the 16 lanes. First a 4x4 transpose in each 128-bit block: u[4k + q]
  // holds in block b word 4 (b % 2) + q of lanes 8k + 4 (b / 2) .. + 3; then the blocks in
  // lane order.
  [[gnu::always_inline]] static inline void transposeOctets(F* rows) {
    __m512 u[8];
    staticFor<2>([&](auto k) {
      const __m512 t0 = _mm512_unpacklo_ps(rows[4 * k].v, rows[4 * k + 1].v);
      const __m512 t1 = _mm512_unpackhi_ps(rows[4 * k].v, rows[4 * k + 1].v);
      const __m512 t2 = _mm512_unpacklo_ps(rows[4 * k + 2].v, rows[4 * k + 3].v);
      const __m512 t3 = _mm512_unpackhi_ps(rows[4 * k + 2].v, rows[4 * k + 3].v);
      u[4 * k] = _mm512_shuffle_ps(t0, t2, 0x44);
      u[4 * k + 1] = _mm512_shuffle_ps(t0, t2, 0xEE);
      u[4 * k + 2] = _mm512_shuffle_ps(t1, t3, 0x44);
      u[4 * k + 3] = _mm512_shuffle_ps(t1, t3, 0xEE);
    });
    staticFor<4>([&](auto q) {
      rows[q].v = _mm512_shuffle_f32x4(u[q], u[4 + q], 0x88);
      rows[4 + q].v = _mm512_shuffle_f32x4(u[q], u[4 + q], 0xDD);
    });
  }
  // The inverse, in place: rows[c] = component c of the lanes (the rows past kComponents are
  // padding); writes exactly kComponents floats per lane, or (kWide) spanBytes() bytes per
  // lane in lane order.
  template <int kComponents, bool kWide>
  [[gnu::always_inline]] static inline void storeRows(char* base, size_t stride, F* rows) {
    const auto at = [&](int lane) { return reinterpret_cast<float*>(base + lane * stride); };
    // Block b of rows[l] (of rows[4 + l]): words 0..3 (4..7) of lane l + 4 b.
    transposeQuarters(rows);
    if constexpr (kComponents > 4) transposeQuarters(rows + 4);
    if constexpr (kComponents > 4 && kWide) {
      // Lanes l and l + 4 side by side: [rows[l] block 0 | rows[4 + l] block 0 | the same of
      // block 1], then lanes l + 8 and l + 12 from blocks 2 and 3.
      const __m512i first =
          _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 4, 5, 6, 7, 20, 21, 22, 23);
      const __m512i second =
          _mm512_setr_epi32(8, 9, 10, 11, 24, 25, 26, 27, 12, 13, 14, 15, 28, 29, 30, 31);
      __m512 pairs[8];
      staticFor<4>([&](auto l) {
        pairs[l] = _mm512_permutex2var_ps(rows[l].v, first, rows[4 + l].v);
        pairs[4 + l] = _mm512_permutex2var_ps(rows[l].v, second, rows[4 + l].v);
      });
      staticFor<4>([&](auto quarter) {  // lanes 4 quarter .. 4 quarter + 3
        staticFor<4>([&](auto l) {
          const __m512 v = pairs[4 * (quarter / 2) + l];
          const __m256 half =
              quarter % 2 == 0 ? _mm512_castps512_ps256(v)
                               : _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1));
          _mm256_storeu_ps(at(l + 4 * quarter), half);
        });
      });
    } else {
      staticFor<4>([&](auto block) {
        staticFor<4>([&](auto l) {
          const __m128 low = _mm512_extractf32x4_ps(rows[l].v, block);
          if constexpr (kWide) {
            _mm_storeu_ps(at(l + 4 * block), low);
          } else if constexpr (kComponents <= 4) {
            storeFirstFloats<kComponents>(at(l + 4 * block), low);
          } else {
            _mm_storeu_ps(at(l + 4 * block), low);
            storeFirstFloats<kComponents - 4>(at(l + 4 * block) + 4,
                                              _mm512_extractf32x4_ps(rows[4 + l].v, block));
          }
        });
      });
    }
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
