// SPDX-License-Identifier: MIT
// Interleaved rounds: the timing of the sections that compare contenders on one machine state
// (--peer ozz, the engine section). Every contender runs once per round, the order rotated each
// round (A B C, B C A, ...), so drifts of the clock or of other load touch every contender alike
// and each ratio comes from one round; the ratios are then medians of per-round ratios.
#pragma once

#include <cstddef>
#include <functional>
#include <limits>
#include <vector>

#include "timer.h"

namespace vertexpipe::bench {

// At least this many rounds whatever the budget, so that a median exists for 4M-vertex meshes.
inline constexpr size_t kMinRounds = 11;
inline constexpr size_t kMaxRounds = 2001;
// A sample repeats a call until it lasts this long, so small meshes are not timed at the
// clock's resolution (the same floor as the bench's other tables).
inline constexpr double kMinRoundSampleSeconds = 50e-6;

// One contender's work and its times.
struct Timed {
  std::function<void()> run;    // one whole call; leaves its outputs in memory
  size_t calls = 1;             // calls per sample, chosen by runRounds()
  std::vector<double> seconds;  // per call, one entry per round
};

// Times `contenders` in rounds until `budget_seconds` per contender have passed (at least
// kMinRounds, at most kMaxRounds). With `prewarm` each timed sample follows one untimed call of
// the same contender, so its own buffers are the ones in the cache (for cache-resident sizes);
// otherwise samples are timed cold. Returns the number of rounds.
size_t runRounds(const std::vector<Timed*>& contenders, const Clock& clock, double budget_seconds,
                 bool prewarm);

// The q-quantile of `values`, interpolated linearly (q in [0, 1]).
double quantile(std::vector<double> values, double q);

// Per-round speed ratios of one contender over another: median and quartiles.
struct RatioStats {
  double median = std::numeric_limits<double>::quiet_NaN();
  double q1 = std::numeric_limits<double>::quiet_NaN();
  double q3 = std::numeric_limits<double>::quiet_NaN();
};

// How many times faster `a` ran than `b`, round by round (b's time over a's); NaN where either
// has no rounds.
RatioStats roundRatio(const Timed& a, const Timed& b);

}  // namespace vertexpipe::bench
