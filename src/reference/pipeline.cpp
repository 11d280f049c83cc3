// SPDX-License-Identifier: MIT
// The whole reference pipeline: prepare the frame once, then run the stages of stages.cpp one
// vertex at a time, in the order docs/semantics.md gives them.
#include <glm/mat3x3.hpp>

#include "vertexpipe/reference.h"

namespace vertexpipe::reference {
namespace {

template <class T, size_t N>
Vec3<T> readVec3(const Stream<const float> (&streams)[N], size_t vertex) {
  return Vec3<T>(streams[0][vertex], streams[1][vertex], streams[2][vertex]);
}

template <class T, int N>
void writeComponents(T* const (&arrays)[N], size_t vertex, const glm::vec<N, T>& value,
                     uint32_t count = N) {
  for (uint32_t c = 0; c < count; ++c) {
    if (arrays[c] != nullptr) arrays[c][vertex] = value[c];
  }
}

template <class T>
void addEntry(Frame<T>* prepared, const glm::mat4& view, const glm::mat4& model,
              NormalMatrixMode mode) {
  prepared->skin.push_back(modelViewMatrix<T>(view, model));
  // Normal matrices always come from the double product, whatever T is: the decision that
  // singular and near-singular bones are judged in double, as the plan does per frame.
  const glm::dmat3 linear(modelViewMatrix<double>(view, model));
  prepared->normal.push_back(Mat3<T>(normalMatrix(linear, mode)));
}

}  // namespace

template <class T>
Frame<T> prepareFrame(const SceneDesc& scene, const FrameConstants& frame) {
  Frame<T> prepared;
  if (scene.influences == 0) {
    addEntry(&prepared, frame.view, frame.world, scene.normal_matrix);
  } else {
    prepared.skin.reserve(frame.bone_count);
    prepared.normal.reserve(frame.bone_count);
    for (size_t i = 0; i < frame.bone_count; ++i) {
      addEntry(&prepared, frame.view, frame.bones[i], scene.normal_matrix);
    }
  }
  prepared.projection = Mat4<T>(frame.projection);
  prepared.texture = Mat4<T>(frame.texture);
  for (size_t k = 0; k < scene.morph.targets; ++k) {
    prepared.morph_weight.push_back(T(frame.morph_weights[k]));
  }
  return prepared;
}

template <class T>
void run(const SceneDesc& scene, const Frame<T>& frame, const InputStreams& in, size_t first,
         size_t count, const OutputArrays<T>& out) {
  const bool needs_normal = sceneNeedsNormal(scene);
  const bool needs_texcoord = (scene.outputs & kOutputTexcoord) != 0;
  const bool tangents = (scene.outputs & (kOutputTangent | kOutputBitangent)) != 0;
  const bool bounds = scene.bounds == BoundsSpace::kCamera && out.bounds != nullptr;
  const bool morphed_positions = scene.morph.targets > 0 && scene.morph.positions;
  const bool morphed_normals = scene.morph.targets > 0 && scene.morph.normals;
  const bool morphed_tangents = scene.morph.targets > 0 && scene.morph.tangents;
  if (bounds) *out.bounds = Box<T>{};
  for (size_t v = first; v < first + count; ++v) {
    const Influences<T> influences = readInfluences<T>(scene, in, v, frame.skin.size());
    // Morph targets first, in object space: glTF's order.
    Vec3<T> p = readVec3<T>(in.position, v);
    if (morphed_positions) p = morphAttribute(scene, frame, in, MorphAttribute::kPosition, v, p);
    const Vec3<T> p_c = skinPosition(frame, influences, p);

    Vec3<T> n_c(0);
    if (needs_normal) {
      Vec3<T> n = readVec3<T>(in.normal, v);
      if (morphed_normals) {
        n = morphAttribute(scene, frame, in, MorphAttribute::kNormal, v, n);
        if (scene.morph.renormalize) n = normalizeOrZero(n);
      }
      n_c = skinNormal(frame, influences, n);
      if (scene.normalize) n_c = normalizeOrZero(n_c);
    }

    if (bounds) growBox(out.bounds, p_c);
    if (scene.outputs & kOutputPosition) writeComponents(out.position, v, p_c);
    if (scene.outputs & kOutputClip)
      writeComponents(out.clip, v, clipPosition(frame.projection, p_c));
    if (scene.outputs & kOutputNormal) writeComponents(out.normal, v, n_c);
    if (tangents) {
      const Mat3<T> blended = blendedLinear(frame, influences);
      Vec3<T> t = readVec3<T>(in.tangent, v);
      if (morphed_tangents) {
        t = morphAttribute(scene, frame, in, MorphAttribute::kTangent, v, t);
        if (scene.morph.renormalize) t = normalizeOrZero(t);
      }
      Vec3<T> t_c = blended * t;
      const T w = tangentSign(T(in.tangent[3][v]), blended, scene.tangent_sign);
      if (scene.orthogonalize_tangent) t_c = orthogonalizeTangent(t_c, n_c);
      if (scene.normalize_tangent) t_c = normalizeOrZero(t_c);
      if (scene.outputs & kOutputTangent) writeComponents(out.tangent, v, Vec4<T>(t_c, w));
      if (scene.outputs & kOutputBitangent) {
        writeComponents(out.bitangent, v, bitangentOf(n_c, t_c, w));
      }
    }
    if (needs_texcoord) {
      Vec2<T> uv(0);
      if (scene.texgen == TexGen::kPassThrough) {
        uv = Vec2<T>(in.texcoord[0][v], in.texcoord[1][v]);
      }
      const Vec4<T> t = generateTexcoord(scene, p_c, n_c, uv);
      const Vec4<T> t_out = applyTextureMatrix(frame.texture, t, scene.texcoord_count,
                                               scene.projected, scene.divide_per_vertex);
      writeComponents(out.texcoord, v, t_out, scene.texcoord_count);
    }
  }
  if (bounds) {
    // std::min keeps the first of two equal values: +0 and -0 would depend on vertex order.
    for (int c = 0; c < 3; ++c) {
      if (out.bounds->min[c] == T{0}) out.bounds->min[c] = T{0};
      if (out.bounds->max[c] == T{0}) out.bounds->max[c] = T{0};
    }
  }
}

template <class T>
void OutputBuffers<T>::allocate(const SceneDesc& scene, size_t vertex_count) {
  const auto size = [&](std::vector<T>* arrays, uint32_t n, bool wanted) {
    for (uint32_t c = 0; c < n; ++c) arrays[c].assign(wanted ? vertex_count : 0, T{0});
  };
  size(position, 3, (scene.outputs & kOutputPosition) != 0);
  size(clip, 4, (scene.outputs & kOutputClip) != 0);
  size(normal, 3, (scene.outputs & kOutputNormal) != 0);
  size(tangent, 4, (scene.outputs & kOutputTangent) != 0);
  size(bitangent, 3, (scene.outputs & kOutputBitangent) != 0);
  for (uint32_t c = 0; c < 4; ++c) {
    const bool wanted = (scene.outputs & kOutputTexcoord) != 0 && c < scene.texcoord_count;
    texcoord[c].assign(wanted ? vertex_count : 0, T{0});
  }
}

template <class T>
OutputArrays<T> OutputBuffers<T>::arrays() {
  const auto data = [](std::vector<T>& v) { return v.empty() ? nullptr : v.data(); };
  OutputArrays<T> a;
  for (int c = 0; c < 3; ++c) a.position[c] = data(position[c]);
  for (int c = 0; c < 4; ++c) a.clip[c] = data(clip[c]);
  for (int c = 0; c < 3; ++c) a.normal[c] = data(normal[c]);
  for (int c = 0; c < 4; ++c) a.texcoord[c] = data(texcoord[c]);
  for (int c = 0; c < 4; ++c) a.tangent[c] = data(tangent[c]);
  for (int c = 0; c < 3; ++c) a.bitangent[c] = data(bitangent[c]);
  return a;
}

template Frame<float> prepareFrame<float>(const SceneDesc&, const FrameConstants&);
template Frame<double> prepareFrame<double>(const SceneDesc&, const FrameConstants&);
template void run<float>(const SceneDesc&, const Frame<float>&, const InputStreams&, size_t, size_t,
                         const OutputArrays<float>&);
template void run<double>(const SceneDesc&, const Frame<double>&, const InputStreams&, size_t,
                          size_t, const OutputArrays<double>&);
template struct OutputBuffers<float>;
template struct OutputBuffers<double>;

}  // namespace vertexpipe::reference
