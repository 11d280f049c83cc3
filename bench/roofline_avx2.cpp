// SPDX-License-Identifier: MIT
// Roofline kernels for AVX2 + FMA (8 lanes).
#include <immintrin.h>

#include "roofline_kernels.h"

namespace vertexpipe::bench::roofline {
namespace avx2 {

struct V {
  using Reg = __m256;
  static constexpr int kLanes = 8;
  static constexpr bool kHasFma = true;
  static Reg load(const float* p) { return _mm256_load_ps(p); }
  static void store(float* p, Reg v) { _mm256_store_ps(p, v); }
  static void stream(float* p, Reg v) { _mm256_stream_ps(p, v); }
  static void fence() { _mm_sfence(); }
  static Reg set1(float x) { return _mm256_set1_ps(x); }
  static Reg orBits(Reg a, Reg b) { return _mm256_or_ps(a, b); }
  static Reg add(Reg a, Reg b) { return _mm256_add_ps(a, b); }
  static Reg mul(Reg a, Reg b) { return _mm256_mul_ps(a, b); }
  static Reg madd(Reg a, Reg b, Reg c) { return _mm256_fmadd_ps(a, b, c); }
  static float horizontalSum(Reg v) {
    __m128 h = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
    h = _mm_add_ps(h, _mm_movehl_ps(h, h));
    return _mm_cvtss_f32(_mm_add_ss(h, _mm_shuffle_ps(h, h, 1)));
  }
};

#include "roofline_body.h"

}  // namespace avx2

MicroKernels kernelsAvx2() {
  return {8,
          "fma",
          avx2::readBody<avx2::V>,
          avx2::triadBody<avx2::V, false>,
          avx2::triadBody<avx2::V, true>,
          avx2::trafficBody<avx2::V>,
          avx2::peakBody<avx2::V>};
}

}  // namespace vertexpipe::bench::roofline
