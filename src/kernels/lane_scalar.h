// SPDX-License-Identifier: MIT
// The 1-lane type: portable C++ only. It is the whole kernel of the VERTEXPIPE_SCALAR_ONLY build
// and the baseline against which the SIMD lanes are checked bit for bit in deterministic mode,
// so every operation below is written to match the SIMD instructions lane by lane:
//   max(a, b)      = a > b ? a : b              (maxps: the second operand when either is NaN)
//   min(a, b)      = a < b ? a : b              (minps: the second operand when either is NaN)
//   select(m,a,b)  = m ? a : b
//   madd<fma>(a,b,c) = a * b + c, one rounding when fma and the ISA has FMA (never here)
//   rsqrtEstimate  = 1 / sqrt(x)                (the scalar lane has no estimate instruction)
//   exponentScale(m) = 2^(127 - E) for the biased exponent E of m >= 0, clamped to >= 2^-126
// Every lane header defines the same names in its own namespace vertexpipe::kernels::<isa>,
// selected by VERTEXPIPE_KERNEL_NAMESPACE, so no inline function is shared across ISA flags.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include <cmath>

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

struct Lane {
  static constexpr int kWidth = 1;
  // The skinning transform's scheduling choices, measured per ISA: see "Scheduling choices"
  // in stage_transform.h.
  static constexpr bool reloadsRowInputs(bool /*normal*/, bool /*wide_record*/, bool /*tangent*/) {
    return false;
  }
  static constexpr bool kOffsetsAhead = true;
  static constexpr bool kRowsByInput = false;
  static constexpr bool kPairedOffsets = false;
  static constexpr bool kOffsetsByPointer = false;
  static constexpr bool kHasFma = false;
  // Record chunks blended per pass (stage_transform.h): every chunk in one pass: the compiler keeps
  // one lane's offsets and weights in registers.
  static constexpr int kChunksPerPass = 32;
  static constexpr bool kHalfVectors = false;  // no half-width type (stage_transform.h)

  struct F {
    float v;
  };
  using Mask = bool;

  static F set1(float x) { return F{x}; }
  static F zero() { return F{0.0f}; }
  static F load(const float* p) { return F{*p}; }
  static void store(float* p, F x) { *p = x.v; }

  static F add(F a, F b) { return F{a.v + b.v}; }
  static F sub(F a, F b) { return F{a.v - b.v}; }
  static F mul(F a, F b) { return F{a.v * b.v}; }
  static F div(F a, F b) { return F{a.v / b.v}; }
  template <bool kFused>
  static F madd(F a, F b, F c) {
    return F{a.v * b.v + c.v};
  }
  template <bool kFused>
  static F nmadd(F a, F b, F c) {  // c - a * b
    return F{c.v - a.v * b.v};
  }
  static F sqrt(F a) { return F{std::sqrt(a.v)}; }
  static F rsqrtEstimate(F a) { return F{1.0f / std::sqrt(a.v)}; }
  static F abs(F a) { return F{std::fabs(a.v)}; }
  static F max(F a, F b) { return a.v > b.v ? a : b; }
  static F min(F a, F b) { return a.v < b.v ? a : b; }
  static Mask equal(F a, F b) { return a.v == b.v; }
  static Mask less(F a, F b) { return a.v < b.v; }
  static F negate(F a) { return F{-a.v}; }  // the sign bit flipped (IEEE negate), NaN too
  static F select(Mask m, F a, F b) { return m ? a : b; }

  static F exponentScale(F m) {
    uint32_t bits;
    std::memcpy(&bits, &m.v, sizeof bits);
    int32_t scale_exponent = 254 - static_cast<int32_t>((bits >> 23) & 0xFFu);
    if (scale_exponent < 1) scale_exponent = 1;
    const uint32_t scale_bits = static_cast<uint32_t>(scale_exponent) << 23;
    float scale;
    std::memcpy(&scale, &scale_bits, sizeof scale);
    return F{scale};
  }

  // Bone indices -> record byte offsets (stage_transform.h): min(index, last) << kShift. Weights
  // need no splat with one lane.
  template <int kShift, class Index>
  static void recordOffsets(const Index* indices, uint32_t last, uint32_t* offsets) {
    const uint32_t index = indices[0];
    offsets[0] = (index < last ? index : last) << kShift;
  }
  // The same from four 8-bit indices side by side in the vertex (glTF's JOINTS_0), unpacked as
  // one 32-bit word: its byte `byte` (0..3), in memory order.
  template <int kShift>
  static void recordOffsets(const uint8_t* words, int byte, uint32_t last, uint32_t* offsets) {
    recordOffsets<kShift>(words + byte, last, offsets);
  }

  using WeightSplats = F;
  static WeightSplats weightSplats(F weights) { return weights; }
  template <int kLane>
  static F splat(WeightSplats weights) {
    return weights;
  }

  // rows[l] holds kWidth consecutive floats of lane l's record; afterwards rows[c] holds
  // component c of every lane. One lane: nothing to move.
  static void transposeSquare(F* /*rows*/) {}

  // Strided groups (stage_format.h): one lane, so only the group's own words are loaded and
  // stored.
  static constexpr int kSpanWords = 4;
  template <int kWords>
  static constexpr uint8_t spanBytes() {
    return 4 * kWords;
  }
  template <int kComponents>
  static void loadRows(const char* base, size_t /*stride*/, F* rows) {
    for (int c = 0; c < kComponents; ++c) std::memcpy(&rows[c].v, base + 4 * c, sizeof(float));
  }
  template <int kComponents, bool kWide>
  static void storeRows(char* base, size_t /*stride*/, const F* components) {
    for (int c = 0; c < kComponents; ++c)
      std::memcpy(base + 4 * c, &components[c].v, sizeof(float));
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
