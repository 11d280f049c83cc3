// SPDX-License-Identifier: MIT
#include "timer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#include <x86intrin.h>
#define VERTEXPIPE_BENCH_X86 1
#endif
#if defined(__linux__)
#include <sched.h>
#include <unistd.h>
#endif

namespace vertexpipe::bench {
namespace {

#if defined(VERTEXPIPE_BENCH_X86)
// Invariant TSC (CPUID 0x80000007 EDX bit 8): constant rate across P-states and C-states.
bool hasInvariantTsc() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (__get_cpuid(0x80000000u, &eax, &ebx, &ecx, &edx) == 0 || eax < 0x80000007u) return false;
  __get_cpuid(0x80000007u, &eax, &ebx, &ecx, &edx);
  return ((edx >> 8) & 1u) != 0;
}

// lfence before rdtsc keeps earlier instructions from drifting past the read, and the one
// after keeps later ones from starting before it.
uint64_t readTsc() {
  _mm_lfence();
  const uint64_t t = __rdtsc();
  _mm_lfence();
  return t;
}
#endif

uint64_t steadyNanoseconds() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::steady_clock::now().time_since_epoch())
                                   .count());
}

}  // namespace

double steadySeconds() { return static_cast<double>(steadyNanoseconds()) * 1e-9; }

void Clock::calibrate(double seconds) {
  use_tsc_ = false;
  ticks_per_second_ = 1e9;
#if defined(VERTEXPIPE_BENCH_X86)
  if (!hasInvariantTsc()) return;
  // Two back-to-back calibrations must agree: a VM that traps rdtsc, or a migration between
  // sockets with unsynchronised counters, shows up as a disagreement.
  double hz[2];
  for (double& h : hz) {
    const uint64_t n0 = steadyNanoseconds();
    const uint64_t t0 = readTsc();
    while (steadyNanoseconds() - n0 < static_cast<uint64_t>(seconds * 0.5e9)) {
    }
    const uint64_t n1 = steadyNanoseconds();
    const uint64_t t1 = readTsc();
    h = static_cast<double>(t1 - t0) / (static_cast<double>(n1 - n0) * 1e-9);
  }
  if (std::fabs(hz[0] - hz[1]) > 0.01 * hz[0] || hz[0] < 1e8) return;
  use_tsc_ = true;
  ticks_per_second_ = 0.5 * (hz[0] + hz[1]);
#else
  (void)seconds;
#endif
}

uint64_t Clock::now() const {
#if defined(VERTEXPIPE_BENCH_X86)
  if (use_tsc_) return readTsc();
#endif
  return steadyNanoseconds();
}

std::string Clock::describe() const {
  char text[64];
  if (use_tsc_)
    std::snprintf(text, sizeof text, "tsc %.3f GHz (measured)", ticks_per_second_ * 1e-9);
  else
    std::snprintf(text, sizeof text, "steady_clock");
  return text;
}

double median(std::vector<double>& values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower =
      *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

Timing measure(const Clock& clock, const std::function<void()>& run, const TimingOptions& options) {
  Timing timing;
  const double start = steadySeconds();

  // Warm-up: page faults, cache and branch-predictor training, frequency ramp. The calls also
  // estimate one run's duration for sizing the samples.
  size_t warm_runs = 0;
  const double warm_budget = 0.1 * options.budget_seconds;
  double one_run = 0.0;
  do {
    const uint64_t t0 = clock.now();
    run();
    one_run = clock.seconds(clock.now() - t0);
    ++warm_runs;
  } while (warm_runs < 2 || (steadySeconds() - start < warm_budget && warm_runs < 1000));

  timing.runs_per_sample = std::max<size_t>(
      1, static_cast<size_t>(std::ceil(options.min_sample_seconds / std::max(one_run, 1e-9))));

  std::vector<double> per_run;
  per_run.reserve(options.max_samples);
  const double timed_start = steadySeconds();
  while (per_run.size() < options.max_samples &&
         (per_run.size() < options.min_samples ||
          steadySeconds() - timed_start < options.budget_seconds)) {
    const uint64_t t0 = clock.now();
    for (size_t r = 0; r < timing.runs_per_sample; ++r) run();
    const uint64_t t1 = clock.now();
    per_run.push_back(clock.seconds(t1 - t0) / static_cast<double>(timing.runs_per_sample));
  }

  timing.samples = per_run.size();
  timing.min = *std::min_element(per_run.begin(), per_run.end());
  timing.max = *std::max_element(per_run.begin(), per_run.end());
  timing.median = median(per_run);
  for (double& v : per_run) v = std::fabs(v - timing.median);
  timing.mad = median(per_run);
  timing.total_seconds = steadySeconds() - start;
  return timing;
}

bool pinThisThread(int cpu) {
#if defined(__linux__)
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return sched_setaffinity(0, sizeof set, &set) == 0;
#else
  (void)cpu;
  return false;
#endif
}

std::vector<int> allowedCpus() {
  std::vector<int> cpus;
#if defined(__linux__)
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0)
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &set)) cpus.push_back(c);
#endif
  if (cpus.empty()) cpus.push_back(0);
  return cpus;
}

std::vector<int> onlineCpus() {
  long n = 0;
#if defined(__linux__)
  n = sysconf(_SC_NPROCESSORS_ONLN);
#endif
  if (n <= 0) n = std::max(1u, std::thread::hardware_concurrency());
  std::vector<int> cpus(static_cast<size_t>(n));
  for (size_t i = 0; i < cpus.size(); ++i) cpus[i] = static_cast<int>(i);
  return cpus;
}

}  // namespace vertexpipe::bench
