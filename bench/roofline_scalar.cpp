// SPDX-License-Identifier: MIT
// Baseline-ISA roofline kernels. Written with SSE scalar intrinsics (x86-64 baseline) where a
// plain loop would be auto-vectorised and stop measuring one lane.
#include "roofline_kernels.h"

#include <cstring>

#if defined(__x86_64__) || defined(_M_X64)
#include <emmintrin.h>
#endif

namespace vertexpipe::bench::roofline {
namespace scalar {
namespace {

float read(const float* a, size_t n) {
  float s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += a[i];
    s1 += a[i + 1];
    s2 += a[i + 2];
    s3 += a[i + 3];
  }
  for (; i < n; ++i) s0 += a[i];
  return (s0 + s1) + (s2 + s3);
}

void triad(float* a, const float* b, const float* c, float s, size_t n) {
  for (size_t i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
}

float traffic(const void* const* in, const int* in_bytes, int in_count, float* const* out,
              int out_count, size_t vertices) {
  // Words of any type, or-ed as integers (memcpy: a 16-bit stream is not a float array), two
  // vertices a step.
  uint32_t s0 = 0, s1 = 0;
  for (size_t v = 0; v + 2 <= vertices; v += 2) {
    for (int k = 0; k < in_count; ++k) {
      const size_t bytes = 2 * static_cast<size_t>(in_bytes[k]);
      const auto* at =
          static_cast<const unsigned char*>(in[k]) + v * static_cast<size_t>(in_bytes[k]);
      uint32_t w[2] = {};
      std::memcpy(w, at, bytes);
      s0 |= w[0];
      s1 |= w[1];
    }
    for (int k = 0; k < out_count; ++k) out[k][v] = out[k][v + 1] = static_cast<float>(v);
  }
  const uint32_t bits = s0 | s1;
  float read;
  std::memcpy(&read, &bits, sizeof read);
  return read;
}

double peak(uint64_t rounds, float* seed) {
#if defined(__x86_64__) || defined(_M_X64)
  const __m128 m = _mm_set_ss(seed[0]), add = _mm_set_ss(seed[1]);
  __m128 p0 = m, p1 = m, p2 = m, p3 = m, p4 = m, p5 = m;
  __m128 q0 = add, q1 = add, q2 = add, q3 = add, q4 = add, q5 = add;
  for (uint64_t r = 0; r < rounds; ++r) {
    p0 = _mm_mul_ss(p0, m);
    q0 = _mm_add_ss(q0, add);
    p1 = _mm_mul_ss(p1, m);
    q1 = _mm_add_ss(q1, add);
    p2 = _mm_mul_ss(p2, m);
    q2 = _mm_add_ss(q2, add);
    p3 = _mm_mul_ss(p3, m);
    q3 = _mm_add_ss(q3, add);
    p4 = _mm_mul_ss(p4, m);
    q4 = _mm_add_ss(q4, add);
    p5 = _mm_mul_ss(p5, m);
    q5 = _mm_add_ss(q5, add);
  }
  const __m128 sum = _mm_add_ss(
      _mm_add_ss(_mm_add_ss(_mm_add_ss(p0, p1), _mm_add_ss(p2, p3)), _mm_add_ss(p4, p5)),
      _mm_add_ss(_mm_add_ss(_mm_add_ss(q0, q1), _mm_add_ss(q2, q3)), _mm_add_ss(q4, q5)));
  seed[0] = _mm_cvtss_f32(sum);
  return static_cast<double>(rounds) * 12.0;
#else
  float p[6], q[6];
  for (int k = 0; k < 6; ++k) p[k] = seed[0], q[k] = seed[1];
  for (uint64_t r = 0; r < rounds; ++r)
    for (int k = 0; k < 6; ++k) p[k] *= seed[0], q[k] += seed[1];
  float sum = 0;
  for (int k = 0; k < 6; ++k) sum += p[k] + q[k];
  seed[0] = sum;
  return static_cast<double>(rounds) * 12.0;
#endif
}

}  // namespace
}  // namespace scalar

// Without SIMD there is no streaming store; the ordinary triad stands in for it.
MicroKernels kernelsScalar() {
  return {1, "mul|add", scalar::read, scalar::triad, scalar::triad, scalar::traffic, scalar::peak};
}

}  // namespace vertexpipe::bench::roofline
