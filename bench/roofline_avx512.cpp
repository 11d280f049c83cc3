// SPDX-License-Identifier: MIT
// Roofline kernels for AVX-512F (16 lanes).
#include <immintrin.h>

#include "roofline_kernels.h"

namespace vertexpipe::bench::roofline {
namespace avx512 {

struct V {
  using Reg = __m512;
  static constexpr int kLanes = 16;
  static constexpr bool kHasFma = true;
  static Reg load(const float* p) { return _mm512_load_ps(p); }
  static void store(float* p, Reg v) { _mm512_store_ps(p, v); }
  static void stream(float* p, Reg v) { _mm512_stream_ps(p, v); }
  static void fence() { _mm_sfence(); }
  static Reg set1(float x) { return _mm512_set1_ps(x); }
  static Reg orBits(Reg a, Reg b) {  // AVX-512F has the integer form only
    return _mm512_castsi512_ps(_mm512_or_epi32(_mm512_castps_si512(a), _mm512_castps_si512(b)));
  }
  static Reg add(Reg a, Reg b) { return _mm512_add_ps(a, b); }
  static Reg mul(Reg a, Reg b) { return _mm512_mul_ps(a, b); }
  static Reg madd(Reg a, Reg b, Reg c) { return _mm512_fmadd_ps(a, b, c); }
  // Through memory: GCC 12's _mm512_reduce_add_ps trips -Wuninitialized in its own header.
  static float horizontalSum(Reg v) {
    alignas(64) float lanes[kLanes];
    _mm512_store_ps(lanes, v);
    float sum = 0;
    for (float x : lanes) sum += x;
    return sum;
  }
};

#include "roofline_body.h"

}  // namespace avx512

MicroKernels kernelsAvx512() {
  return {16,
          "fma",
          avx512::readBody<avx512::V>,
          avx512::triadBody<avx512::V, false>,
          avx512::triadBody<avx512::V, true>,
          avx512::trafficBody<avx512::V>,
          avx512::peakBody<avx512::V>};
}

}  // namespace vertexpipe::bench::roofline
