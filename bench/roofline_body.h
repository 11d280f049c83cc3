// SPDX-License-Identifier: MIT
// The SIMD roofline kernels, written once against a register wrapper V that each ISA
// translation unit defines in its own namespace before including this file:
//   using Reg; kLanes; kHasFma; load/store/stream(float*) (aligned), set1, add, mul,
//   madd(a, b, c) = a * b + c (only used when kHasFma), horizontalSum, fence (sfence).
// Everything here has internal linkage, so the copies compiled with different flags never
// meet at link time. Array lengths are multiples of 16 * V::kLanes (the caller sizes them).
// Included inside the ISA namespace after roofline_kernels.h (which brings size_t, uint64_t).
#pragma once

namespace {

template <class V>
float readBody(const float* a, size_t n) {
  using R = typename V::Reg;
  R s0 = V::set1(0), s1 = s0, s2 = s0, s3 = s0;
  for (size_t i = 0; i < n; i += 4 * V::kLanes) {
    s0 = V::add(s0, V::load(a + i));
    s1 = V::add(s1, V::load(a + i + V::kLanes));
    s2 = V::add(s2, V::load(a + i + 2 * V::kLanes));
    s3 = V::add(s3, V::load(a + i + 3 * V::kLanes));
  }
  return V::horizontalSum(V::add(V::add(s0, s1), V::add(s2, s3)));
}

template <class V, bool kStreaming>
void triadBody(float* a, const float* b, const float* c, float s, size_t n) {
  const typename V::Reg scale = V::set1(s);
  for (size_t i = 0; i < n; i += V::kLanes) {
    const typename V::Reg r = V::add(V::load(b + i), V::mul(scale, V::load(c + i)));
    if constexpr (kStreaming)
      V::stream(a + i, r);
    else
      V::store(a + i, r);
  }
  if constexpr (kStreaming) V::fence();  // streaming stores are weakly ordered
}

// Twelve independent chains cover a 4-cycle latency on 3 pipes; more would only add spills.
template <class V>
double peakBody(uint64_t rounds, float* seed) {
  using R = typename V::Reg;
  constexpr int kChains = 12;
  const R m = V::set1(seed[0]), add = V::set1(seed[1]);
  R acc[kChains];
  for (int k = 0; k < kChains; ++k) acc[k] = (k % 2 == 0) ? m : add;
  for (uint64_t r = 0; r < rounds; ++r) {
    for (int k = 0; k < kChains; ++k) {
      if constexpr (V::kHasFma)
        acc[k] = V::madd(acc[k], m, add);
      else
        acc[k] = (k % 2 == 0) ? V::mul(acc[k], m) : V::add(acc[k], add);
    }
  }
  R sum = acc[0];
  for (int k = 1; k < kChains; ++k) sum = V::add(sum, acc[k]);
  seed[0] = V::horizontalSum(sum);
  return static_cast<double>(rounds) * kChains * V::kLanes;
}

}  // namespace
