// SPDX-License-Identifier: MIT
// The skinned test mesh: a segmented tube along +y bent by a chain of bones, with one
// animation. Built as an Assimp scene and written with Assimp's exporter (glTF 2.0 .glb/.gltf,
// Collada, DirectX .x, FBX), so the skinned loaders are tested on files of every format.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "result.h"

namespace vertexpipe::io {

struct TubeOptions {
  uint32_t bones = 4;          // chain length; each bone spans `segments_per_bone` rings
  uint32_t segments_per_bone = 4;
  uint32_t sides = 12;         // vertices around the tube
  float radius = 0.25f;
  float bone_length = 1.0f;
  float bend_degrees = 30.0f;  // each joint's bend at the animation's extremes
  double duration_seconds = 2.0;  // one full swing: 0 -> +bend -> -bend -> 0
  uint32_t keys = 9;           // rotation keys over the duration
};

// Assimp exporter ids for the extensions: glb -> glb2, gltf -> gltf2, dae -> collada, x -> x,
// fbx -> fbx. Anything else is an error.
Result writeTube(const TubeOptions& options, const std::string& path);
// The same file in memory; `extension` as above.
Result tubeBlob(const TubeOptions& options, const std::string& extension,
                std::vector<unsigned char>* out);

}  // namespace vertexpipe::io
