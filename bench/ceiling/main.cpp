// SPDX-License-Identifier: MIT
// Times one blend read pattern written by blend_mix.py (README.md): cycles per block of
// vertices, the clock measured before each run with a chain of dependent integer adds (one
// per cycle), so a host that changes its frequency between runs does not skew the figure.
// Prints the best of 21 runs: a ceiling, the least disturbed run.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

extern "C" void blend_mix(long iterations, const uint32_t* offsets, const float* weights,
                          const float* palette);

namespace {

double seconds() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

// Cycles per second: 4 dependent adds per iteration, one cycle each.
double cyclesPerSecond() {
  constexpr long kAdds = 200'000'000;
  long counter = kAdds, value = 0;
  const double start = seconds();
  asm volatile(
      "1:\n\t"
      "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
      "sub $4, %1\n\tjnz 1b"
      : "+r"(value), "+r"(counter));
  return kAdds / (seconds() - start);
}

}  // namespace

int main() {
  // 64 bones, records 32 floats (128 bytes) apart as in the kernels' palette; every lane and
  // influence reads a different bone, all in L1.
  alignas(64) static uint32_t offsets[4 * 16];
  alignas(64) static float weights[4 * 16];
  alignas(64) static float palette[64 * 32];
  for (float& x : palette) x = 1e-3f;
  for (int i = 0; i < 4 * 16; ++i) {
    offsets[i] = 32 * ((i * 37) % 64);
    weights[i] = 1e-3f;
  }
  constexpr long kIterations = 1'000'000;
  double best = 1e30;
  for (int run = 0; run < 21; ++run) {
    const double clock = cyclesPerSecond();
    const double start = seconds();
    blend_mix(kIterations, offsets, weights, palette);
    const double cycles = (seconds() - start) * clock / kIterations;
    if (cycles < best) best = cycles;
  }
  std::printf("%.1f\n", best);
  return 0;
}
