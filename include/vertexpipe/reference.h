// SPDX-License-Identifier: MIT
// The scalar reference pipeline: plain GLM code, one function per stage, not fused, templated
// on float and double. It is the oracle of the accuracy tests (double) and the baseline of the
// benchmark (float). It follows docs/semantics.md literally and shares no code with the SIMD
// kernels. It is built without fused multiply-add contraction.
//
// The reference trusts its inputs (run the Plan's bind() or scanSkinning() to check them),
// except that it clamps bone indices exactly as the kernels do. It ignores
// SceneDesc::precision: it computes in T with ordinary IEEE operations.
//
// The entry points below are the whole-pipeline interface used by tests, bench and tools;
// the per-stage functions are declared after them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::reference {

// The box of the positions P_c of a range (SceneDesc::bounds), as vertexpipe::Bounds defines
// it: componentwise minimum and maximum, NaN components ignored, zero bounds +0, an empty range
// min = +Inf and max = -Inf.
template <class T>
struct Box {
  glm::vec<3, T> min{std::numeric_limits<T>::infinity()};
  glm::vec<3, T> max{-std::numeric_limits<T>::infinity()};
};

// Output arrays in precision T, laid out like OutputStreams: component c of vertex i is
// position[c][i] and so on. Null arrays are not written. Indexed by absolute vertex index.
template <class T>
struct OutputArrays {
  T* position[3] = {};
  T* clip[4] = {};
  T* normal[3] = {};
  T* texcoord[4] = {};
  T* tangent[4] = {};
  T* bitangent[3] = {};
  Box<T>* bounds = nullptr;  // SceneDesc::bounds == kCamera: the box of the range's P_c
};

// The frame's constants prepared in precision T: view folded into the palette (or the world
// matrix), normal matrices per the scene's NormalMatrixMode (with the cofactor fallback).
template <class T>
struct Frame {
  std::vector<glm::mat<4, 4, T>> skin;    // view * bone[i] (influences > 0) or view * world
  std::vector<glm::mat<3, 3, T>> normal;  // normal matrix of each entry of `skin`
  glm::mat<4, 4, T> projection{1};
  glm::mat<4, 4, T> texture{1};
  std::vector<T> morph_weight;  // one per morph target (FrameConstants::morph_weights)
};

// skin[i] = modelViewMatrix<T>(view, bone[i]) (or of the world matrix when influences == 0);
// normal[i] = normalMatrix() of the same product formed in double, then rounded to T, as the
// plan prepares its palette. Reads frame.bone_count bones.
template <class T>
Frame<T> prepareFrame(const SceneDesc& scene, const FrameConstants& frame);

// Runs every stage the scene asks for on vertices [first, first + count), writing the
// outputs the scene lists into `out` (each array needs first + count elements) and, with
// bounds, the range's box to *out.bounds (started empty).
template <class T>
void run(const SceneDesc& scene, const Frame<T>& frame, const InputStreams& in, size_t first,
         size_t count, const OutputArrays<T>& out);

// Owning output storage for run(): allocates the arrays the scene's outputs need.
template <class T>
struct OutputBuffers {
  std::vector<T> position[3], clip[4], normal[3], texcoord[4], tangent[4], bitangent[3];
  void allocate(const SceneDesc& scene, size_t vertex_count);
  OutputArrays<T> arrays();
};

// ---------------------------------------------------------------------------------------------
// The stages, in pipeline order. run() calls them once per vertex; tests call them directly.
// Vectors are glm::vec<N, T>; every input value a stage reads from a stream is a float widened
// to T.

template <class T>
using Vec2 = glm::vec<2, T>;
template <class T>
using Vec3 = glm::vec<3, T>;
template <class T>
using Vec4 = glm::vec<4, T>;
template <class T>
using Mat3 = glm::mat<3, 3, T>;
template <class T>
using Mat4 = glm::mat<4, 4, T>;

// --- Frame preparation ------------------------------------------------------------------------

// `view * model` in T, with the last row of both taken as (0, 0, 0, 1): bone, world and view
// matrices are affine by contract, and a stray last row must not leak into the top three rows.
template <class T>
Mat4<T> modelViewMatrix(const glm::mat4& view, const glm::mat4& model);

// det(m) * m^-T: the columns are the cross products of m's columns (b x c, c x a, a x b). It
// points the way the inverse transpose points whenever that exists, and is finite always.
glm::dmat3 cofactorMatrix(const glm::dmat3& m);

// The normal matrix of a model-view 3x3, in double. kInverseTranspose: m^-T, or the cofactor
// matrix when det(m) == 0 or an entry of m^-T exceeds FLT_MAX in magnitude (it would not fit
// the float palette). kBoneMatrix: m itself.
glm::dmat3 normalMatrix(const glm::dmat3& model_view, NormalMatrixMode mode);

// --- Morph targets ----------------------------------------------------------------------------

// The attribute sets a morph target moves (kTangent: the tangent's x, y, z; w is not morphed).
enum class MorphAttribute { kPosition, kNormal, kTangent };

// The delta target `k` adds to `attribute` of `vertex`: its element for the vertex (dense), the
// element of the vertex's entry in its index list (sparse), or zero for a vertex a sparse
// target does not list.
template <class T>
Vec3<T> morphDelta(const SceneDesc& scene, const InputStreams& in, size_t k,
                   MorphAttribute attribute, size_t vertex);

// base + sum_k w_k delta_k for the targets of non-zero weight, k ascending, summed from base in
// T: ((base + w_0 d_0) + w_1 d_1) + ... A target of weight 0 is skipped (adding 0 * d would
// differ only in the sign of a zero result). Not renormalized.
template <class T>
Vec3<T> morphAttribute(const SceneDesc& scene, const Frame<T>& frame, const InputStreams& in,
                       MorphAttribute attribute, size_t vertex, const Vec3<T>& base);

// --- Skinning ---------------------------------------------------------------------------------

// The influences of one vertex, read and resolved: indices clamped, implicit weight filled in.
template <class T>
struct Influences {
  uint32_t count = 0;  // 0..8; 0 means the single model-view matrix frame.skin[0], no weight
  uint32_t bone[kMaxInfluences] = {};
  T weight[kMaxInfluences] = {};
};

// An index at or past the palette clamps to the last bone (bone_count >= 1).
uint32_t clampBoneIndex(uint32_t index, size_t bone_count);

// Bone index of influence `j` of `vertex`, unclamped, from the u8 or u16 stream the scene names.
uint32_t readBoneIndex(const SceneDesc& scene, const InputStreams& in, uint32_t j, size_t vertex);

// The implied last weight 1 - (w[0] + w[1] + ...), summed left to right in T; 1 when
// stored_count == 0. Never clamped: stored weights above 1 give a negative last weight.
template <class T>
T implicitLastWeight(const T* stored, uint32_t stored_count);

// Reads scene.influences influences of `vertex`: indices clamped to `bone_count`, weights as
// stored (explicit) or with the last one implied (implicit last). Never renormalised.
template <class T>
Influences<T> readInfluences(const SceneDesc& scene, const InputStreams& in, size_t vertex,
                             size_t bone_count);

// Camera-space position: sum_j w_j * (skin[bone_j] * [p, 1]).xyz, j ascending; with no
// influences, (skin[0] * [p, 1]).xyz.
template <class T>
Vec3<T> skinPosition(const Frame<T>& frame, const Influences<T>& influences, const Vec3<T>& p);

// Camera-space normal before normalization: sum_j w_j * normal[bone_j] * n (or normal[0] * n).
template <class T>
Vec3<T> skinNormal(const Frame<T>& frame, const Influences<T>& influences, const Vec3<T>& n);

// The blended 3x3 that transforms tangents: sum_j w_j * M[i_j], M the upper 3x3 of skin[i]
// (the model-view matrix itself, not its normal matrix); with no influences, that of skin[0].
template <class T>
Mat3<T> blendedLinear(const Frame<T>& frame, const Influences<T>& influences);

// --- Tangents (docs/semantics.md, section 3a) -------------------------------------------------

// The tangent's handedness after the transform: kCopy gives w; kFlipWhenMirrored gives -w (the
// sign flipped, NaN included) when det(blended) < 0, else w.
template <class T>
T tangentSign(T w, const Mat3<T>& blended, TangentSign mode);

// Gram-Schmidt: p = t - (n . t / n . n) n (n = 0 leaves t); zero when the largest |component| of
// p is below 1e-6 times that of t (t along n, or t zero); (NaN, NaN, NaN) when p has an Inf or
// NaN component.
template <class T>
Vec3<T> orthogonalizeTangent(const Vec3<T>& t, const Vec3<T>& n);

// cross(n, t) * w.
template <class T>
Vec3<T> bitangentOf(const Vec3<T>& n, const Vec3<T>& t, T w);

// --- Normalization ----------------------------------------------------------------------------

// v / |v| with the project's rules: (0,0,0) stays (0,0,0); any Inf or NaN component gives
// (NaN, NaN, NaN). The length is taken after an exact power-of-two scaling by the largest
// |component|, so no finite input overflows or underflows (1e-30 and 1e30 included).
template <class T>
Vec3<T> normalizeOrZero(const Vec3<T>& v);

// --- Generated texture coordinate -------------------------------------------------------------

// The forward axis f of the camera: (0,0,1) left-handed, (0,0,-1) right-handed.
template <class T>
Vec3<T> forwardAxis(Handedness handedness);

// reflect(i, n) = i - 2 (n . i) n.
template <class T>
Vec3<T> reflectVector(const Vec3<T>& i, const Vec3<T>& n);

// Local viewer: reflect(normalizeOrZero(p_c), n_c), the eye-to-vertex direction reflected. A
// vertex at the eye (p_c = 0) gives R = 0.
template <class T>
Vec3<T> reflectLocalViewer(const Vec3<T>& p_c, const Vec3<T>& n_c);

// Orthogonal viewer: reflect(f, n_c); left-handed (-2 nz nx, -2 nz ny, 1 - 2 nz^2).
template <class T>
Vec3<T> reflectOrthogonalViewer(const Vec3<T>& n_c, Handedness handedness);

// The exact sphere-map (s, t) of a reflection vector. Right-handed (GL_SPHERE_MAP):
// m = 2 |(rx, ry, rz + 1)|, s = rx / m + 1/2, t = ry / m + 1/2. Left-handed: m = 2 |(rx, ry,
// 1 - rz)| and t = 1/2 - ry / m (v points down). m == 0 gives (1/2, 1/2); the length is
// prescaled like normalizeOrZero(), so a huge finite R does not overflow. A non-finite R
// gives (NaN, NaN).
template <class T>
Vec2<T> sphereMapCoordinates(const Vec3<T>& r, Handedness handedness);

// The coordinate t fed to the texture matrix, per scene.texgen (docs/semantics.md section 3):
// pass-through (u, v, 1, 0); camera normal (n_c, 1); camera position (p_c, 1); reflection
// (R, 1) per scene.viewer; sphere map (s, t, 0, 1) of R per scene.viewer. `n_c` is the normal
// after the normalize stage (raw when the scene does not normalize). kNone gives (0, 0, 0, 0).
template <class T>
Vec4<T> generateTexcoord(const SceneDesc& scene, const Vec3<T>& p_c, const Vec3<T>& n_c,
                         const Vec2<T>& uv);

// --- Texture matrix and clip position ---------------------------------------------------------

// texture * t, keeping components 0..count-1 (count 2..4); the others are returned as 0 and
// run() does not write them. projected && divide_per_vertex: components 0..count-2 are divided
// by component count-1 (IEEE: a zero divisor gives Inf or NaN) and component count-1 becomes 1.
// projected alone changes nothing here: the divisor is emitted for the rasterizer.
template <class T>
Vec4<T> applyTextureMatrix(const Mat4<T>& texture, const Vec4<T>& t, uint32_t count, bool projected,
                           bool divide_per_vertex);

// projection * [p_c, 1], all four components.
template <class T>
Vec4<T> clipPosition(const Mat4<T>& projection, const Vec3<T>& p_c);

// Grows `box` to contain p_c, component by component; a NaN component leaves its axis alone.
template <class T>
void growBox(Box<T>* box, const Vec3<T>& p_c);

// Whether the scene computes N_c at all: it outputs normals, its texgen reads them, or its
// tangent stage does (orthogonalization, bitangent).
bool sceneNeedsNormal(const SceneDesc& scene);

}  // namespace vertexpipe::reference
