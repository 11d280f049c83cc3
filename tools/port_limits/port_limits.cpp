// SPDX-License-Identifier: MIT
// vertexpipe-port-limits: how many of each instruction the blend uses one core retires per
// cycle, measured, for the machines that have no performance counters.
//
// Each case is a loop whose body is a fixed list of independent instructions (no result feeds
// another within a few iterations), repeated long enough to time; its throughput is the
// instructions per cycle that the core sustains. The cycle is measured in the same process by
// a chain of dependent integer adds (one per cycle on every x86-64 core), right before each
// case, so that clock drift between cases does not enter the figures. The figures are bounds
// for a kernel's steady-state loop when combined with its instruction counts
// (tools/kernel_counts/kernel_counts.py): docs/benchmark.md, "Load slots".
//
// x86-64 with GCC or Clang only (inline assembly in AT&T syntax); cases for AVX2 and AVX-512
// run only where the CPU has them and are reported as not run otherwise.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#if !defined(__x86_64__) || !(defined(__GNUC__) || defined(__clang__))
int main() {
  std::fprintf(stderr, "vertexpipe-port-limits: x86-64 with GCC or Clang only\n");
  return 2;
}
#else

namespace {

constexpr long kIterations = 50'000'000;
alignas(64) float g_buffer[1024];

// The loop around a body; `body` must only write registers the clobber list names. `prologue`
// runs once before it (the loop runs no FP code of its own, so what it sets stays set).
#define VP_TIMED_LOOP_AFTER(prologue, body)                                                       \
  [] {                                                                                            \
    __asm__ volatile(prologue ::: "xmm8", "xmm9", "xmm10");                                       \
    const auto start = std::chrono::steady_clock::now();                                          \
    for (long i = 0; i < kIterations; ++i) {                                                      \
      __asm__ volatile(body::"r"(g_buffer)                                                        \
                       : "rax", "rbx", "rcx", "rdx", "rsi", "rdi", "r8", "r9", "xmm0", "xmm1",    \
                         "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9", "xmm10", \
                         "xmm11", "xmm12", "xmm13", "xmm14", "xmm15", "memory");                  \
    }                                                                                             \
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() /      \
           kIterations;                                                                           \
  }
#define VP_TIMED_LOOP(body) VP_TIMED_LOOP_AFTER("", body)
// Multiply-adds of zeros: no denormal or NaN operand slows them.
#define VP_TIMED_FMA_LOOP(body) \
  VP_TIMED_LOOP_AFTER("vxorps %%xmm8, %%xmm8, %%xmm8\n vxorps %%xmm9, %%xmm9, %%xmm9\n", body)

// The same for SSE arithmetic (two-operand: each accumulator is its own destination), with
// SSE's xorps, which every x86-64 core runs.
#define VP_TIMED_SSE_LOOP(body) \
  VP_TIMED_LOOP_AFTER("xorps %%xmm8, %%xmm8\n xorps %%xmm9, %%xmm9\n", body)

#define VP_REPEAT4(x) x x x x
#define VP_REPEAT8(x) VP_REPEAT4(x) VP_REPEAT4(x)

struct Case {
  const char* isa;  // "x86-64", "avx2" or "avx512f": the feature the case needs
  const char* name;
  int instructions;     // in the body
  double (*seconds)();  // per iteration of the body
};

// Eight dependent adds: eight cycles per iteration.
double cycleSeconds() {
  return VP_TIMED_LOOP("add $1, %%rax\n" VP_REPEAT8("add $1, %%rax\n"))() / 9.0;
}

#define V8(op)                                                                                  \
  op " 0(%0), %%ymm0\n" op " 32(%0), %%ymm1\n" op " 64(%0), %%ymm2\n" op " 96(%0), %%ymm3\n" op \
     " 128(%0), %%ymm4\n" op " 160(%0), %%ymm5\n" op " 192(%0), %%ymm6\n" op " 224(%0), %%ymm7\n"
#define R8                                                                       \
  "mov 0(%0), %%eax\n mov 4(%0), %%ebx\n mov 8(%0), %%ecx\n mov 12(%0), %%edx\n" \
  "mov 16(%0), %%esi\n mov 20(%0), %%edi\n mov 24(%0), %%r8d\n mov 28(%0), %%r9d\n"
#define X8(op)                                                                                  \
  op " 0(%0), %%xmm0\n" op " 32(%0), %%xmm1\n" op " 64(%0), %%xmm2\n" op " 96(%0), %%xmm3\n" op \
     " 128(%0), %%xmm4\n" op " 160(%0), %%xmm5\n" op " 192(%0), %%xmm6\n" op " 224(%0), %%xmm7\n"
#define YREG8(op)                                                                    \
  op ", %%ymm0\n" op ", %%ymm1\n" op ", %%ymm2\n" op ", %%ymm3\n" op ", %%ymm4\n" op \
     ", %%ymm5\n" op ", %%ymm6\n" op ", %%ymm7\n"
#define ZREG8(op)                                                                    \
  op ", %%zmm0\n" op ", %%zmm1\n" op ", %%zmm2\n" op ", %%zmm3\n" op ", %%zmm4\n" op \
     ", %%zmm5\n" op ", %%zmm6\n" op ", %%zmm7\n"
#define Z8(op)                                                                                    \
  op " 0(%0), %%zmm0\n" op " 64(%0), %%zmm1\n" op " 128(%0), %%zmm2\n" op " 192(%0), %%zmm3\n" op \
     " 256(%0), %%zmm4\n" op " 320(%0), %%zmm5\n" op " 384(%0), %%zmm6\n" op " 448(%0), %%zmm7\n"
// SSE4.1's blend without FMA: multiplies into xmm0..7 and adds into xmm10..15 (each its own
// chain of one operation an iteration), shuffles from xmm9 (no chain).
#define XMUL8                                                                                   \
  "mulps %%xmm8, %%xmm0\n mulps %%xmm8, %%xmm1\n mulps %%xmm8, %%xmm2\n mulps %%xmm8, %%xmm3\n" \
  "mulps %%xmm8, %%xmm4\n mulps %%xmm8, %%xmm5\n mulps %%xmm8, %%xmm6\n mulps %%xmm8, %%xmm7\n"
#define XADD6                                                               \
  "addps %%xmm9, %%xmm10\n addps %%xmm9, %%xmm11\n addps %%xmm9, %%xmm12\n" \
  "addps %%xmm9, %%xmm13\n addps %%xmm9, %%xmm14\n addps %%xmm9, %%xmm15\n"
#define XPSHUFD5                                                  \
  "pshufd $0x55, %%xmm9, %%xmm0\n pshufd $0x55, %%xmm9, %%xmm1\n" \
  "pshufd $0x55, %%xmm9, %%xmm2\n pshufd $0x55, %%xmm9, %%xmm3\n pshufd $0x55, %%xmm9, %%xmm4\n"

// Eight accumulators, one multiply-add each per iteration: a chain of one multiply-add per
// accumulator and iteration, so latencies up to 8 / throughput cycles stay hidden.
#define YFMA8 YREG8("vfmadd231ps %%ymm8, %%ymm9")
#define ZFMA8 ZREG8("vfmadd231ps %%zmm8, %%zmm9")

const Case kCases[] = {
    {"x86-64", "32-bit integer loads", 8, VP_TIMED_LOOP(R8)},
    {"x86-64", "128-bit vector loads (movups)", 8, VP_TIMED_LOOP(X8("movups"))},
    {"x86-64", "128-bit loads + 32-bit loads, 8 + 8", 16, VP_TIMED_LOOP(X8("movups") R8)},
    {"x86-64", "mulps xmm", 8, VP_TIMED_SSE_LOOP(XMUL8)},
    {"x86-64", "addps xmm", 6, VP_TIMED_SSE_LOOP(XADD6)},
    {"x86-64", "pshufd xmm (in-lane shuffle)", 10, VP_TIMED_SSE_LOOP(XPSHUFD5 XPSHUFD5)},
    {"x86-64", "mulps + addps, 8 + 6", 14, VP_TIMED_SSE_LOOP(XMUL8 XADD6)},
    {"x86-64", "mulps + addps + pshufd, 8 + 6 + 5 (SSE4.1 blend)", 19,
     VP_TIMED_SSE_LOOP(XMUL8 XADD6 XPSHUFD5)},
    {"avx2", "256-bit vector loads", 8, VP_TIMED_LOOP(V8("vmovups"))},
    {"avx2", "256-bit loads + 32-bit loads, 8 + 8", 16, VP_TIMED_LOOP(V8("vmovups") R8)},
    {"avx2", "256-bit loads + 32-bit loads, 8 + 16", 24, VP_TIMED_LOOP(V8("vmovups") R8 R8)},
    {"avx2", "vbroadcastss ymm, m32", 8, VP_TIMED_LOOP(V8("vbroadcastss"))},
    {"avx2", "vinsertf128 ymm, m128 (a load and a shuffle)", 8,
     VP_TIMED_LOOP(YREG8("vinsertf128 $1, 0(%0), %%ymm9"))},
    {"avx2", "vpermilps ymm, imm (in-lane shuffle)", 16,
     VP_TIMED_LOOP(YREG8("vpermilps $0x55, %%ymm9") YREG8("vpermilps $0xaa, %%ymm10"))},
    {"avx2", "vunpcklps ymm (in-lane shuffle)", 16,
     VP_TIMED_LOOP(YREG8("vunpcklps %%ymm9, %%ymm10") YREG8("vunpckhps %%ymm9, %%ymm10"))},
    {"avx2", "vperm2f128 ymm (cross-lane shuffle)", 8,
     VP_TIMED_LOOP(YREG8("vperm2f128 $0x20, %%ymm9, %%ymm10"))},
    {"avx2", "vfmadd231ps ymm", 8, VP_TIMED_FMA_LOOP(YFMA8)},
    {"avx2", "vfmadd231ps ymm + vpermilps ymm, 8 + 8", 16,
     VP_TIMED_FMA_LOOP(YFMA8
                       "vpermilps $0x55, %%ymm9, %%ymm12\n vpermilps $0x55, %%ymm9, %%ymm13\n"
                       "vpermilps $0x55, %%ymm9, %%ymm14\n vpermilps $0x55, %%ymm9, %%ymm15\n"
                       "vpermilps $0x55, %%ymm9, %%ymm12\n vpermilps $0x55, %%ymm9, %%ymm13\n"
                       "vpermilps $0x55, %%ymm9, %%ymm14\n vpermilps $0x55, %%ymm9, %%ymm15\n")},
    {"avx2", "vfmadd231ps ymm, m256", 8,
     VP_TIMED_FMA_LOOP(
         "vfmadd231ps 0(%0), %%ymm9, %%ymm0\n vfmadd231ps 32(%0), %%ymm9, %%ymm1\n"
         "vfmadd231ps 64(%0), %%ymm9, %%ymm2\n vfmadd231ps 96(%0), %%ymm9, %%ymm3\n"
         "vfmadd231ps 128(%0), %%ymm9, %%ymm4\n vfmadd231ps 160(%0), %%ymm9, %%ymm5\n"
         "vfmadd231ps 192(%0), %%ymm9, %%ymm6\n vfmadd231ps 224(%0), %%ymm9, %%ymm7\n")},
    {"avx512f", "512-bit vector loads", 8, VP_TIMED_LOOP(Z8("vmovups"))},
    {"avx512f", "512-bit loads + 32-bit loads, 8 + 8", 16, VP_TIMED_LOOP(Z8("vmovups") R8)},
    {"avx512f", "vpermilps zmm, imm (in-lane shuffle)", 16,
     VP_TIMED_LOOP(ZREG8("vpermilps $0x55, %%zmm9") ZREG8("vpermilps $0xaa, %%zmm10"))},
    {"avx512f", "vshuff32x4 zmm (cross-lane shuffle)", 8,
     VP_TIMED_LOOP(ZREG8("vshuff32x4 $0x44, %%zmm9, %%zmm10"))},
    {"avx512f", "vfmadd231ps zmm", 8, VP_TIMED_FMA_LOOP(ZFMA8)},
    {"avx512f", "vfmadd231ps zmm + vshuff32x4 zmm, 8 + 4", 12,
     VP_TIMED_FMA_LOOP(ZFMA8 "vshuff32x4 $0x44, %%zmm9, %%zmm10, %%zmm12\n"
                             "vshuff32x4 $0x44, %%zmm9, %%zmm10, %%zmm13\n"
                             "vshuff32x4 $0x44, %%zmm9, %%zmm10, %%zmm14\n"
                             "vshuff32x4 $0x44, %%zmm9, %%zmm10, %%zmm15\n")},
};

bool supported(const char* isa) {
  const std::string name = isa;
  if (name == "x86-64") return true;
  if (name == "avx2") return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return __builtin_cpu_supports("avx512f");
}

}  // namespace

int main() {
  __builtin_cpu_init();
  std::printf("%-48s %10s %10s\n", "instructions (independent)", "per cycle", "GHz");
  int not_run = 0;
  for (const Case& c : kCases) {
    if (!supported(c.isa)) {
      std::printf("%-48s %10s   NOT RUN: this CPU has no %s\n", c.name, "-", c.isa);
      ++not_run;
      continue;
    }
    const double cycle = cycleSeconds();
    const double per_cycle = c.instructions * cycle / c.seconds();
    std::printf("%-48s %10.2f %10.2f\n", c.name, per_cycle, 1e-9 / cycle);
  }
  if (not_run > 0) std::printf("%d cases not run on this CPU\n", not_run);
  return 0;
}

#endif
