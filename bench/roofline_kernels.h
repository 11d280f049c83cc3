// SPDX-License-Identifier: MIT
// The roofline micro-kernels, one set per ISA, each compiled in its own translation unit with
// that ISA's flags (roofline_<isa>.cpp) and called only after vertexpipe::isaSupported() said
// yes. Plain declarations only: nothing inline here may be emitted with wide instructions.
#pragma once

#include <cstddef>
#include <cstdint>

namespace vertexpipe::bench::roofline {

struct MicroKernels {
  int lanes;       // floats per register
  const char* op;  // what one peak "operation" is: "fma" or "mul|add"
  // Sum of a[0, n): streams the array in; returned so the loads cannot be dropped.
  float (*read)(const float* a, size_t n);
  // a[i] = b[i] + s * c[i] with ordinary stores.
  void (*triad)(float* a, const float* b, const float* c, float s, size_t n);
  // The same with non-temporal (streaming) stores; `a` must be 64-byte aligned.
  void (*triad_nt)(float* a, const float* b, const float* c, float s, size_t n);
  // A vertex pass's memory traffic and nothing else: `in_count` input arrays, input k read at
  // in_bytes[k] bytes a vertex (4: a float, 2: a 16-bit index), and `out_count` float arrays
  // written, all advancing together a few vertices at a time as a kernel's streams do (the
  // last vertices % (2 * lanes) are left out). Arrays 64-byte aligned. Returns the bits of
  // what was read or-ed together, so that the loads cannot be dropped.
  float (*traffic)(const void* const* in, const int* in_bytes, int in_count, float* const* out,
                   int out_count, size_t vertices);
  // `rounds` rounds of independent multiply-adds (or, without FMA, as many multiplies as
  // adds) on enough accumulators to cover the latency; returns the lane operations done.
  // `seed` holds 2 floats (multiplier, addend) the compiler cannot see, and receives the
  // accumulators' sum so nothing is dead.
  double (*peak)(uint64_t rounds, float* seed);
};

MicroKernels kernelsScalar();
MicroKernels kernelsSse41();
MicroKernels kernelsAvx2();
MicroKernels kernelsAvx512();

}  // namespace vertexpipe::bench::roofline
