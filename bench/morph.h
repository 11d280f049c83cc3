// SPDX-License-Identifier: MIT
// The morph section (`--sections morph`, issue 15 item 3): dense morph targets (P + N) before
// 4-influence skinning, one core, in interleaved rounds (rounds.h):
//   fused     the plan with its morph stage (SceneDesc::morph);
//   separate  a scalar morph pass over the whole mesh into P' and N' arrays, then the plan
//             without morph targets on them (what an engine without a morph stage does);
//   skin only the plan without morph targets on the unmorphed mesh (what morphing costs).
// The fused output is checked against the double reference, and against the separate one.
// docs/benchmark.md, "Morph targets".
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cases.h"

namespace vertexpipe::bench {

struct MorphOptions {
  std::vector<size_t> sizes = {100'000};  // vertex counts
  uint32_t targets = 8;                   // dense, every weight non-zero
  uint32_t bones = 64;
  uint32_t influences = 4;
  Isa isa = Isa::kScalar;  // the plan's ISA (the bench passes its best)
  double budget = 0.2;     // seconds of rounds per contender
};

// Runs the contenders at every size and prints their table. One result per contender and
// size, section "morph"; a fused output that disagrees with the reference has failed().
std::vector<CaseResult> runMorphSection(const Context& context, const MorphOptions& options);

}  // namespace vertexpipe::bench
