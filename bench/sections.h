// SPDX-License-Identifier: MIT
// Which meshes the size sweep and the thread table run: kept out of main.cpp so that the tests
// can check the choices.
#pragma once

#include <cstddef>
#include <vector>

namespace vertexpipe::bench {

// The vertex counts of the size sweep: `requested` in its order without repeats, or, when it is
// empty, one that fits half the L2, one that fits half the L3 and one of 4x the L3 (rounded to
// thousands of vertices; 10 million more with `full`). Cache sizes of 0 are unknown.
std::vector<size_t> sweepSizes(const std::vector<size_t>& requested, size_t l2_bytes,
                               size_t l3_bytes, bool full);

// The vertex counts of the thread table: the synthetic mesh's, then the sweep's largest when the
// sweep runs, unless that is the same count (the same mesh: its rows would repeat).
std::vector<size_t> threadTableSizes(size_t synthetic_vertices, const std::vector<size_t>& sweep,
                                     bool sweep_runs);

}  // namespace vertexpipe::bench
