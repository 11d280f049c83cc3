// SPDX-License-Identifier: MIT
// Owning buffers for the plan tests: every stream a scene needs for n vertices, filled with
// deterministic values, and the streams it does not need left empty (as bind() requires).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include <glm/mat4x4.hpp>

#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::plantest {

// The test's own statement of which inputs a scene reads (independent of plan.cpp).
// Tangents are read for a tangent or a bitangent output; the bitangent and Gram-Schmidt read
// the normal too.
inline bool sceneReadsTangents(const SceneDesc& s) {
  return (s.outputs & (kOutputTangent | kOutputBitangent)) != 0;
}
inline bool sceneReadsNormals(const SceneDesc& s) {
  return (s.outputs & (kOutputNormal | kOutputBitangent)) != 0 ||
         s.texgen == TexGen::kCameraSpaceNormal || s.texgen == TexGen::kReflection ||
         s.texgen == TexGen::kSphereMap || (sceneReadsTangents(s) && s.orthogonalize_tangent);
}
inline uint32_t sceneStoredWeights(const SceneDesc& s) {
  if (s.influences == 0) return 0;
  return s.weight_mode == WeightMode::kImplicitLast ? s.influences - 1 : s.influences;
}

// A value no kernel produces from the test data: outputs are filled with it to see what a call
// wrote.
inline constexpr float kSentinel = -12345.678f;

struct MeshBuffers {
  MeshBuffers(const SceneDesc& scene, size_t vertex_count, uint32_t seed = 1);

  SceneDesc scene;
  size_t n;
  std::vector<float> position[3], normal[3], texcoord[2], weight[kMaxInfluences], tangent[4];
  std::vector<uint8_t> index_u8[kMaxInfluences];
  std::vector<uint16_t> index_u16[kMaxInfluences];
  std::vector<float> out_position[3], out_clip[4], out_normal[3], out_texcoord[4];
  std::vector<float> out_tangent[4], out_bitangent[3];

  InputStreams in() const;
  OutputStreams out();
  void fillOutputs(float value);
  // All output floats in stream order, for byte comparisons.
  std::vector<float> outputBytes() const;
};

// `count` affine bones: rotations about varied axes, mild uniform scale, translations.
std::vector<glm::mat4> makeBones(uint32_t count);

// A frame for `scene` with a non-trivial view, projection and texture matrix; `bones` must
// outlive the returned value.
FrameConstants makeFrame(const SceneDesc& scene, const std::vector<glm::mat4>& bones);

// The full pipeline of the benchmark target: 4 u8 influences, normals, normalize, local
// reflection, 2-output texture matrix, position out.
SceneDesc fullScene(uint32_t bones = 64);

}  // namespace vertexpipe::plantest
