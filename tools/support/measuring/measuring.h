// SPDX-License-Identifier: MIT
// What the measuring tools (blend_floor, format_floor) share, for machines without performance
// counters: the core clock, a chain of dependent integer adds (one a cycle on every x86-64 core)
// timed in the same process just before what it is compared with, so that clock drift between
// cases stays out of the figures; best-of timing; and the regions their measured AVX2 and SSE4.1
// code is compiled in, whatever the build's flags (main() checks the CPU before calling any of
// it).
#pragma once

#include <algorithm>
#include <chrono>

#if defined(__clang__)
#define VERTEXPIPE_MEASURED_AVX2_BEGIN \
  _Pragma("clang attribute push(__attribute__((target(\"avx2,fma\"))), apply_to = function)")
#define VERTEXPIPE_MEASURED_AVX2_END _Pragma("clang attribute pop")
#define VERTEXPIPE_MEASURED_SSE41_BEGIN \
  _Pragma("clang attribute push(__attribute__((target(\"sse4.1\"))), apply_to = function)")
#define VERTEXPIPE_MEASURED_SSE41_END _Pragma("clang attribute pop")
#else
#define VERTEXPIPE_MEASURED_AVX2_BEGIN \
  _Pragma("GCC push_options") _Pragma("GCC target(\"avx2,fma\")")
#define VERTEXPIPE_MEASURED_AVX2_END _Pragma("GCC pop_options")
#define VERTEXPIPE_MEASURED_SSE41_BEGIN \
  _Pragma("GCC push_options") _Pragma("GCC target(\"sse4.1\")")
#define VERTEXPIPE_MEASURED_SSE41_END _Pragma("GCC pop_options")
#endif

namespace vertexpipe::tools {

// Seconds one core cycle takes now (100 million dependent adds). x86-64 with GCC or Clang.
inline double coreCycleSeconds() {
  constexpr long kAdds = 100'000'000;
  long x = 0;
  const auto start = std::chrono::steady_clock::now();
  for (long i = 0; i < kAdds / 4; ++i)
    __asm__ volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0" : "+r"(x));
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / kAdds;
}

// Cycles per vertex of f() over `vertices` vertices: the best of `calls` calls against the clock
// measured just before them.
template <class F>
double cyclesPerVertex(F&& f, long vertices, int calls = 2000) {
  const double cycle = coreCycleSeconds();
  double best = 1e30;
  for (int call = 0; call < calls; ++call) {
    const auto start = std::chrono::steady_clock::now();
    f();
    best = std::min(
        best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return best / cycle / static_cast<double>(vertices);
}

}  // namespace vertexpipe::tools
