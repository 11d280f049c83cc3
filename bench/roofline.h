// SPDX-License-Identifier: MIT
// This machine's limits, measured at start-up: streaming bandwidth from memory (read, and the
// STREAM triad with ordinary and with non-temporal stores) and the peak multiply-add rate of
// one core for each ISA. The kernels' "% of roofline" columns divide by these.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "timer.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::bench {

struct IsaPeak {
  Isa isa = Isa::kScalar;
  int lanes = 1;
  std::string op;                  // "fma" or "mul|add": what one operation is
  double lane_ops_per_second = 0;  // one core: instructions per second times lanes
};

struct Roofline {
  // Bytes per second, STREAM convention: the triad moves 12 bytes per element (two reads, one
  // write; the write-allocate read of ordinary stores is not counted).
  double read_bytes_per_second = 0;
  double triad_bytes_per_second = 0;
  double triad_nt_bytes_per_second = 0;
  size_t array_bytes = 0;  // size of each array streamed
  Isa stream_isa = Isa::kScalar;
  std::vector<IsaPeak> peaks;

  // Peak lane operations per second of one core running `isa` (0 if not measured).
  double peakFor(Isa isa) const;
};

// Streams arrays of `array_bytes` (make it several times the last-level cache) with the widest
// supported ISA, best of a few passes, and runs each ISA's peak loop for about `peak_seconds`.
Roofline measureRoofline(const Clock& clock, size_t array_bytes, double peak_seconds = 0.02);

// A vertex pass's memory traffic alone, roofline_kernels.h's MicroKernels::traffic: the inputs
// read (in_bytes[k] bytes a vertex each) and the float outputs written, all advancing together.
using TrafficFn = float (*)(const void* const* in, const int* in_bytes, int in_count,
                            float* const* out, int out_count, size_t vertices);
// The traffic pass of `isa` (null where this CPU or build does not run it), and that of the
// widest ISA it runs, that ISA in *isa.
TrafficFn trafficFor(Isa isa);
TrafficFn widestTraffic(Isa* isa);

}  // namespace vertexpipe::bench
