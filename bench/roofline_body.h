// SPDX-License-Identifier: MIT
// The SIMD roofline kernels, written once against a register wrapper V that each ISA
// translation unit defines in its own namespace before including this file:
//   using Reg; kLanes; kHasFma; load/store/stream(float*) (aligned), set1, add, mul, orBits,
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

// Each step takes 2 * kLanes vertices of every stream, as a kernel's lane groups do (a float
// stream two vectors, a 16-bit one one vector). The loads are folded with a bitwise or (16-bit
// indices read as floats are denormals, which an add might take slowly) into two registers
// (named, not an array indexed at run time, which would live on the stack). What is stored
// does not wait for the loads: stores that did would hold the store queue until the lines
// arrived, which a kernel's stores, each waiting on its own lane group only, do not.
template <class V>
float trafficBody(const void* const* in, const int* in_bytes, int in_count, float* const* out,
                  int out_count, size_t vertices) {
  using R = typename V::Reg;
  constexpr size_t kStep = 2 * V::kLanes;
  R low = V::set1(0), high = V::set1(0);
  for (size_t v = 0; v + kStep <= vertices; v += kStep) {
    for (int k = 0; k < in_count; ++k) {
      const size_t bytes = static_cast<size_t>(in_bytes[k]);
      const float* at = static_cast<const float*>(in[k]) + v * bytes / sizeof(float);
      low = V::orBits(low, V::load(at));
      if (bytes == sizeof(float)) high = V::orBits(high, V::load(at + V::kLanes));
    }
    const R value = V::set1(static_cast<float>(v));
    for (int k = 0; k < out_count; ++k) {
      V::store(out[k] + v, value);
      V::store(out[k] + v + V::kLanes, value);
    }
  }
  return V::horizontalSum(V::orBits(low, high));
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
