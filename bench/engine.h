// SPDX-License-Identifier: MIT
// The engine section (`--sections engine`, issue 14): the skinned full pipeline as an engine
// feeds it, in interleaved rounds (rounds.h), against the packed streams of the other tables:
//   1. packed streams in and out vs interleaved vertices in and out, ordinary stores;
//   2. interleaved output written once in whole non-temporal lines (OutputStreams::Memory::
//      kWriteOnce) vs the same layout with ordinary stores;
//   3. several poses of one plan over the whole mesh on two threads vs on one.
// Every case is checked once against the packed-stream output of the same plan (bit for bit),
// which is itself checked against the double reference. docs/benchmark.md, "Engine".
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cases.h"

namespace vertexpipe::bench {

struct EngineOptions {
  std::vector<size_t> sizes = {100'000, 4'000'000};  // vertex counts
  uint32_t bones = 64;
  uint32_t influences = 4;
  Isa isa = Isa::kScalar;  // the plan's ISA (the bench passes its best)
  size_t poses = 8;        // of case 3, each its own palette and output buffer
  double budget = 0.2;     // seconds of rounds per contender (at least kMinRounds rounds)
};

// Runs the cases at every size and prints their tables, then a summary of the ratios. Returns
// one result per case, section "engine"; a case that disagrees with the packed-stream output,
// or a write-once binding that does not take the whole-line path, has failed().
std::vector<CaseResult> runEngineSection(const Context& context, const EngineOptions& options);

}  // namespace vertexpipe::bench
