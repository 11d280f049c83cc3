// SPDX-License-Identifier: MIT
#include "plan_test_util.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>

namespace vertexpipe::plantest {
namespace {

// A small LCG: the tests need varied values, not statistical quality.
class Sequence {
 public:
  explicit Sequence(uint32_t seed) : state_(seed * 2654435761u + 1u) {}
  float next(float lo, float hi) {
    state_ = state_ * 1664525u + 1013904223u;
    return lo + (hi - lo) * static_cast<float>(state_ >> 8) * (1.0f / 16777216.0f);
  }

 private:
  uint32_t state_;
};

// Streams of `n` elements; an unused (empty) vector gives the empty stream bind() wants.
template <class T>
Stream<const T> view(const std::vector<T>& v, size_t n) {
  if (v.empty()) return {};
  return {v.data(), n};
}
template <class T>
Stream<T> view(std::vector<T>& v, size_t n) {
  if (v.empty()) return {};
  return {v.data(), n};
}

}  // namespace

MeshBuffers::MeshBuffers(const SceneDesc& s, size_t vertex_count, uint32_t seed)
    : scene(s), n(vertex_count) {
  // At least one element even for n == 0, so a needed stream is never null.
  const size_t storage = std::max<size_t>(n, 1);
  Sequence rng(seed);
  for (auto& c : position) c.resize(storage);
  for (size_t v = 0; v < n; ++v) {
    for (auto& c : position) c[v] = rng.next(-2.0f, 2.0f);
  }
  if (sceneReadsNormals(s)) {
    for (auto& c : normal) c.resize(storage);
    for (size_t v = 0; v < n; ++v) {
      float x = rng.next(-1.0f, 1.0f), y = rng.next(-1.0f, 1.0f), z = rng.next(-1.0f, 1.0f);
      const float len = std::sqrt(x * x + y * y + z * z) + 1e-3f;
      normal[0][v] = x / len;
      normal[1][v] = y / len;
      normal[2][v] = z / len;
    }
  }
  if (s.texgen == TexGen::kPassThrough) {
    for (auto& c : texcoord) c.resize(storage);
    for (size_t v = 0; v < n; ++v) {
      for (auto& c : texcoord) c[v] = rng.next(0.0f, 1.0f);
    }
  }
  if (sceneReadsTangents(s)) {
    for (auto& c : tangent) c.resize(storage);
    for (size_t v = 0; v < n; ++v) {
      for (int c = 0; c < 3; ++c) tangent[c][v] = rng.next(-1.0f, 1.0f);
      tangent[3][v] = rng.next(-1.0f, 1.0f) < 0.0f ? -1.0f : 1.0f;
    }
  }
  for (uint32_t j = 0; j < s.influences; ++j) {
    if (s.index_type == IndexType::kU8) {
      index_u8[j].resize(storage);
    } else {
      index_u16[j].resize(storage);
    }
    for (size_t v = 0; v < n; ++v) {
      const uint32_t bone = static_cast<uint32_t>((v * 7 + j * 3) % s.bone_count);
      if (s.index_type == IndexType::kU8) {
        index_u8[j][v] = static_cast<uint8_t>(bone);
      } else {
        index_u16[j][v] = static_cast<uint16_t>(bone);
      }
    }
  }
  const uint32_t stored = sceneStoredWeights(s);
  for (uint32_t j = 0; j < stored; ++j) weight[j].resize(storage);
  for (size_t v = 0; v < n && s.influences > 0; ++v) {
    float raw[kMaxInfluences], sum = 0.0f;
    for (uint32_t j = 0; j < s.influences; ++j) sum += raw[j] = rng.next(0.1f, 1.0f);
    for (uint32_t j = 0; j < stored; ++j) weight[j][v] = raw[j] / sum;
  }
  const uint32_t o = s.outputs;
  if (o & kOutputPosition) {
    for (auto& c : out_position) c.resize(storage);
  }
  if (o & kOutputClip) {
    for (auto& c : out_clip) c.resize(storage);
  }
  if (o & kOutputNormal) {
    for (auto& c : out_normal) c.resize(storage);
  }
  if (o & kOutputTexcoord) {
    for (uint32_t c = 0; c < s.texcoord_count; ++c) out_texcoord[c].resize(storage);
  }
  if (o & kOutputTangent) {
    for (auto& c : out_tangent) c.resize(storage);
  }
  if (o & kOutputBitangent) {
    for (auto& c : out_bitangent) c.resize(storage);
  }
  fillOutputs(kSentinel);
}

InputStreams MeshBuffers::in() const {
  InputStreams r;
  for (int c = 0; c < 3; ++c) r.position[c] = view(position[c], n);
  for (int c = 0; c < 3; ++c) r.normal[c] = view(normal[c], n);
  for (int c = 0; c < 2; ++c) r.texcoord[c] = view(texcoord[c], n);
  for (uint32_t j = 0; j < kMaxInfluences; ++j) {
    r.bone_index_u8[j] = view(index_u8[j], n);
    r.bone_index_u16[j] = view(index_u16[j], n);
    r.weight[j] = view(weight[j], n);
  }
  for (int c = 0; c < 4; ++c) r.tangent[c] = view(tangent[c], n);
  return r;
}

OutputStreams MeshBuffers::out() {
  OutputStreams r;
  for (int c = 0; c < 3; ++c) r.position[c] = view(out_position[c], n);
  for (int c = 0; c < 4; ++c) r.clip[c] = view(out_clip[c], n);
  for (int c = 0; c < 3; ++c) r.normal[c] = view(out_normal[c], n);
  for (int c = 0; c < 4; ++c) r.texcoord[c] = view(out_texcoord[c], n);
  for (int c = 0; c < 4; ++c) r.tangent[c] = view(out_tangent[c], n);
  for (int c = 0; c < 3; ++c) r.bitangent[c] = view(out_bitangent[c], n);
  return r;
}

void MeshBuffers::fillOutputs(float value) {
  for (auto* group : {out_position, out_normal}) {
    for (int c = 0; c < 3; ++c) std::fill(group[c].begin(), group[c].end(), value);
  }
  for (auto* group : {out_clip, out_texcoord, out_tangent}) {
    for (int c = 0; c < 4; ++c) std::fill(group[c].begin(), group[c].end(), value);
  }
  for (auto& c : out_bitangent) std::fill(c.begin(), c.end(), value);
}

std::vector<float> MeshBuffers::outputBytes() const {
  std::vector<float> all;
  for (const auto& c : out_position) all.insert(all.end(), c.begin(), c.end());
  for (const auto& c : out_clip) all.insert(all.end(), c.begin(), c.end());
  for (const auto& c : out_normal) all.insert(all.end(), c.begin(), c.end());
  for (const auto& c : out_texcoord) all.insert(all.end(), c.begin(), c.end());
  for (const auto& c : out_tangent) all.insert(all.end(), c.begin(), c.end());
  for (const auto& c : out_bitangent) all.insert(all.end(), c.begin(), c.end());
  return all;
}

std::vector<glm::mat4> makeBones(uint32_t count) {
  std::vector<glm::mat4> bones(count);
  for (uint32_t i = 0; i < count; ++i) {
    const float a = 0.37f * static_cast<float>(i) + 0.1f;
    const glm::vec3 axis = glm::normalize(glm::vec3(std::sin(a), std::cos(2.0f * a), 0.5f));
    glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(0.1f * static_cast<float>(i % 5), -0.2f,
                                                            0.05f * static_cast<float>(i)));
    m = glm::rotate(m, a, axis);
    bones[i] = glm::scale(m, glm::vec3(0.9f + 0.01f * static_cast<float>(i % 20)));
  }
  return bones;
}

FrameConstants makeFrame(const SceneDesc& scene, const std::vector<glm::mat4>& bones) {
  FrameConstants f;
  if (scene.influences > 0) {
    f.bones = bones.data();
    f.bone_count = bones.size();
  }
  f.world = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.3f, -0.1f, 0.2f)), 0.4f,
                        glm::vec3(0.0f, 1.0f, 0.0f));
  f.view = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, 6.0f));
  f.projection = glm::perspectiveLH_ZO(0.9f, 1.5f, 0.1f, 100.0f);
  f.texture = glm::mat4(0.25f, 0.0f, 0.0f, 0.0f,   //
                        0.0f, -0.25f, 0.0f, 0.0f,  //
                        0.0f, 0.0f, 1.0f, 0.0f,    //
                        0.5f, 0.5f, 0.0f, 1.0f);
  return f;
}

SceneDesc fullScene(uint32_t bones) {
  SceneDesc s;
  s.influences = 4;
  s.bone_count = bones;
  s.normalize = true;
  s.texgen = TexGen::kReflection;
  s.viewer = Viewer::kLocal;
  s.outputs = kOutputPosition | kOutputTexcoord;
  s.precision = Precision::kRefined;
  return s;
}

}  // namespace vertexpipe::plantest
