// SPDX-License-Identifier: MIT
// The skinned test mesh: a segmented tube along +y bent by a chain of bones, with one
// animation, tangents and one morph target. builtin:tube is built here directly (tubeMesh);
// the files are written as glTF 2.0 by tinygltf and as Collada, FBX (Assimp's exporters) and
// DirectX .x (XWriter), so the loaders are tested on files of every skinned format.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mesh_io.h"
#include "result.h"

namespace vertexpipe::io {

struct TubeOptions {
  uint32_t bones = 4;  // chain length; each bone spans `segments_per_bone` rings
  uint32_t segments_per_bone = 4;
  uint32_t sides = 12;  // vertices around the tube
  float radius = 0.25f;
  float bone_length = 1.0f;
  // Each bone's weight is a tent around its middle, `blend_bones` bone lengths to either side:
  // 1 gives at most 2 influences per vertex, 3 up to 6 (more than 4: in glTF,
  // JOINTS_1/WEIGHTS_1); at most 4 (8 influences, the library's limit).
  float blend_bones = 1.0f;
  float bend_degrees = 30.0f;     // each joint's bend at the animation's extremes
  double duration_seconds = 2.0;  // one full swing: 0 -> +bend -> -bend -> 0
  uint32_t keys = 9;              // rotation keys over the duration
  // Default weight of the morph target "bulge" (the middle swells out along the normals by up
  // to half the radius); 0 leaves the tube as it is.
  float morph_weight = 0.0f;
};

// The joint angle (about +z, every bone the same) of the rotation key at `key_seconds`:
// bend * sin(2 pi t / duration). Between keys the file interpolates by slerp, which for one axis
// is linear in the angle.
double tubeBendRadians(const TubeOptions& options, double key_seconds);

// The tube as a loader would give it, with the palette at `load.time_seconds` (and normals
// recomputed from the faces with Normals::kRecompute); loader "builtin".
Result tubeMesh(const TubeOptions& options, const LoadOptions& load, LoadedMesh* out);

// The extension picks the format: glb, gltf (+ <stem>.bin), dae, x or fbx. Anything else is an
// error. Only glTF carries the tangents and the morph target.
Result writeTube(const TubeOptions& options, const std::string& path);
// The same file in memory (all but gltf).
Result tubeBlob(const TubeOptions& options, const std::string& extension,
                std::vector<unsigned char>* out);

}  // namespace vertexpipe::io
