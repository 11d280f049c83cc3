// SPDX-License-Identifier: MIT
// scanSkinning(): the load-time check of bone indices and weights. The kernels clamp indices
// and never renormalize weights, so bad data would render wrong without an error; this finds
// it once, outside the per-frame path.
#include <cmath>
#include <cstdint>

#include "scene_validation.h"
#include "stream_checks.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

template <class Index>
size_t countOutOfRange(const Stream<const Index> (&indices)[kMaxInfluences], uint32_t influences,
                       uint32_t bone_count, size_t v) {
  size_t bad = 0;
  for (uint32_t j = 0; j < influences; ++j) bad += indices[j][v] >= bone_count ? 1 : 0;
  return bad;
}

}  // namespace

Status scanSkinning(const SceneDesc& scene, const InputStreams& in, size_t vertex_count,
                    SkinningReport* report, float sum_tolerance) {
  if (report == nullptr) return Status{ErrorCode::kNullStream, "report", "null report", 0};
  if (!(sum_tolerance >= 0.0f)) {  // also rejects NaN
    return Status{ErrorCode::kInvalidRange, "sum_tolerance", "must be >= 0 (and not NaN)", 0};
  }
  if (Status s = detail::validateScene(scene); !s) return s;
  if (Status s = detail::checkInputs(scene, in, vertex_count); !s) return s;

  SkinningReport r;
  r.vertices = vertex_count;
  const uint32_t k = scene.influences;
  const uint32_t stored = detail::storedWeights(scene);
  const bool implicit_last = scene.weight_mode == WeightMode::kImplicitLast;
  for (size_t v = 0; v < vertex_count && k > 0; ++v) {
    const size_t bad_indices = scene.index_type == IndexType::kU16
                                   ? countOutOfRange(in.bone_index_u16, k, scene.bone_count, v)
                                   : countOutOfRange(in.bone_index_u8, k, scene.bone_count, v);
    size_t negative = 0, non_finite = 0;
    // Summed left to right in float, as the kernels form the implicit last weight.
    float sum = 0.0f;
    for (uint32_t j = 0; j < stored; ++j) {
      const float w = in.weight[j][v];
      if (!std::isfinite(w)) {
        ++non_finite;
      } else if (w < 0.0f) {
        ++negative;
      }
      sum += w;
    }
    bool bad_sum = false;
    // A non-finite stored weight already counts; its implied weight or sum adds nothing new.
    if (non_finite == 0) {
      if (implicit_last) {
        const float last = 1.0f - sum;
        if (!std::isfinite(last)) {
          ++non_finite;
        } else if (last < 0.0f) {
          ++negative;
        }
      } else {
        bad_sum = !(std::fabs(sum - 1.0f) <= sum_tolerance);
      }
    }
    if (bad_indices + negative + non_finite != 0 || bad_sum) {
      if (r.first_bad_vertex == SIZE_MAX) r.first_bad_vertex = v;
      r.out_of_range_indices += bad_indices;
      r.negative_weights += negative;
      r.non_finite_weights += non_finite;
      r.bad_weight_sums += bad_sum ? 1 : 0;
    }
  }
  *report = r;
  return Status{};
}

}  // namespace vertexpipe
