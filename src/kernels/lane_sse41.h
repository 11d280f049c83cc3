// SPDX-License-Identifier: MIT
// The 4-lane SSE4.1 type. Same operations as lane_scalar.h, lane by lane (maxps returns the
// second operand when either is NaN, as the scalar max does); no FMA on this ISA.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include <smmintrin.h>

#include "kernels/static_for.h"
#include "kernels/store_first.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

struct Lane {
  static constexpr int kWidth = 4;
  // The skinning transform's scheduling choices, measured per ISA: see "Scheduling choices"
  // in stage_transform.h.
  static constexpr bool reloadsRowInputs(bool /*normal*/, bool wide_record, bool /*tangent*/) {
    return wide_record;
  }
  static constexpr bool kOffsetsAhead = true;
  static constexpr bool kRowsByInput = false;
  static constexpr bool kPairedOffsets = false;
  static constexpr bool kOffsetsByPointer = true;
  static constexpr bool kHasFma = false;
  // Record chunks blended per pass (stage_transform.h): 3 chunks x 4 lanes = 12 of the 16 XMM
  // registers accumulate, the rest hold weights and temporaries.
  static constexpr int kChunksPerPass = 3;
  static constexpr bool kHalfVectors = false;  // no half-width type (stage_transform.h)

  struct F {
    __m128 v;
  };
  using Mask = __m128;

  static F set1(float x) { return F{_mm_set1_ps(x)}; }
  static F zero() { return F{_mm_setzero_ps()}; }
  static F load(const float* p) { return F{_mm_loadu_ps(p)}; }
  static void store(float* p, F x) { _mm_storeu_ps(p, x.v); }

  static F add(F a, F b) { return F{_mm_add_ps(a.v, b.v)}; }
  static F sub(F a, F b) { return F{_mm_sub_ps(a.v, b.v)}; }
  static F mul(F a, F b) { return F{_mm_mul_ps(a.v, b.v)}; }
  static F div(F a, F b) { return F{_mm_div_ps(a.v, b.v)}; }
  template <bool kFused>
  static F madd(F a, F b, F c) {
    return F{_mm_add_ps(_mm_mul_ps(a.v, b.v), c.v)};
  }
  template <bool kFused>
  static F nmadd(F a, F b, F c) {
    return F{_mm_sub_ps(c.v, _mm_mul_ps(a.v, b.v))};
  }
  static F sqrt(F a) { return F{_mm_sqrt_ps(a.v)}; }
  static F rsqrtEstimate(F a) { return F{_mm_rsqrt_ps(a.v)}; }
  static F abs(F a) { return F{_mm_andnot_ps(_mm_set1_ps(-0.0f), a.v)}; }
  static F max(F a, F b) { return F{_mm_max_ps(a.v, b.v)}; }
  static F min(F a, F b) { return F{_mm_min_ps(a.v, b.v)}; }
  static Mask equal(F a, F b) { return _mm_cmpeq_ps(a.v, b.v); }
  static Mask less(F a, F b) { return _mm_cmplt_ps(a.v, b.v); }
  static F negate(F a) { return F{_mm_xor_ps(_mm_set1_ps(-0.0f), a.v)}; }
  static F select(Mask m, F a, F b) { return F{_mm_blendv_ps(b.v, a.v, m)}; }

  static F exponentScale(F m) {
    const __m128i exponent =
        _mm_srli_epi32(_mm_and_si128(_mm_castps_si128(m.v), _mm_set1_epi32(0x7F800000)), 23);
    const __m128i scale_exponent =
        _mm_max_epi32(_mm_sub_epi32(_mm_set1_epi32(254), exponent), _mm_set1_epi32(1));
    return F{_mm_castsi128_ps(_mm_slli_epi32(scale_exponent, 23))};
  }

  // Bone indices -> record byte offsets (stage_transform.h): offsets[l] = min(index, last) <<
  // kShift of lane l, widened, clamped and scaled in one vector.
  template <int kShift>
  static void recordOffsets(const uint8_t* indices, uint32_t last, uint32_t* offsets) {
    int32_t packed;
    std::memcpy(&packed, indices, sizeof packed);
    storeOffsets<kShift>(_mm_cvtepu8_epi32(_mm_cvtsi32_si128(packed)), last, offsets);
  }
  template <int kShift>
  static void recordOffsets(const uint16_t* indices, uint32_t last, uint32_t* offsets) {
    storeOffsets<kShift>(
        _mm_cvtepu16_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(indices))), last,
        offsets);
  }
  // The same from four 8-bit indices side by side in each vertex (glTF's JOINTS_0), unpacked as
  // one 32-bit word a vertex: `byte` (0..3) of each of the kWidth words at `words`.
  template <int kShift>
  static void recordOffsets(const uint8_t* words, int byte, uint32_t last, uint32_t* offsets) {
    const __m128i all = _mm_loadu_si128(reinterpret_cast<const __m128i*>(words));
    const __m128i shifted = _mm_srl_epi32(all, _mm_cvtsi32_si128(8 * byte));
    storeOffsets<kShift>(_mm_and_si128(shifted, _mm_set1_epi32(0xff)), last, offsets);
  }
  template <int kShift>
  static void storeOffsets(__m128i indices, uint32_t last, uint32_t* offsets) {
    const __m128i clamped = _mm_min_epu32(indices, _mm_set1_epi32(static_cast<int>(last)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(offsets), _mm_slli_epi32(clamped, kShift));
  }

  // Weight of lane l in every lane: one in-lane shuffle, pshufd (its own destination; shufps
  // would need a copy of the weights first).
  using WeightSplats = F;
  static WeightSplats weightSplats(F weights) { return weights; }
  template <int kLane>
  static F splat(WeightSplats weights) {
    return F{_mm_castsi128_ps(_mm_shuffle_epi32(_mm_castps_si128(weights.v), kLane * 0x55))};
  }

  // Always inlined: out of line, the rows would go through memory twice per block.
  [[gnu::always_inline]] static inline void transposeSquare(F* rows) {
    _MM_TRANSPOSE4_PS(rows[0].v, rows[1].v, rows[2].v, rows[3].v);
  }

  // Strided groups (stage_format.h): rows[w] = the word at base + l * stride + 4 w of lanes l,
  // for the kWords <= kSpanWords words of the group, from one 16-byte load per lane (the caller
  // guarantees all 16 bytes may be read); stored back with one 16-byte store per lane where
  // the caller allows it (kWide).
  static constexpr int kSpanWords = 4;
  template <int kWords>
  static constexpr uint8_t spanBytes() {
    return 16;
  }
  template <int kComponents>
  [[gnu::always_inline]] static inline void loadRows(const char* base, size_t stride, F* rows) {
    staticFor<4>([&](auto l) {
      rows[l].v = _mm_loadu_ps(reinterpret_cast<const float*>(base + l * stride));
    });
    transposeSquare(rows);
  }
  // The inverse, in place: rows[c] = component c of the lanes (the rows past kComponents are
  // padding); writes exactly kComponents floats per lane, or (kWide) spanBytes() bytes per
  // lane in lane order.
  template <int kComponents, bool kWide>
  [[gnu::always_inline]] static inline void storeRows(char* base, size_t stride, F* rows) {
    transposeSquare(rows);
    staticFor<4>([&](auto l) {
      float* to = reinterpret_cast<float*>(base + l * stride);
      if constexpr (kWide) {
        _mm_storeu_ps(to, rows[l].v);
      } else {
        storeFirstFloats<kComponents>(to, rows[l].v);
      }
    });
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
