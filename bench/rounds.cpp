// SPDX-License-Identifier: MIT
#include "rounds.h"

#include <algorithm>
#include <cmath>

namespace vertexpipe::bench {

size_t runRounds(const std::vector<Timed*>& contenders, const Clock& clock, double budget_seconds,
                 bool prewarm) {
  for (Timed* c : contenders) {
    c->run();
    const uint64_t t0 = clock.now();
    c->run();
    const double one = clock.seconds(clock.now() - t0);
    c->calls = std::max<size_t>(
        1, static_cast<size_t>(std::ceil(kMinRoundSampleSeconds / std::max(one, 1e-9))));
  }
  const double start = steadySeconds();
  const double total = budget_seconds * static_cast<double>(contenders.size());
  size_t r = 0;
  for (; r < kMaxRounds && (r < kMinRounds || steadySeconds() - start < total); ++r) {
    for (size_t q = 0; q < contenders.size(); ++q) {
      Timed& c = *contenders[(q + r) % contenders.size()];
      if (prewarm) c.run();
      const uint64_t t0 = clock.now();
      for (size_t i = 0; i < c.calls; ++i) c.run();
      const uint64_t t1 = clock.now();
      c.seconds.push_back(clock.seconds(t1 - t0) / static_cast<double>(c.calls));
    }
  }
  return r;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const double x = q * static_cast<double>(values.size() - 1);
  const size_t i = static_cast<size_t>(x);
  if (i + 1 >= values.size()) return values.back();
  return values[i] + (x - static_cast<double>(i)) * (values[i + 1] - values[i]);
}

RatioStats roundRatio(const Timed& a, const Timed& b) {
  if (a.seconds.empty() || a.seconds.size() != b.seconds.size()) return {};
  std::vector<double> r(a.seconds.size());
  for (size_t i = 0; i < r.size(); ++i) r[i] = b.seconds[i] / a.seconds[i];
  return {quantile(r, 0.5), quantile(r, 0.25), quantile(r, 0.75)};
}

}  // namespace vertexpipe::bench
