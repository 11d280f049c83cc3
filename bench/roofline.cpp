// SPDX-License-Identifier: MIT
#include "roofline.h"

#include <algorithm>

#include "aligned.h"
#include "roofline_kernels.h"

namespace vertexpipe::bench {
namespace {

bool kernelsFor(Isa isa, roofline::MicroKernels* out) {
  if (!isaSupported(isa)) return false;
  switch (isa) {
    case Isa::kScalar:
      *out = roofline::kernelsScalar();
      return true;
#if defined(VERTEXPIPE_BENCH_X86_KERNELS)
    case Isa::kSse41:
      *out = roofline::kernelsSse41();
      return true;
    case Isa::kAvx2:
      *out = roofline::kernelsAvx2();
      return true;
    case Isa::kAvx512:
      *out = roofline::kernelsAvx512();
      return true;
#endif
    default:
      return false;
  }
}

constexpr Isa kIsas[] = {Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512};

// Best of `passes`: bandwidth tests report the fastest pass, the one least disturbed by
// other processes (STREAM does the same).
template <class Fn>
double bestSeconds(const Clock& clock, int passes, Fn&& fn) {
  double best = 1e30;
  for (int p = 0; p < passes; ++p) {
    const uint64_t t0 = clock.now();
    fn();
    best = std::min(best, clock.seconds(clock.now() - t0));
  }
  return best;
}

}  // namespace

double Roofline::peakFor(Isa isa) const {
  for (const IsaPeak& p : peaks)
    if (p.isa == isa) return p.lane_ops_per_second;
  return 0.0;
}

TrafficFn trafficFor(Isa isa) {
  roofline::MicroKernels k;
  return kernelsFor(isa, &k) ? k.traffic : nullptr;
}

TrafficFn widestTraffic(Isa* isa) {
  *isa = Isa::kScalar;
  TrafficFn widest = trafficFor(Isa::kScalar);
  for (Isa candidate : kIsas) {
    if (TrafficFn f = trafficFor(candidate)) {
      widest = f;
      *isa = candidate;
    }
  }
  return widest;
}

Roofline measureRoofline(const Clock& clock, size_t array_bytes, double peak_seconds) {
  Roofline result;
  roofline::MicroKernels widest = roofline::kernelsScalar();
  for (Isa isa : kIsas) {
    roofline::MicroKernels k;
    if (!kernelsFor(isa, &k)) continue;
    widest = k;
    result.stream_isa = isa;

    IsaPeak peak;
    peak.isa = isa;
    peak.lanes = k.lanes;
    peak.op = k.op;
    float seed[2] = {1.0f, 1e-7f};
    // Size the loop from a short trial so each ISA gets about peak_seconds.
    uint64_t rounds = 1 << 14;
    double seconds = 0, ops = 0;
    for (int attempt = 0; attempt < 20; ++attempt) {
      const uint64_t t0 = clock.now();
      ops = k.peak(rounds, seed);
      seconds = clock.seconds(clock.now() - t0);
      if (seconds >= 0.25 * peak_seconds) break;
      rounds *= 4;
    }
    // Best of three at the final size.
    for (int p = 0; p < 3; ++p) {
      const uint64_t t0 = clock.now();
      ops = k.peak(rounds, seed);
      seconds = std::min(seconds, clock.seconds(clock.now() - t0));
    }
    peak.lane_ops_per_second = ops / seconds;
    result.peaks.push_back(peak);
  }

  const size_t n = std::max<size_t>(array_bytes / sizeof(float) / 1024 * 1024, 1024);
  result.array_bytes = n * sizeof(float);
  AlignedVector<float> a(n, 0.0f), b(n, 1.0f), c(n, 2.0f);
  constexpr int kPasses = 4;
  volatile float sink = 0;
  const double read_s =
      bestSeconds(clock, kPasses, [&] { sink = sink + widest.read(b.data(), n); });
  const double triad_s =
      bestSeconds(clock, kPasses, [&] { widest.triad(a.data(), b.data(), c.data(), 3.0f, n); });
  const double triad_nt_s =
      bestSeconds(clock, kPasses, [&] { widest.triad_nt(a.data(), b.data(), c.data(), 3.0f, n); });
  clobberMemory(a.data());
  const double bytes = static_cast<double>(n) * sizeof(float);
  result.read_bytes_per_second = bytes / read_s;
  result.triad_bytes_per_second = 3 * bytes / triad_s;
  result.triad_nt_bytes_per_second = 3 * bytes / triad_nt_s;
  return result;
}

}  // namespace vertexpipe::bench
