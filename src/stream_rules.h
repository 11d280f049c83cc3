// SPDX-License-Identifier: MIT
// Internal: which streams a scene reads and writes. Plan::bind() requires exactly these (each
// present and long enough, every other stream empty); MeshBuffers allocates exactly these.
// Keeping the rule in one function keeps the two from drifting apart when a stage adds a stream.
#pragma once

#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::detail {

// One flag per stream, laid out like InputStreams and OutputStreams.
struct InputNeeds {
  bool position[3] = {};
  bool normal[3] = {};
  bool texcoord[2] = {};
  bool bone_index_u8[4] = {};
  bool bone_index_u16[4] = {};
  bool weight[4] = {};
};
struct OutputNeeds {
  bool position[3] = {};
  bool clip[4] = {};
  bool normal[3] = {};
  bool texcoord[4] = {};
};
struct StreamNeeds {
  InputNeeds in;
  OutputNeeds out;
};

// The streams a scene that validateScene() accepts needs. Normals are read when the transform
// produces N_c (stageKey(scene).normal_source), weights as storedWeights(scene) counts them.
StreamNeeds streamNeeds(const SceneDesc& scene);

}  // namespace vertexpipe::detail
