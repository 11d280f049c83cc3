// SPDX-License-Identifier: MIT
#include "stream_rules.h"

#include "pipeline.h"
#include "plan_streams.h"

namespace vertexpipe::detail {

StreamNeeds streamNeeds(const SceneDesc& scene) {
  StreamNeeds need;
  InputNeeds& in = need.in;
  const bool normals = stageKey(scene).normal_source != kernels::NormalSource::kNone;
  const bool u16 = scene.index_type == IndexType::kU16;
  const uint32_t weights = storedWeights(scene);
  for (int c = 0; c < 3; ++c) in.position[c] = true;
  for (int c = 0; c < 3; ++c) in.normal[c] = normals;
  for (int c = 0; c < 2; ++c) in.texcoord[c] = scene.texgen == TexGen::kPassThrough;
  for (uint32_t j = 0; j < 4; ++j) {
    in.bone_index_u8[j] = !u16 && j < scene.influences;
    in.bone_index_u16[j] = u16 && j < scene.influences;
    in.weight[j] = j < weights;
  }

  OutputNeeds& out = need.out;
  const uint32_t o = scene.outputs;
  for (int c = 0; c < 3; ++c) out.position[c] = (o & kOutputPosition) != 0;
  for (int c = 0; c < 4; ++c) out.clip[c] = (o & kOutputClip) != 0;
  for (int c = 0; c < 3; ++c) out.normal[c] = (o & kOutputNormal) != 0;
  for (uint32_t c = 0; c < 4; ++c) {
    out.texcoord[c] = (o & kOutputTexcoord) != 0 && c < scene.texcoord_count;
  }
  return need;
}

}  // namespace vertexpipe::detail
