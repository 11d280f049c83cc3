// SPDX-License-Identifier: MIT
// The reference stages, one function each, as docs/semantics.md states them. Plain GLM in T
// with ordinary IEEE operations; the only tricks are the power-of-two prescaling that keeps
// lengths finite and exact over the whole float range.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "vertexpipe/reference.h"

namespace vertexpipe::reference {
namespace {

template <class T>
bool allFinite(const Vec3<T>& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

template <class T>
Vec3<T> quietNaN3() {
  const T nan = std::numeric_limits<T>::quiet_NaN();
  return Vec3<T>(nan, nan, nan);
}

// Multiplies v by 2^-e with e the binary exponent of its largest |component|, so the largest
// becomes [1, 2): exact (a power of two only changes exponents, barring the denormal results
// that a component far below the largest may get, which cannot change the length), and the
// squares that follow can neither overflow nor underflow. v must be finite and non-zero.
template <class T>
Vec3<T> scaleToUnitExponent(const Vec3<T>& v) {
  const T largest = std::fmax(std::fabs(v.x), std::fmax(std::fabs(v.y), std::fabs(v.z)));
  const int exponent = std::ilogb(largest);
  return Vec3<T>(std::ldexp(v.x, -exponent), std::ldexp(v.y, -exponent),
                 std::ldexp(v.z, -exponent));
}

Mat4<double> affine(const glm::mat4& m) {
  Mat4<double> a(m);
  // GLM indexes [column][row]; row 3 is the projective row that affine matrices do not have.
  a[0][3] = 0.0;
  a[1][3] = 0.0;
  a[2][3] = 0.0;
  a[3][3] = 1.0;
  return a;
}

}  // namespace

template <class T>
Mat4<T> modelViewMatrix(const glm::mat4& view, const glm::mat4& model) {
  // The product is formed in T from the float inputs (widened exactly for double).
  return Mat4<T>(affine(view)) * Mat4<T>(affine(model));
}

glm::dmat3 cofactorMatrix(const glm::dmat3& m) {
  // m^-1 has rows (b x c, c x a, a x b) / det for columns a, b, c; so det * m^-T has them as
  // columns. No division: defined for singular m, where it still spans the surviving normal.
  return glm::dmat3(glm::cross(m[1], m[2]), glm::cross(m[2], m[0]), glm::cross(m[0], m[1]));
}

glm::dmat3 normalMatrix(const glm::dmat3& model_view, NormalMatrixMode mode) {
  if (mode == NormalMatrixMode::kBoneMatrix) return model_view;
  const double det = glm::determinant(model_view);
  if (det == 0.0) return cofactorMatrix(model_view);
  const glm::dmat3 inverse_transpose = glm::transpose(glm::inverse(model_view));
  // An inverse that does not fit in float (a bone scaled by 1e-39, say) would become Inf in
  // the float palette; the cofactor matrix has the same direction and stays finite.
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) {
      if (std::fabs(inverse_transpose[c][r]) > double{FLT_MAX}) return cofactorMatrix(model_view);
    }
  }
  return inverse_transpose;
}

template <class T>
Vec3<T> morphDelta(const SceneDesc& scene, const InputStreams& in, size_t k,
                   MorphAttribute attribute, size_t vertex) {
  const MorphTarget& target = in.morph_targets[k];
  const Stream<const float>* delta = attribute == MorphAttribute::kPosition ? target.position
                                     : attribute == MorphAttribute::kNormal ? target.normal
                                                                            : target.tangent;
  size_t element = vertex;
  if (scene.morph.form == MorphForm::kSparse) {
    const uint32_t* begin = target.index.data;
    const uint32_t* end = begin + target.index.size;
    const uint32_t* entry = std::lower_bound(begin, end, vertex);
    if (entry == end || *entry != vertex) return Vec3<T>(0);
    element = static_cast<size_t>(entry - begin);
  }
  return Vec3<T>(delta[0][element], delta[1][element], delta[2][element]);
}

template <class T>
Vec3<T> morphAttribute(const SceneDesc& scene, const Frame<T>& frame, const InputStreams& in,
                       MorphAttribute attribute, size_t vertex, const Vec3<T>& base) {
  Vec3<T> sum = base;
  for (size_t k = 0; k < frame.morph_weight.size(); ++k) {
    const T w = frame.morph_weight[k];
    if (w == T{0}) continue;
    const Vec3<T> d = morphDelta<T>(scene, in, k, attribute, vertex);
    // Component by component, one product and one sum each: no fused multiply-add.
    sum = Vec3<T>(sum.x + w * d.x, sum.y + w * d.y, sum.z + w * d.z);
  }
  return sum;
}

uint32_t clampBoneIndex(uint32_t index, size_t bone_count) {
  const size_t last = bone_count - 1;
  return index > last ? static_cast<uint32_t>(last) : index;
}

uint32_t readBoneIndex(const SceneDesc& scene, const InputStreams& in, uint32_t j, size_t vertex) {
  if (scene.index_type == IndexType::kU16) return in.bone_index_u16[j][vertex];
  return in.bone_index_u8[j][vertex];
}

template <class T>
T implicitLastWeight(const T* stored, uint32_t stored_count) {
  T sum = 0;
  for (uint32_t j = 0; j < stored_count; ++j) sum += stored[j];
  return T{1} - sum;
}

template <class T>
Influences<T> readInfluences(const SceneDesc& scene, const InputStreams& in, size_t vertex,
                             size_t bone_count) {
  Influences<T> result;
  result.count = scene.influences;
  for (uint32_t j = 0; j < result.count; ++j) {
    result.bone[j] = clampBoneIndex(readBoneIndex(scene, in, j, vertex), bone_count);
  }
  const bool implicit_last = scene.weight_mode == WeightMode::kImplicitLast;
  const uint32_t stored = implicit_last && result.count > 0 ? result.count - 1 : result.count;
  for (uint32_t j = 0; j < stored; ++j) result.weight[j] = T(in.weight[j][vertex]);
  if (implicit_last && result.count > 0) {
    result.weight[stored] = implicitLastWeight(result.weight, stored);
  }
  return result;
}

template <class T>
Vec3<T> skinPosition(const Frame<T>& frame, const Influences<T>& influences, const Vec3<T>& p) {
  const Vec4<T> p1(p, T{1});
  if (influences.count == 0) return Vec3<T>(frame.skin[0] * p1);
  Vec3<T> sum(0);
  for (uint32_t j = 0; j < influences.count; ++j) {
    sum += influences.weight[j] * Vec3<T>(frame.skin[influences.bone[j]] * p1);
  }
  return sum;
}

template <class T>
Vec3<T> skinNormal(const Frame<T>& frame, const Influences<T>& influences, const Vec3<T>& n) {
  if (influences.count == 0) return frame.normal[0] * n;
  Vec3<T> sum(0);
  for (uint32_t j = 0; j < influences.count; ++j) {
    sum += influences.weight[j] * (frame.normal[influences.bone[j]] * n);
  }
  return sum;
}

template <class T>
Mat3<T> blendedLinear(const Frame<T>& frame, const Influences<T>& influences) {
  if (influences.count == 0) return Mat3<T>(frame.skin[0]);
  Mat3<T> sum(T{0});
  for (uint32_t j = 0; j < influences.count; ++j) {
    sum += influences.weight[j] * Mat3<T>(frame.skin[influences.bone[j]]);
  }
  return sum;
}

template <class T>
T tangentSign(T w, const Mat3<T>& blended, TangentSign mode) {
  if (mode == TangentSign::kCopy) return w;
  return glm::determinant(blended) < T{0} ? -w : w;
}

template <class T>
Vec3<T> orthogonalizeTangent(const Vec3<T>& t, const Vec3<T>& n) {
  const T nn = glm::dot(n, n);
  const T s = nn == T{0} ? T{0} : glm::dot(n, t) / nn;
  const Vec3<T> p = t - s * n;
  if (!allFinite(p)) return quietNaN3<T>();
  const auto largest = [](const Vec3<T>& v) {
    return std::fmax(std::fabs(v.x), std::fmax(std::fabs(v.y), std::fabs(v.z)));
  };
  if (largest(p) < T{1e-6f} * largest(t)) return Vec3<T>(0);
  return p;
}

template <class T>
Vec3<T> bitangentOf(const Vec3<T>& n, const Vec3<T>& t, T w) {
  return glm::cross(n, t) * w;
}

template <class T>
Vec3<T> normalizeOrZero(const Vec3<T>& v) {
  if (!allFinite(v)) return quietNaN3<T>();
  if (v.x == 0 && v.y == 0 && v.z == 0) return Vec3<T>(0);
  const Vec3<T> scaled = scaleToUnitExponent(v);
  return scaled / std::sqrt(glm::dot(scaled, scaled));
}

template <class T>
Vec3<T> forwardAxis(Handedness handedness) {
  return Vec3<T>(0, 0, handedness == Handedness::kLeft ? T{1} : T{-1});
}

template <class T>
Vec3<T> reflectVector(const Vec3<T>& i, const Vec3<T>& n) {
  return i - (T{2} * glm::dot(n, i)) * n;
}

template <class T>
Vec3<T> reflectLocalViewer(const Vec3<T>& p_c, const Vec3<T>& n_c) {
  // The camera sits at the origin of camera space, so nrm(p_c) is the eye-to-vertex direction.
  return reflectVector(normalizeOrZero(p_c), n_c);
}

template <class T>
Vec3<T> reflectOrthogonalViewer(const Vec3<T>& n_c, Handedness handedness) {
  return reflectVector(forwardAxis<T>(handedness), n_c);
}

template <class T>
Vec2<T> sphereMapCoordinates(const Vec3<T>& r, Handedness handedness) {
  const bool left = handedness == Handedness::kLeft;
  // The half vector between R and the direction back to the viewer (-f); its length is m / 2.
  const Vec3<T> h(r.x, r.y, left ? T{1} - r.z : r.z + T{1});
  if (!allFinite(h)) return Vec2<T>(std::numeric_limits<T>::quiet_NaN());
  // R exactly along the forward axis: every direction is as good, the centre is the decision.
  if (h.x == 0 && h.y == 0 && h.z == 0) return Vec2<T>(T{0.5});
  const Vec3<T> scaled = scaleToUnitExponent(h);
  // rx / m = scaled.x / (2 |scaled|): the power of two cancels between numerator and length.
  const T m = T{2} * std::sqrt(glm::dot(scaled, scaled));
  const T s = scaled.x / m + T{0.5};
  const T t = left ? T{0.5} - scaled.y / m : scaled.y / m + T{0.5};
  return Vec2<T>(s, t);
}

template <class T>
Vec4<T> generateTexcoord(const SceneDesc& scene, const Vec3<T>& p_c, const Vec3<T>& n_c,
                         const Vec2<T>& uv) {
  const auto reflection = [&]() {
    return scene.viewer == Viewer::kLocal ? reflectLocalViewer(p_c, n_c)
                                          : reflectOrthogonalViewer(n_c, scene.handedness);
  };
  switch (scene.texgen) {
    case TexGen::kNone:
      return Vec4<T>(0);
    case TexGen::kPassThrough:
      // Direct3D pads a 2D coordinate to (u, v, 1, 0): a 2D offset lives in the third column.
      return Vec4<T>(uv, T{1}, T{0});
    case TexGen::kCameraSpaceNormal:
      return Vec4<T>(n_c, T{1});
    case TexGen::kCameraSpacePosition:
      return Vec4<T>(p_c, T{1});
    case TexGen::kReflection:
      return Vec4<T>(reflection(), T{1});
    case TexGen::kSphereMap:
      return Vec4<T>(sphereMapCoordinates(reflection(), scene.handedness), T{0}, T{1});
  }
  return Vec4<T>(0);
}

template <class T>
Vec4<T> applyTextureMatrix(const Mat4<T>& texture, const Vec4<T>& t, uint32_t count, bool projected,
                           bool divide_per_vertex) {
  const Vec4<T> full = texture * t;
  Vec4<T> out(0);
  for (uint32_t c = 0; c < count; ++c) out[c] = full[c];
  if (projected && divide_per_vertex) {
    const T divisor = out[count - 1];
    for (uint32_t c = 0; c + 1 < count; ++c) out[c] = out[c] / divisor;
    out[count - 1] = T{1};
  }
  return out;
}

template <class T>
Vec4<T> clipPosition(const Mat4<T>& projection, const Vec3<T>& p_c) {
  return projection * Vec4<T>(p_c, T{1});
}

template <class T>
void growBox(Box<T>* box, const Vec3<T>& p_c) {
  for (int c = 0; c < 3; ++c) {
    if (std::isnan(p_c[c])) continue;
    box->min[c] = std::min(box->min[c], p_c[c]);
    box->max[c] = std::max(box->max[c], p_c[c]);
  }
}

bool sceneNeedsNormal(const SceneDesc& scene) {
  const bool texgen_reads_normal = scene.texgen == TexGen::kCameraSpaceNormal ||
                                   scene.texgen == TexGen::kReflection ||
                                   scene.texgen == TexGen::kSphereMap;
  const bool tangent = (scene.outputs & (kOutputTangent | kOutputBitangent)) != 0;
  const bool tangent_reads_normal =
      (scene.outputs & kOutputBitangent) != 0 || (tangent && scene.orthogonalize_tangent);
  return (scene.outputs & kOutputNormal) != 0 || texgen_reads_normal || tangent_reads_normal;
}

#define VERTEXPIPE_REFERENCE_INSTANTIATE_STAGES(T)                                                 \
  template Mat4<T> modelViewMatrix<T>(const glm::mat4&, const glm::mat4&);                         \
  template T implicitLastWeight<T>(const T*, uint32_t);                                            \
  template Influences<T> readInfluences<T>(const SceneDesc&, const InputStreams&, size_t, size_t); \
  template Vec3<T> skinPosition<T>(const Frame<T>&, const Influences<T>&, const Vec3<T>&);         \
  template Vec3<T> skinNormal<T>(const Frame<T>&, const Influences<T>&, const Vec3<T>&);           \
  template Mat3<T> blendedLinear<T>(const Frame<T>&, const Influences<T>&);                        \
  template T tangentSign<T>(T, const Mat3<T>&, TangentSign);                                       \
  template Vec3<T> orthogonalizeTangent<T>(const Vec3<T>&, const Vec3<T>&);                        \
  template Vec3<T> bitangentOf<T>(const Vec3<T>&, const Vec3<T>&, T);                              \
  template Vec3<T> normalizeOrZero<T>(const Vec3<T>&);                                             \
  template Vec3<T> forwardAxis<T>(Handedness);                                                     \
  template Vec3<T> reflectVector<T>(const Vec3<T>&, const Vec3<T>&);                               \
  template Vec3<T> reflectLocalViewer<T>(const Vec3<T>&, const Vec3<T>&);                          \
  template Vec3<T> reflectOrthogonalViewer<T>(const Vec3<T>&, Handedness);                         \
  template Vec2<T> sphereMapCoordinates<T>(const Vec3<T>&, Handedness);                            \
  template Vec4<T> generateTexcoord<T>(const SceneDesc&, const Vec3<T>&, const Vec3<T>&,           \
                                       const Vec2<T>&);                                            \
  template Vec4<T> applyTextureMatrix<T>(const Mat4<T>&, const Vec4<T>&, uint32_t, bool, bool);    \
  template Vec4<T> clipPosition<T>(const Mat4<T>&, const Vec3<T>&);                                \
  template void growBox<T>(Box<T>*, const Vec3<T>&);                                               \
  template Vec3<T> morphDelta<T>(const SceneDesc&, const InputStreams&, size_t, MorphAttribute,    \
                                 size_t);                                                          \
  template Vec3<T> morphAttribute<T>(const SceneDesc&, const Frame<T>&, const InputStreams&,       \
                                     MorphAttribute, size_t, const Vec3<T>&);

VERTEXPIPE_REFERENCE_INSTANTIATE_STAGES(float)
VERTEXPIPE_REFERENCE_INSTANTIATE_STAGES(double)
#undef VERTEXPIPE_REFERENCE_INSTANTIATE_STAGES

}  // namespace vertexpipe::reference
