// SPDX-License-Identifier: MIT
// `vertexpipe-bench --peer ozz`: vertexpipe against ozz-animation's SkinningJob on the same data,
// in the same process, in interleaved rounds (docs/benchmark.md, "--peer ozz"). Built only with
// -DVERTEXPIPE_BENCH_OZZ=ON (bench/peer_ozz.cmake).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cases.h"

namespace vertexpipe::bench {

struct OzzPeerOptions {
  std::vector<size_t> sizes;  // vertex counts; empty: 4096 (L2), 100000 and 4000000
  // vertexpipe ISAs to compare; empty: sse4.1, avx2 and avx512, those this CPU or build lacks
  // reported as NOT RUN.
  std::vector<Isa> isas;
  uint32_t bones = 64;
  double budget = 0.2;  // seconds of interleaved rounds per contender and case (at least 11 rounds)
};

// Runs every case at every size and prints the tables and a summary of the ratios. Returns the
// process exit status: 0, or 1 if a contender failed or vertexpipe and ozz disagree.
int runOzzPeer(const Context& context, const OzzPeerOptions& options);

}  // namespace vertexpipe::bench
