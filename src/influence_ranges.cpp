// SPDX-License-Identifier: MIT
// sortByInfluenceCount(): the load-time split of a mesh into ranges of one influence count.
#include <cstdint>
#include <limits>

#include "scene_validation.h"
#include "status_helpers.h"
#include "stream_checks.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {

Status sortByInfluenceCount(const SceneDesc& scene, const InputStreams& in, size_t vertex_count,
                            uint32_t* order, InfluenceRanges* ranges) {
  if (order == nullptr && vertex_count > 0) {
    return detail::fail(ErrorCode::kNullStream, "order", "null order array");
  }
  if (ranges == nullptr) return detail::fail(ErrorCode::kNullStream, "ranges", "null ranges");
  if (Status s = detail::validateScene(scene); !s) return s;
  if (scene.influences == 0) {
    return detail::fail(ErrorCode::kInvalidScene, "scene.influences",
                        "ranges by influence count need a skinned scene (influences > 0)");
  }
  if (scene.weight_mode != WeightMode::kExplicit) {
    return detail::fail(ErrorCode::kInvalidScene, "scene.weight_mode",
                        "ranges by influence count need explicit weights");
  }
  if (vertex_count > std::numeric_limits<uint32_t>::max()) {
    return detail::fail(ErrorCode::kSizeOverflow, "vertex_count",
                        "more vertices than a uint32_t order holds", vertex_count);
  }
  if (Status s = detail::checkInputs(scene, in, vertex_count); !s) return s;

  auto usedInfluences = [&](size_t v) {
    uint32_t used = 1;
    for (uint32_t j = 1; j < scene.influences; ++j) {
      if (in.weight[j][v] != 0.0f) used = j + 1;
    }
    return used;
  };
  // A counting sort: the counts, their ranges, then each vertex into its range in order.
  size_t used_by[kMaxInfluences + 1] = {};
  for (size_t v = 0; v < vertex_count; ++v) ++used_by[usedInfluences(v)];
  size_t next[kMaxInfluences + 1] = {};
  for (uint32_t k = 2; k <= kMaxInfluences; ++k) next[k] = next[k - 1] + used_by[k - 1];
  for (size_t v = 0; v < vertex_count; ++v) {
    order[next[usedInfluences(v)]++] = static_cast<uint32_t>(v);
  }
  // Each range starts at a multiple of kInfluenceRangeAlignment: the few vertices of fewer
  // influences before it join the next range, whose plan gives them zero weights.
  InfluenceRanges r;
  size_t start = 0;
  for (uint32_t k = 1; k <= kMaxInfluences; ++k) {
    const size_t end = k == kMaxInfluences
                           ? vertex_count
                           : next[k] / kInfluenceRangeAlignment * kInfluenceRangeAlignment;
    r.first[k] = start;
    r.count[k] = end > start ? end - start : 0;
    start += r.count[k];
  }
  *ranges = r;
  return Status{};
}

}  // namespace vertexpipe
