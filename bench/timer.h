// SPDX-License-Identifier: MIT
// The bench's clocks and its measurement loop. No benchmark library: steady_clock everywhere,
// plus the time-stamp counter (rdtsc, frequency measured against steady_clock at start-up)
// where the CPU has an invariant one, because it reads in nanoseconds rather than tens of them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace vertexpipe::bench {

// The clock the measurements use. Call calibrate() once before measuring.
class Clock {
 public:
  // Measures the TSC frequency against steady_clock over `seconds` (the TSC is used only if
  // the CPU reports an invariant TSC and the two clocks agree); otherwise steady_clock alone.
  void calibrate(double seconds = 0.05);
  // Ticks of the chosen clock (TSC cycles or steady_clock nanoseconds).
  uint64_t now() const;
  double seconds(uint64_t ticks) const { return static_cast<double>(ticks) / ticks_per_second_; }

  bool usesTsc() const { return use_tsc_; }
  double tscHz() const { return use_tsc_ ? ticks_per_second_ : 0.0; }
  std::string describe() const;  // "tsc 2.10 GHz (measured)" or "steady_clock"

 private:
  bool use_tsc_ = false;
  double ticks_per_second_ = 1e9;
};

double steadySeconds();  // steady_clock, in seconds since an arbitrary origin

// Robust statistics of the per-run times of one case, in seconds per run.
struct Timing {
  double median = 0, mad = 0, min = 0, max = 0;  // mad: median absolute deviation
  size_t samples = 0;                            // timed samples
  size_t runs_per_sample = 0;                    // calls of the function inside one sample
  double total_seconds = 0;                      // wall time spent, warm-up included
};

struct TimingOptions {
  double budget_seconds = 0.25;  // timed samples stop once this much time is spent...
  size_t min_samples = 7;        // ...and at least this many were taken
  size_t max_samples = 2000;
  // Each sample repeats the call until it lasts this long, so that a small mesh is not timed
  // in the clock's own resolution.
  double min_sample_seconds = 50e-6;
};

// Warms up (at least two calls and about a tenth of the budget), then takes samples of
// `runs_per_sample` back-to-back calls until the budget is spent. `run` must do the whole
// work of one call and leave its outputs in memory (the caller checks them afterwards).
Timing measure(const Clock& clock, const std::function<void()>& run, const TimingOptions& options);

// Median and median absolute deviation of `values` (reordered).
double median(std::vector<double>& values);

// Pins the calling thread to `cpu`. Returns false where the OS refuses or has no such call.
bool pinThisThread(int cpu);
// The CPUs this process may run on (sched_getaffinity), ascending; {0} where unknown.
std::vector<int> allowedCpus();
// Every online CPU, ascending.
std::vector<int> onlineCpus();

// Tells the compiler that `p`'s memory is read and written here, so stores into it are kept.
inline void clobberMemory(const void* p) { asm volatile("" : : "r"(p) : "memory"); }

}  // namespace vertexpipe::bench
