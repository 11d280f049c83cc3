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
  // Each bone's weight is a tent around its middle, `blend_bones` bone lengths to either side:
  // 1 gives at most 2 influences per vertex, 3 up to 6 (tests the 4-influence limit).
  float blend_bones = 1.0f;
  float bend_degrees = 30.0f;  // each joint's bend at the animation's extremes
  double duration_seconds = 2.0;  // one full swing: 0 -> +bend -> -bend -> 0
  uint32_t keys = 9;           // rotation keys over the duration
};

// The joint angle (about +z, every bone the same) of the rotation key at `key_seconds`:
// bend * sin(2 pi t / duration). Between keys the file interpolates by slerp, which for one axis
// is linear in the angle.
double tubeBendRadians(const TubeOptions& options, double key_seconds);

// Assimp exporter ids for the extensions: glb -> glb2, gltf -> gltf2, dae -> collada, x -> x,
// fbx -> fbx. Anything else is an error.
Result writeTube(const TubeOptions& options, const std::string& path);
// The same file in memory; `extension` as above.
Result tubeBlob(const TubeOptions& options, const std::string& extension,
                std::vector<unsigned char>* out);

}  // namespace vertexpipe::io
