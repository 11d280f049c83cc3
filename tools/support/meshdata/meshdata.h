// SPDX-License-Identifier: MIT
// Mesh data for tests, the benchmark and the tools (not part of the core library): an owning
// structure-of-arrays container, procedural meshes (the article's torus, a sphere, a synthetic
// skinned cloud) and the default scene. Deterministic: the same seed gives the same bytes on
// every machine (own generator, no <random> distributions, whose output is library-defined).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::meshdata {

struct MeshData {
  std::string name;
  std::vector<float> position[3];
  std::vector<float> normal[3];
  std::vector<float> texcoord[2];
  uint32_t influences = 0;  // 0..8
  uint32_t bone_count = 0;  // palette size when influences > 0
  // Bone indices of each influence, in both widths (u8 only filled when bone_count <= 256).
  std::vector<uint8_t> index_u8[kMaxInfluences];
  std::vector<uint16_t> index_u16[kMaxInfluences];
  std::vector<float> weight[kMaxInfluences];  // all `influences` weights stored (explicit)
  // Tangent x, y, z and handedness w = +-1 (glTF TANGENT); empty for meshes without tangents.
  std::vector<float> tangent[4];
  // 3 indices per triangle; may be empty (point clouds). The procedural meshes wind them
  // counter-clockwise seen from outside, (b - a) x (c - a) pointing out, as OpenGL, OBJ, PLY
  // and glTF take front faces (Direct3D's left-handed camera space then sees them clockwise,
  // its own front-face default).
  std::vector<uint32_t> triangles;
  std::vector<glm::mat4> palette;  // object-to-world bone matrices for the mesh's frame

  // Morph targets (glTF only): per target, dense per-vertex deltas of the position, normal and
  // tangent (an array stays empty when the target does not move that attribute), and the weight of
  // each target at the loaded time (the animation's, else the node's or the mesh's default
  // weights).
  struct MorphTarget {
    std::vector<float> position[3], normal[3], tangent[3];
  };
  std::vector<MorphTarget> morph_targets;
  std::vector<float> morph_weights;

  size_t vertexCount() const { return position[0].size(); }
  // Input streams for `scene`: only what the scene uses (the other streams stay empty), with
  // the index width of scene.index_type and, for implicit-last weights, influences - 1 weights.
  // With scene.morph.targets > 0 the first that many morph targets are streamed (dense form;
  // the deltas scene.morph asks for, which every one of them must have): `morph_storage` holds
  // the vertexpipe::MorphTarget array in.morph_targets points to, and must outlive the streams.
  InputStreams streams(const SceneDesc& scene,
                       std::vector<vertexpipe::MorphTarget>* morph_storage = nullptr) const;
};

// The input streams `scene` needs (requiredStreams()) from per-component arrays (members
// position[3], normal[3], texcoord[2], index_u8[8], index_u16[8], weight[8], tangent[4] of any
// contiguous containers), each `count` elements; the streams the scene does not use stay empty.
template <class Arrays>
InputStreams inputStreamsOf(const Arrays& arrays, const SceneDesc& scene, size_t count) {
  const StreamSet::Inputs need = requiredStreams(scene).in;
  InputStreams in;
  auto pick = [count](auto* to, const auto* from, const bool* needed, int n) {
    for (int c = 0; c < n; ++c) {
      if (needed[c]) to[c] = {from[c].data(), count};
    }
  };
  pick(in.position, arrays.position, need.position, 3);
  pick(in.normal, arrays.normal, need.normal, 3);
  pick(in.texcoord, arrays.texcoord, need.texcoord, 2);
  pick(in.bone_index_u8, arrays.index_u8, need.bone_index_u8, kMaxInfluences);
  pick(in.bone_index_u16, arrays.index_u16, need.bone_index_u16, kMaxInfluences);
  pick(in.weight, arrays.weight, need.weight, kMaxInfluences);
  pick(in.tangent, arrays.tangent, need.tangent, 4);
  return in;
}

// The output streams of per-component buffers (members position[3], clip[4], normal[3],
// texcoord[4], tangent[4], bitangent[3] of any contiguous float container, e.g.
// reference::OutputBuffers<float>): every non-empty buffer is bound, the empty ones are outputs not
// asked for.
template <class Buffers>
OutputStreams outputStreamsOf(Buffers& buffers) {
  OutputStreams out;
  auto bind = [](auto* v, Stream<float>* s, int count) {
    for (int c = 0; c < count; ++c) {
      if (!v[c].empty()) s[c] = {v[c].data(), v[c].size()};
    }
  };
  bind(buffers.position, out.position, 3);
  bind(buffers.clip, out.clip, 4);
  bind(buffers.normal, out.normal, 3);
  bind(buffers.texcoord, out.texcoord, 4);
  bind(buffers.tangent, out.tangent, 4);
  bind(buffers.bitangent, out.bitangent, 3);
  return out;
}

// Owning output storage with the streams a scene needs.
// Buffer: any contiguous container of float (std::vector, the benchmark's aligned vector).
template <class Buffer>
struct OutputBuffersOf {
  Buffer position[3], clip[4], normal[3], texcoord[4], tangent[4], bitangent[3];
  // vertex_count zeros for every output `scene` writes; the others stay empty.
  void allocate(const SceneDesc& scene, size_t vertex_count) {
    auto size = [vertex_count](Buffer* v, int count, bool wanted) {
      for (int c = 0; c < count; ++c) v[c].assign(wanted ? vertex_count : 0, 0.0f);
    };
    size(position, 3, (scene.outputs & kOutputPosition) != 0);
    size(clip, 4, (scene.outputs & kOutputClip) != 0);
    size(normal, 3, (scene.outputs & kOutputNormal) != 0);
    const bool texcoords = (scene.outputs & kOutputTexcoord) != 0;
    for (uint32_t c = 0; c < 4; ++c) size(texcoord + c, 1, texcoords && c < scene.texcoord_count);
    size(tangent, 4, (scene.outputs & kOutputTangent) != 0);
    size(bitangent, 3, (scene.outputs & kOutputBitangent) != 0);
  }
  OutputStreams streams() { return outputStreamsOf(*this); }
};
using OutputData = OutputBuffersOf<std::vector<float>>;

// A small deterministic generator (splitmix64): identical sequences everywhere.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next();
  float uniform();                    // [0, 1)
  float uniform(float lo, float hi);  // [lo, hi)
  uint32_t below(uint32_t n);         // [0, n)

 private:
  uint64_t state_;
};

// The article's torus: ring radius `major` around the y axis, tube radius `minor`, `rings`
// segments around the ring and `sides` around the tube. Unit normals pointing out, (u, v) in
// [0,1], triangles counter-clockwise seen from outside.
MeshData makeTorus(float major = 1.0f, float minor = 0.4f, uint32_t rings = 96,
                   uint32_t sides = 48);
// A UV sphere of `radius` with `stacks` x `slices` segments, wound and with normals as the
// torus. The triangles touching a pole are degenerate (two corners on the pole).
MeshData makeSphere(float radius = 1.0f, uint32_t stacks = 32, uint32_t slices = 64);
// `vertices` random points in [-1,1]^3 with random unit normals, `influences` random distinct
// bones out of `bones` each, random positive weights that sum to one, and a random palette of
// rigid bones with a mild uniform scale (0.9..1.1) and translations in [-1,1]. Tangents are
// random unit vectors perpendicular to the normals, w = +-1, from a generator of their own (the
// other arrays are the bytes they were before tangents).
MeshData makeSkinned(size_t vertices, uint32_t bones = 64, uint32_t influences = 4,
                     uint64_t seed = 0x5eed);

// A complete workload: a mesh, what its scene needs, and one frame of matrices.
struct Workload {
  std::string name;
  MeshData mesh;
  SceneDesc scene;
  glm::mat4 world{1.0f}, view{1.0f}, projection{1.0f}, texture{1.0f};
  std::vector<float> morph_weights;  // one per scene.morph.targets (FrameConstants::morph_weights)
  // Points into mesh.palette and morph_weights: valid while the workload lives.
  FrameConstants frame() const;
};

// The default scene: the article's reflective torus, left-handed (Direct3D), tilted towards a
// camera at distance 4, camera-space reflection with a local viewer, the linear sphere-map
// texture matrix (scale 1/4, the first-order match), 2 texcoords, position out, refined.
Workload defaultTorusScene();
// The synthetic skinned workload of the benchmark and the speed targets: the full pipeline
// (normals, normalize, local reflection, 2-output sphere-map matrix, camera-space position).
Workload skinnedScene(size_t vertices, uint32_t bones = 64, uint32_t influences = 4,
                      uint64_t seed = 0x5eed);

}  // namespace vertexpipe::meshdata
