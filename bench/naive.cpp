// SPDX-License-Identifier: MIT
#include "naive.h"

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>

namespace vertexpipe::bench {
namespace {

// The generated coordinate, written the straightforward way (no zero-length guards: the
// programmer's first version does not have them either).
glm::vec4 texgen(const SceneDesc& scene, const glm::vec3& p, const glm::vec3& n,
                 const glm::vec2& uv) {
  const glm::vec3 forward(0.0f, 0.0f, scene.handedness == Handedness::kLeft ? 1.0f : -1.0f);
  auto reflection = [&] {
    return scene.viewer == Viewer::kLocal ? glm::reflect(glm::normalize(p), n)
                                          : glm::reflect(forward, n);
  };
  switch (scene.texgen) {
    case TexGen::kNone:
      return glm::vec4(0.0f);
    case TexGen::kPassThrough:
      return glm::vec4(uv, 1.0f, 0.0f);
    case TexGen::kCameraSpaceNormal:
      return glm::vec4(n, 1.0f);
    case TexGen::kCameraSpacePosition:
      return glm::vec4(p, 1.0f);
    case TexGen::kReflection:
      return glm::vec4(reflection(), 1.0f);
    case TexGen::kSphereMap: {
      const glm::vec3 r = reflection();
      if (scene.handedness == Handedness::kLeft) {
        const float m = 2.0f * glm::length(glm::vec3(r.x, r.y, 1.0f - r.z));
        return glm::vec4(r.x / m + 0.5f, 0.5f - r.y / m, 0.0f, 1.0f);
      }
      const float m = 2.0f * glm::length(glm::vec3(r.x, r.y, r.z + 1.0f));
      return glm::vec4(r.x / m + 0.5f, r.y / m + 0.5f, 0.0f, 1.0f);
    }
  }
  return glm::vec4(0.0f);
}

template <int kInfluences>
void runLoop(const SceneDesc& scene, const NaiveVertex* in, NaiveOutput* out, size_t n,
             const glm::mat4* skin, const glm::mat3* normal, const glm::mat4& texture) {
  const bool needs_normal = scene.texgen == TexGen::kCameraSpaceNormal ||
                            scene.texgen == TexGen::kReflection ||
                            scene.texgen == TexGen::kSphereMap;
  const bool wants_texcoord = (scene.outputs & kOutputTexcoord) != 0;
  for (size_t i = 0; i < n; ++i) {
    const NaiveVertex& v = in[i];
    glm::mat4 m = skin[0];
    glm::mat3 nm = normal[0];
    if constexpr (kInfluences > 0) {
      m = v.weights[0] * skin[v.bones[0]];
      nm = v.weights[0] * normal[v.bones[0]];
      for (int j = 1; j < kInfluences; ++j) {
        m += v.weights[j] * skin[v.bones[j]];
        nm += v.weights[j] * normal[v.bones[j]];
      }
    }
    const glm::vec3 p = glm::vec3(m * glm::vec4(v.position, 1.0f));
    out[i].position = p;
    if (wants_texcoord) {
      glm::vec3 nc(0.0f);
      if (needs_normal) {
        nc = nm * v.normal;
        if (scene.normalize) nc = glm::normalize(nc);
      }
      out[i].uv = glm::vec2(texture * texgen(scene, p, nc, v.uv));
    }
  }
}

}  // namespace

bool NaiveLoop::supports(const SceneDesc& scene, const meshdata::MeshData& mesh) {
  const uint32_t allowed = kOutputPosition | kOutputTexcoord;
  const bool skin_ok = scene.influences == 0 ||
                       (scene.weight_mode == WeightMode::kExplicit && scene.bone_count <= 256 &&
                        scene.normal_matrix == NormalMatrixMode::kInverseTranspose &&
                        scene.influences <= 4 && scene.influences <= mesh.influences);
  const bool texcoord_ok =
      (scene.outputs & kOutputTexcoord) == 0 ||
      (scene.texcoord_count == 2 && !scene.projected && scene.texgen != TexGen::kNone);
  return (scene.outputs & kOutputPosition) != 0 && (scene.outputs & ~allowed) == 0 && skin_ok &&
         texcoord_ok;
}

NaiveLoop::NaiveLoop(const SceneDesc& scene, const meshdata::MeshData& mesh,
                     const FrameConstants& frame)
    : scene_(scene), texture_(frame.texture) {
  const size_t n = mesh.vertexCount();
  in_.resize(n);
  out_.assign(n, NaiveOutput{});
  for (size_t i = 0; i < n; ++i) {
    NaiveVertex& v = in_[i];
    for (int c = 0; c < 3; ++c) {
      v.position[c] = mesh.position[c][i];
      v.normal[c] = mesh.normal[c].empty() ? 0.0f : mesh.normal[c][i];
    }
    for (int c = 0; c < 2; ++c) v.uv[c] = mesh.texcoord[c].empty() ? 0.0f : mesh.texcoord[c][i];
    for (uint32_t j = 0; j < 4; ++j) {
      const bool used = j < scene.influences;
      v.bones[j] = used ? mesh.index_u8[j][i] : 0;
      v.weights[static_cast<int>(j)] = used ? mesh.weight[j][i] : 0.0f;
    }
  }
  if (scene.influences == 0) {
    skin_.push_back(frame.view * frame.world);
  } else {
    for (size_t b = 0; b < frame.bone_count; ++b) skin_.push_back(frame.view * frame.bones[b]);
  }
  for (const glm::mat4& m : skin_) normal_.push_back(glm::inverseTranspose(glm::mat3(m)));
}

void NaiveLoop::run() {
  using Loop = void (*)(const SceneDesc&, const NaiveVertex*, NaiveOutput*, size_t,
                        const glm::mat4*, const glm::mat3*, const glm::mat4&);
  static constexpr Loop kLoops[] = {runLoop<0>, runLoop<1>, runLoop<2>, runLoop<3>, runLoop<4>};
  kLoops[scene_.influences < 4 ? scene_.influences : 4](scene_, in_.data(), out_.data(), in_.size(),
                                                        skin_.data(), normal_.data(), texture_);
}

void NaiveLoop::copyOutputs(const OutputStreams& out) const {
  for (size_t i = 0; i < out_.size(); ++i) {
    for (int c = 0; c < 3; ++c)
      if (out.position[c].data != nullptr) out.position[c].data[i] = out_[i].position[c];
    for (int c = 0; c < 2; ++c)
      if (out.texcoord[c].data != nullptr) out.texcoord[c].data[i] = out_[i].uv[c];
  }
}

// Whole structs: the loop touches every cache line of both arrays whatever it uses.
double NaiveLoop::bytesPerVertex() const { return sizeof(NaiveVertex) + sizeof(NaiveOutput); }

}  // namespace vertexpipe::bench
