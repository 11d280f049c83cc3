// SPDX-License-Identifier: MIT
#include "sections.h"

#include <algorithm>

namespace vertexpipe::bench {
namespace {

constexpr size_t kFullSize = 10'000'000;

}  // namespace

std::vector<size_t> sweepSizes(const std::vector<size_t>& requested, size_t l2_bytes,
                               size_t l3_bytes, bool full) {
  std::vector<size_t> sizes;
  auto add = [&sizes](size_t n) {
    if (std::find(sizes.begin(), sizes.end(), n) == sizes.end()) sizes.push_back(n);
  };
  if (!requested.empty()) {
    for (size_t n : requested) add(n);
    return sizes;
  }
  // Bytes per vertex of the full 4-influence pipeline: 10 floats and 4 u8 in, 5 floats out.
  constexpr size_t kBytes = 64;
  const size_t l2 = l2_bytes != 0 ? l2_bytes : (1u << 20);
  const size_t l3 = l3_bytes != 0 ? l3_bytes : (32u << 20);
  auto round = [](size_t n) { return std::max<size_t>(n / 1024 * 1024, 1024); };
  add(round(l2 / 2 / kBytes));
  add(round(l3 / 2 / kBytes));
  add(round(l3 * 4 / kBytes));
  if (full) add(kFullSize);
  return sizes;
}

std::vector<size_t> threadTableSizes(size_t synthetic_vertices, const std::vector<size_t>& sweep,
                                     bool sweep_runs) {
  std::vector<size_t> sizes = {synthetic_vertices};
  if (sweep_runs && !sweep.empty()) {
    const size_t largest = *std::max_element(sweep.begin(), sweep.end());
    if (largest != synthetic_vertices) sizes.push_back(largest);
  }
  return sizes;
}

}  // namespace vertexpipe::bench
