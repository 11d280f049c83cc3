// SPDX-License-Identifier: MIT
// The influences section (`--sections influences`, issue 15 item 2), in interleaved rounds
// (rounds.h), one core:
//   1. eight influences against four on the same mesh, for positions only, positions and
//      bone-matrix normals, positions and inverse-transpose normals, and the full pipeline
//      (the goal: eight cost at most 2.1 times four);
//   2. a mesh of eight stored influences whose vertices use 1..8 of them: one eight-influence
//      plan over every vertex against the mesh sorted into ranges of one count
//      (sortByInfluenceCount), each range run by the plan of its count.
// Every contender is checked once against the double reference of its own scene, and the
// ranges against the eight-influence run, bit for bit. docs/benchmark.md, "Influences".
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cases.h"

namespace vertexpipe::bench {

struct InfluencesOptions {
  size_t vertices = 100'000;
  uint32_t bones = 64;
  std::vector<Isa> isas;  // each measured in turn
  double budget = 0.2;    // seconds of rounds per contender (at least kMinRounds rounds)
};

// Runs both tables for every ISA and prints them. Returns one result per contender, section
// "influences"; a contender whose output is wrong has failed().
std::vector<CaseResult> runInfluencesSection(const Context& context,
                                             const InfluencesOptions& options);

}  // namespace vertexpipe::bench
