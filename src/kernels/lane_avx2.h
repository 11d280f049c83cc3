// SPDX-License-Identifier: MIT
// The 8-lane AVX2 + FMA type. Same operations as lane_scalar.h, lane by lane; madd<true> is one
// vfmadd (a single rounding), madd<false> a multiply then an add, as on every other lane type.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include <immintrin.h>

#include "kernels/static_for.h"
#include "kernels/store_first.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

struct Lane {
  static constexpr int kWidth = 8;
  // The skinning transform's scheduling choices, measured per ISA: see "Scheduling choices"
  // in stage_transform.h.
  static constexpr bool reloadsRowInputs(bool normal, bool /*wide_record*/, bool tangent) {
    return normal || tangent;
  }
  static constexpr bool kOffsetsAhead = false;
  static constexpr bool kRowsByInput = true;
  static constexpr bool kPairedOffsets = true;
  static constexpr bool kOffsetsByPointer = true;
  static constexpr bool kHasFma = true;
  // Record chunks blended per pass (stage_transform.h): 8 accumulators per chunk: two chunks would
  // take all 16 YMM registers.
  static constexpr int kChunksPerPass = 1;
  // Half vectors (4 floats): a 12-float bone record is one full and one half vector
  // (stage_transform.h, loadHalves below).
  static constexpr bool kHalfVectors = true;

  struct F {
    __m256 v;
  };
  using Mask = __m256;

  // Bone indices -> record byte offsets (stage_transform.h): offsets[l] = min(index, last) <<
  // kShift of lane l, widened, clamped and scaled in one vector.
  template <int kShift>
  static void recordOffsets(const uint8_t* indices, uint32_t last, uint32_t* offsets) {
    storeOffsets<kShift>(
        _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(indices))), last,
        offsets);
  }
  template <int kShift>
  static void recordOffsets(const uint16_t* indices, uint32_t last, uint32_t* offsets) {
    storeOffsets<kShift>(
        _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(indices))), last,
        offsets);
  }
  // The same from four 8-bit indices side by side in each vertex (glTF's JOINTS_0), unpacked as
  // one 32-bit word a vertex: `byte` (0..3) of each of the kWidth words at `words`.
  template <int kShift>
  static void recordOffsets(const uint8_t* words, int byte, uint32_t last, uint32_t* offsets) {
    const __m256i all = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(words));
    const __m256i shifted = _mm256_srl_epi32(all, _mm_cvtsi32_si128(8 * byte));
    storeOffsets<kShift>(_mm256_and_si256(shifted, _mm256_set1_epi32(0xff)), last, offsets);
  }
  template <int kShift>
  static void storeOffsets(__m256i indices, uint32_t last, uint32_t* offsets) {
    const __m256i clamped = _mm256_min_epu32(indices, _mm256_set1_epi32(static_cast<int>(last)));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(offsets), _mm256_slli_epi32(clamped, kShift));
  }

  // The weights of lanes 0..3 and of lanes 4..7, each in both 128-bit halves: then the weight of
  // lane l in every lane is one in-lane shuffle (vpermps would take two cycles of an FMA pipe on
  // Zen 2, docs/benchmark.md).
  struct WeightSplats {
    __m256 low, high;
  };
  static WeightSplats weightSplats(F weights) {
    return {_mm256_permute2f128_ps(weights.v, weights.v, 0x00),
            _mm256_permute2f128_ps(weights.v, weights.v, 0x11)};
  }
  template <int kLane>
  static F splat(const WeightSplats& splats) {
    return F{_mm256_permute_ps(kLane < 4 ? splats.low : splats.high, (kLane % 4) * 0x55)};
  }
  // [weight of lane p x 4 | weight of lane p + 4 x 4], for the half vectors of lanes p, p + 4.
  template <int kPair>
  static F splatPair(F weights, const WeightSplats& /*splats*/) {
    return F{_mm256_permute_ps(weights.v, kPair * 0x55)};
  }
  // [4 floats at low | 4 floats at high]
  static F loadHalves(const float* low, const float* high) {
    return F{
        _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(low)), _mm_loadu_ps(high), 1)};
  }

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
  static F min(F a, F b) { return F{_mm256_min_ps(a.v, b.v)}; }
  static Mask equal(F a, F b) { return _mm256_cmp_ps(a.v, b.v, _CMP_EQ_OQ); }
  static Mask less(F a, F b) { return _mm256_cmp_ps(a.v, b.v, _CMP_LT_OQ); }
  static F negate(F a) { return F{_mm256_xor_ps(_mm256_set1_ps(-0.0f), a.v)}; }
  static F select(Mask m, F a, F b) { return F{_mm256_blendv_ps(b.v, a.v, m)}; }

  static F exponentScale(F m) {
    const __m256i exponent = _mm256_srli_epi32(
        _mm256_and_si256(_mm256_castps_si256(m.v), _mm256_set1_epi32(0x7F800000)), 23);
    const __m256i scale_exponent =
        _mm256_max_epi32(_mm256_sub_epi32(_mm256_set1_epi32(254), exponent), _mm256_set1_epi32(1));
    return F{_mm256_castsi256_ps(_mm256_slli_epi32(scale_exponent, 23))};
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

  // Strided groups (stage_format.h): rows[w] = the word at base + l * stride + 4 w of lanes l,
  // for the kWords <= kSpanWords words of the group, from one load per lane of
  // spanBytes<kWords>() bytes (the caller guarantees they may be read): 16 bytes up to four
  // words, else 32 and one 8x8 transpose. Stored back the same way where the caller allows it.
  static constexpr int kSpanWords = 8;
  template <int kWords>
  static constexpr uint8_t spanBytes() {
    return kWords <= 4 ? 16 : 32;
  }
  template <int kWords>
  [[gnu::always_inline]] static inline void loadRows(const char* base, size_t stride, F* rows) {
    if constexpr (kWords <= 4) {
      staticFor<4>([&](auto l) {
        rows[l] = loadHalves(reinterpret_cast<const float*>(base + l * stride),
                             reinterpret_cast<const float*>(base + (l + 4) * stride));
      });
      transposeHalves(rows);
    } else {
      staticFor<8>([&](auto l) {
        rows[l].v = _mm256_loadu_ps(reinterpret_cast<const float*>(base + l * stride));
      });
      transposeSquare(rows);
    }
  }
  // The inverse, in place: rows[c] = component c of the lanes (the rows past kComponents are
  // padding); writes exactly kComponents floats per lane, or (kWide) spanBytes() bytes per
  // lane in lane order.
  template <int kComponents, bool kWide>
  [[gnu::always_inline]] static inline void storeRows(char* base, size_t stride, F* rows) {
    const auto at = [&](int lane) { return reinterpret_cast<float*>(base + lane * stride); };
    if constexpr (kComponents <= 4) {
      transposeHalves(rows);  // its own inverse: rows[l] = [lane l | lane l + 4]
      staticFor<2>([&](auto half) {
        staticFor<4>([&](auto l) {
          const __m128 v =
              half == 0 ? _mm256_castps256_ps128(rows[l].v) : _mm256_extractf128_ps(rows[l].v, 1);
          if constexpr (kWide) {
            _mm_storeu_ps(at(l + 4 * half), v);
          } else {
            storeFirstFloats<kComponents>(at(l + 4 * half), v);
          }
        });
      });
    } else {
      transposeSquare(rows);  // rows[l] = lane l's eight words
      staticFor<8>([&](auto l) {
        if constexpr (kWide) {
          _mm256_storeu_ps(at(l), rows[l].v);
        } else {
          _mm_storeu_ps(at(l), _mm256_castps256_ps128(rows[l].v));
          storeFirstFloats<kComponents - 4>(at(l) + 4, _mm256_extractf128_ps(rows[l].v, 1));
        }
      });
    }
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
