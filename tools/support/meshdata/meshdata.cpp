// SPDX-License-Identifier: MIT
#include "meshdata.h"

#include <algorithm>
#include <cmath>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "vertexpipe/spheremap.h"

namespace vertexpipe::meshdata {
namespace {

constexpr float kPi = 3.14159265358979323846f;

void reserveVertex(MeshData& m, size_t n) {
  for (auto& c : m.position) c.reserve(n);
  for (auto& c : m.normal) c.reserve(n);
  for (auto& c : m.texcoord) c.reserve(n);
}

void pushVertex(MeshData& m, glm::vec3 p, glm::vec3 n, float u, float v) {
  for (int c = 0; c < 3; ++c) {
    m.position[c].push_back(p[c]);
    m.normal[c].push_back(n[c]);
  }
  m.texcoord[0].push_back(u);
  m.texcoord[1].push_back(v);
}

// Triangles of a (rows + 1) x (columns + 1) vertex grid, row-major. Each is counter-clockwise
// seen from the side that (step to the next column) x (step to the next row) points to, which
// the torus and the sphere make their outside.
void gridTriangles(MeshData& m, uint32_t rows, uint32_t columns) {
  const uint32_t stride = columns + 1;
  for (uint32_t r = 0; r < rows; ++r) {
    for (uint32_t c = 0; c < columns; ++c) {
      const uint32_t a = r * stride + c, b = a + 1, d = a + stride, e = d + 1;
      m.triangles.insert(m.triangles.end(), {a, b, d, b, e, d});
    }
  }
}

}  // namespace

uint64_t Rng::next() {
  uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

float Rng::uniform() { return static_cast<float>(next() >> 40) * (1.0f / 16777216.0f); }

float Rng::uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }

uint32_t Rng::below(uint32_t n) {
  return static_cast<uint32_t>(((next() >> 32) * static_cast<uint64_t>(n)) >> 32);
}

InputStreams MeshData::streams(const SceneDesc& scene,
                               std::vector<vertexpipe::MorphTarget>* morph_storage) const {
  InputStreams in = inputStreamsOf(*this, scene, vertexCount());
  const uint32_t targets = scene.morph.targets;
  if (targets == 0 || morph_storage == nullptr) return in;
  const StreamSet::Inputs need = requiredStreams(scene).in;
  morph_storage->assign(std::min<size_t>(targets, morph_targets.size()), {});
  for (size_t k = 0; k < morph_storage->size(); ++k) {
    vertexpipe::MorphTarget& to = (*morph_storage)[k];
    const MorphTarget& from = morph_targets[k];
    for (int c = 0; c < 3; ++c) {
      if (need.morph_position[c])
        to.position[c] = {from.position[c].data(), from.position[c].size()};
      if (need.morph_normal[c]) to.normal[c] = {from.normal[c].data(), from.normal[c].size()};
      if (need.morph_tangent[c]) to.tangent[c] = {from.tangent[c].data(), from.tangent[c].size()};
    }
  }
  in.morph_targets = morph_storage->data();
  in.morph_target_count = morph_storage->size();
  return in;
}

MeshData makeTorus(float major, float minor, uint32_t rings, uint32_t sides) {
  MeshData m;
  m.name = "torus";
  reserveVertex(m, static_cast<size_t>(rings + 1) * (sides + 1));
  // The seam vertices are duplicated so (u, v) runs 0..1 without wrapping.
  for (uint32_t r = 0; r <= rings; ++r) {
    const float u = static_cast<float>(r) / static_cast<float>(rings);
    const float a = 2.0f * kPi * u;
    const glm::vec3 ring_dir(std::cos(a), 0.0f, std::sin(a));
    for (uint32_t s = 0; s <= sides; ++s) {
      const float v = static_cast<float>(s) / static_cast<float>(sides);
      const float b = 2.0f * kPi * v;
      const glm::vec3 n = ring_dir * std::cos(b) + glm::vec3(0.0f, std::sin(b), 0.0f);
      pushVertex(m, ring_dir * major + n * minor, n, u, v);
    }
  }
  gridTriangles(m, rings, sides);
  return m;
}

MeshData makeSphere(float radius, uint32_t stacks, uint32_t slices) {
  MeshData m;
  m.name = "sphere";
  reserveVertex(m, static_cast<size_t>(stacks + 1) * (slices + 1));
  for (uint32_t i = 0; i <= stacks; ++i) {
    const float v = static_cast<float>(i) / static_cast<float>(stacks);
    const float theta = kPi * v;
    for (uint32_t j = 0; j <= slices; ++j) {
      const float u = static_cast<float>(j) / static_cast<float>(slices);
      const float phi = 2.0f * kPi * u;
      const glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta),
                        std::sin(theta) * std::sin(phi));
      pushVertex(m, n * radius, n, u, v);
    }
  }
  gridTriangles(m, stacks, slices);
  return m;
}

MeshData makeSkinned(size_t vertices, uint32_t bones, uint32_t influences, uint64_t seed) {
  MeshData m;
  m.name = "skinned";
  m.influences = std::min(influences, kMaxInfluences);
  m.bone_count = std::max(bones, 1u);
  Rng rng(seed);
  reserveVertex(m, vertices);
  for (uint32_t j = 0; j < m.influences; ++j) {
    m.index_u16[j].reserve(vertices);
    m.weight[j].reserve(vertices);
  }
  for (size_t i = 0; i < vertices; ++i) {
    const glm::vec3 p(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    glm::vec3 n;
    do {
      n = glm::vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    } while (glm::dot(n, n) < 1e-4f || glm::dot(n, n) > 1.0f);
    pushVertex(m, p, glm::normalize(n), rng.uniform(), rng.uniform());
    // Distinct bones per vertex while the palette has enough of them.
    uint32_t chosen[kMaxInfluences] = {};
    float w[kMaxInfluences] = {}, sum = 0.0f;
    for (uint32_t j = 0; j < m.influences; ++j) {
      uint32_t b;
      bool repeat;
      do {
        b = rng.below(m.bone_count);
        repeat = std::find(chosen, chosen + j, b) != chosen + j && j < m.bone_count;
      } while (repeat);
      chosen[j] = b;
      w[j] = rng.uniform(0.05f, 1.0f);
      sum += w[j];
    }
    for (uint32_t j = 0; j < m.influences; ++j) {
      m.index_u16[j].push_back(static_cast<uint16_t>(chosen[j]));
      m.weight[j].push_back(w[j] / sum);
    }
  }
  if (m.bone_count <= 256)
    for (uint32_t j = 0; j < m.influences; ++j)
      m.index_u8[j].assign(m.index_u16[j].begin(), m.index_u16[j].end());
  m.palette.reserve(m.bone_count);
  for (uint32_t b = 0; b < m.bone_count; ++b) {
    glm::quat q(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    q = glm::length(q) > 1e-3f ? glm::normalize(q) : glm::quat(1, 0, 0, 0);
    const float scale = rng.uniform(0.9f, 1.1f);
    const glm::vec3 t(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    m.palette.push_back(glm::translate(glm::mat4(1.0f), t) * glm::mat4_cast(q) *
                        glm::scale(glm::mat4(1.0f), glm::vec3(scale)));
  }
  Rng tangent_rng(seed ^ 0x7a9e9700u);
  for (std::vector<float>& c : m.tangent) c.reserve(vertices);
  for (size_t i = 0; i < vertices; ++i) {
    const glm::vec3 n(m.normal[0][i], m.normal[1][i], m.normal[2][i]);
    glm::vec3 t;
    do {
      const glm::vec3 r(tangent_rng.uniform(-1, 1), tangent_rng.uniform(-1, 1),
                        tangent_rng.uniform(-1, 1));
      t = r - glm::dot(r, n) * n;
    } while (glm::dot(t, t) < 1e-2f);
    t = glm::normalize(t);
    for (int c = 0; c < 3; ++c) m.tangent[c].push_back(t[c]);
    m.tangent[3].push_back(tangent_rng.below(2) != 0 ? 1.0f : -1.0f);
  }
  return m;
}

FrameConstants Workload::frame() const {
  FrameConstants f;
  if (scene.influences > 0) {
    f.bones = mesh.palette.data();
    f.bone_count = mesh.palette.size();
  }
  f.world = world;
  f.view = view;
  f.projection = projection;
  f.texture = texture;
  if (scene.morph.targets > 0) {
    f.morph_weights = morph_weights.data();
    f.morph_weight_count = morph_weights.size();
  }
  return f;
}

namespace {

glm::mat4 linearSphereMap(Handedness h, float scale) {
  SphereMapLayout layout;
  layout.handedness = h;
  layout.scale = scale;
  glm::mat4 m(1.0f);
  sphereMapMatrix(layout, &m);
  return m;
}

}  // namespace

Workload defaultTorusScene() {
  Workload w;
  w.name = "torus (article)";
  w.mesh = makeTorus();
  w.scene.texgen = TexGen::kReflection;
  w.scene.viewer = Viewer::kLocal;
  w.scene.handedness = Handedness::kLeft;
  w.scene.normalize = true;
  w.scene.texcoord_count = 2;
  w.scene.outputs = kOutputPosition | kOutputTexcoord;
  w.scene.precision = Precision::kRefined;
  w.world = glm::rotate(glm::mat4(1.0f), 0.6f, glm::vec3(1, 0, 0));
  w.view = glm::lookAtLH(glm::vec3(0, 0.8f, -4.0f), glm::vec3(0), glm::vec3(0, 1, 0));
  w.projection = glm::perspectiveLH_ZO(0.9f, 4.0f / 3.0f, 0.1f, 100.0f);
  w.texture = linearSphereMap(Handedness::kLeft, 0.25f);
  return w;
}

Workload skinnedScene(size_t vertices, uint32_t bones, uint32_t influences, uint64_t seed) {
  Workload w;
  w.name = "skinned synthetic";
  w.mesh = makeSkinned(vertices, bones, influences, seed);
  w.scene.influences = w.mesh.influences;
  w.scene.bone_count = w.mesh.influences > 0 ? w.mesh.bone_count : 0;
  w.scene.index_type = w.mesh.bone_count <= 256 ? IndexType::kU8 : IndexType::kU16;
  w.scene.texgen = TexGen::kReflection;
  w.scene.viewer = Viewer::kLocal;
  w.scene.normalize = true;
  w.scene.texcoord_count = 2;
  w.scene.outputs = kOutputPosition | kOutputTexcoord;
  w.scene.precision = Precision::kRefined;
  w.view = glm::lookAtLH(glm::vec3(0.5f, 1.0f, -5.0f), glm::vec3(0), glm::vec3(0, 1, 0));
  w.projection = glm::perspectiveLH_ZO(0.9f, 16.0f / 9.0f, 0.1f, 100.0f);
  w.texture = linearSphereMap(Handedness::kLeft, 0.25f);
  return w;
}

}  // namespace vertexpipe::meshdata
