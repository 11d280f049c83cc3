// SPDX-License-Identifier: MIT
// Roofline kernels for SSE4.1 (4 lanes, no FMA: the peak counts multiplies and adds).
#include <immintrin.h>

#include "roofline_kernels.h"

namespace vertexpipe::bench::roofline {
namespace sse41 {

struct V {
  using Reg = __m128;
  static constexpr int kLanes = 4;
  static constexpr bool kHasFma = false;
  static Reg load(const float* p) { return _mm_load_ps(p); }
  static void store(float* p, Reg v) { _mm_store_ps(p, v); }
  static void stream(float* p, Reg v) { _mm_stream_ps(p, v); }
  static void fence() { _mm_sfence(); }
  static Reg set1(float x) { return _mm_set1_ps(x); }
  static Reg orBits(Reg a, Reg b) { return _mm_or_ps(a, b); }
  static Reg add(Reg a, Reg b) { return _mm_add_ps(a, b); }
  static Reg mul(Reg a, Reg b) { return _mm_mul_ps(a, b); }
  static Reg madd(Reg a, Reg b, Reg c) { return _mm_add_ps(_mm_mul_ps(a, b), c); }
  static float horizontalSum(Reg v) {
    const Reg h = _mm_add_ps(v, _mm_movehl_ps(v, v));
    return _mm_cvtss_f32(_mm_add_ss(h, _mm_shuffle_ps(h, h, 1)));
  }
};

#include "roofline_body.h"

}  // namespace sse41

MicroKernels kernelsSse41() {
  return {4,
          "mul|add",
          sse41::readBody<sse41::V>,
          sse41::triadBody<sse41::V, false>,
          sse41::triadBody<sse41::V, true>,
          sse41::trafficBody<sse41::V>,
          sse41::peakBody<sse41::V>};
}

}  // namespace vertexpipe::bench::roofline
