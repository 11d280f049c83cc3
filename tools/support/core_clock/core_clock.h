// SPDX-License-Identifier: MIT
// The core clock of the measuring tools, on machines without performance counters: a chain of
// dependent integer adds, one a cycle on every x86-64 core, timed in the same process just
// before what it is compared with, so that clock drift between cases stays out of the figures.
#pragma once

#include <algorithm>
#include <chrono>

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
