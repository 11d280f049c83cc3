// SPDX-License-Identifier: MIT
// The loop an engine programmer writes first, as the bench's second baseline: one struct per
// vertex (array of structures), the bone matrices blended as glm::mat4, then glm::normalize,
// glm::reflect and the texture matrix, all in plain GLM at the default flags. Per-frame work
// (view folded into the bones, inverse-transpose normal matrices) is done once, untimed, as
// any engine would.
//
// It covers the shapes of the bench's main workloads: 0..4 explicit influences with uint8
// indices, an optional normalize, every texgen, and outputs position plus optionally a
// 2-component texcoord (unprojected). supports() says whether a scene fits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "meshdata.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::bench {

struct NaiveVertex {
  glm::vec3 position;
  glm::vec3 normal;
  glm::vec2 uv;
  uint8_t bones[4];
  glm::vec4 weights;
};

struct NaiveOutput {
  glm::vec3 position;
  glm::vec2 uv;
};

class NaiveLoop {
 public:
  static bool supports(const SceneDesc& scene, const meshdata::MeshData& mesh);

  // Load time: the mesh converted to structures, the frame's matrices prepared.
  NaiveLoop(const SceneDesc& scene, const meshdata::MeshData& mesh, const FrameConstants& frame);

  void run();  // the timed part: every vertex

  // Scatters the outputs into SoA streams (at least vertexCount() elements) for the check.
  void copyOutputs(const OutputStreams& out) const;
  const NaiveOutput* outputs() const { return out_.data(); }
  size_t vertexCount() const { return in_.size(); }
  double bytesPerVertex() const;  // the whole input and output structs

 private:
  SceneDesc scene_;
  std::vector<NaiveVertex> in_;
  std::vector<NaiveOutput> out_;
  std::vector<glm::mat4> skin_;    // view * bone, or view * world
  std::vector<glm::mat3> normal_;  // inverse transposes of skin_'s 3x3
  glm::mat4 texture_{1.0f};
};

}  // namespace vertexpipe::bench
