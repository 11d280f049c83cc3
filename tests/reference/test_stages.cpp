// SPDX-License-Identifier: MIT
// Hand-computed checks of every reference stage, in float and in double. Each expected value is
// worked out in the comment beside it from docs/semantics.md, so a flipped sign, a swapped
// matrix order or a different convention fails here rather than in an accuracy statistic.
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "vertexpipe/reference.h"

namespace vertexpipe::reference {
namespace {

// Tolerances for results that are exact in real arithmetic but pass through a few roundings.
template <class T>
constexpr T kTol = T(0);
template <>
constexpr float kTol<float> = 4e-7f;
template <>
constexpr double kTol<double> = 1e-15;

template <class T>
void expectNear(const Vec2<T>& got, const Vec2<T>& want, T tol = kTol<T>) {
  for (int c = 0; c < 2; ++c) EXPECT_NEAR(got[c], want[c], tol) << "component " << c;
}
template <class T>
void expectNear(const Vec3<T>& got, const Vec3<T>& want, T tol = kTol<T>) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], tol) << "component " << c;
}
template <class T>
void expectNear(const Vec4<T>& got, const Vec4<T>& want, T tol = kTol<T>) {
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], want[c], tol) << "component " << c;
}
template <class T>
void expectAllNaN(const Vec3<T>& v) {
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isnan(v[c])) << "component " << c;
}

template <class T>
class Stages : public ::testing::Test {};
using Precisions = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Stages, Precisions);

// --- Section 3's worked examples, left-handed -------------------------------------------------

TYPED_TEST(Stages, WorkedExampleFacingNormalReflectsBackAtTheViewer) {
  using T = TypeParam;
  // I = nrm(0,0,5) = (0,0,1); N.I = -1; R = I - 2(-1)N = (0,0,1) + 2(0,0,-1) = (0,0,-1).
  const Vec3<T> r = reflectLocalViewer(Vec3<T>(0, 0, 5), Vec3<T>(0, 0, -1));
  EXPECT_EQ(r, Vec3<T>(0, 0, -1));
}

TYPED_TEST(Stages, WorkedExampleTiltedNormal) {
  using T = TypeParam;
  // N.I = -0.8; R = (0,0,1) + 1.6 (0.6, 0, -0.8) = (0.96, 0, -0.28). The article's literal
  // reading (E camera-to-vertex) would give (-0.96, 0, 0.28).
  const Vec3<T> r = reflectLocalViewer(Vec3<T>(0, 0, 5), Vec3<T>(T(0.6), 0, T(-0.8)));
  expectNear(r, Vec3<T>(T(0.96), 0, T(-0.28)), 4 * kTol<T>);
}

TYPED_TEST(Stages, WorkedExamplesHoldForTheOrthogonalViewerOnTheAxis) {
  using T = TypeParam;
  // On the z axis the local eye direction is f itself, so both viewers agree.
  EXPECT_EQ(reflectOrthogonalViewer(Vec3<T>(0, 0, -1), Handedness::kLeft), Vec3<T>(0, 0, -1));
  expectNear(reflectOrthogonalViewer(Vec3<T>(T(0.6), 0, T(-0.8)), Handedness::kLeft),
             Vec3<T>(T(0.96), 0, T(-0.28)), 4 * kTol<T>);
}

// --- Reflection -------------------------------------------------------------------------------

TYPED_TEST(Stages, LocalViewerOffAxisMirrorsTheEyeDirection) {
  using T = TypeParam;
  // I = (3,0,4)/5 = (0.6, 0, 0.8); N = (0,0,-1): R = I - 2(-0.8)N = (0.6, 0, -0.8).
  expectNear(reflectLocalViewer(Vec3<T>(3, 0, 4), Vec3<T>(0, 0, -1)), Vec3<T>(T(0.6), 0, T(-0.8)));
  // The orthogonal viewer ignores the position: f = (0,0,1) reflects to (0,0,-1).
  EXPECT_EQ(reflectOrthogonalViewer(Vec3<T>(0, 0, -1), Handedness::kLeft), Vec3<T>(0, 0, -1));
}

TYPED_TEST(Stages, OrthogonalViewerMatchesTheClosedForms) {
  using T = TypeParam;
  const Vec3<T> n(T(0.36), T(0.48), T(-0.8));  // unit length
  // Left-handed, f = (0,0,1): (-2 nz nx, -2 nz ny, 1 - 2 nz^2).
  expectNear(reflectOrthogonalViewer(n, Handedness::kLeft),
             Vec3<T>(-2 * n.z * n.x, -2 * n.z * n.y, 1 - 2 * n.z * n.z));
  // Right-handed, f = (0,0,-1): f - 2(-nz) n = (2 nz nx, 2 nz ny, 2 nz^2 - 1).
  expectNear(reflectOrthogonalViewer(n, Handedness::kRight),
             Vec3<T>(2 * n.z * n.x, 2 * n.z * n.y, 2 * n.z * n.z - 1));
  // A right-handed normal facing the camera (+z) reflects back at the viewer (+z).
  EXPECT_EQ(reflectOrthogonalViewer(Vec3<T>(0, 0, 1), Handedness::kRight), Vec3<T>(0, 0, 1));
}

TYPED_TEST(Stages, ForwardAxisFollowsHandedness) {
  using T = TypeParam;
  EXPECT_EQ(forwardAxis<T>(Handedness::kLeft), Vec3<T>(0, 0, 1));
  EXPECT_EQ(forwardAxis<T>(Handedness::kRight), Vec3<T>(0, 0, -1));
}

TYPED_TEST(Stages, VertexAtTheEyeReflectsToZero) {
  using T = TypeParam;
  const Vec3<T> r = reflectLocalViewer(Vec3<T>(0), Vec3<T>(T(0.6), 0, T(-0.8)));
  EXPECT_EQ(r, Vec3<T>(0));
}

TYPED_TEST(Stages, ReflectionUsesTheRawNormalAsGiven) {
  using T = TypeParam;
  // N = (0,0,-2) is not unit: R = (0,0,1) - 2(-2)(0,0,-2) = (0,0,-7).
  EXPECT_EQ(reflectLocalViewer(Vec3<T>(0, 0, 5), Vec3<T>(0, 0, -2)), Vec3<T>(0, 0, -7));
}

TYPED_TEST(Stages, ReflectVectorFormula) {
  using T = TypeParam;
  // i - 2(n.i) n with n.i = 1*0 + 2*1 + 3*0 = 2: (1,2,3) - 4 (0,1,0) = (1,-2,3).
  EXPECT_EQ(reflectVector(Vec3<T>(1, 2, 3), Vec3<T>(0, 1, 0)), Vec3<T>(1, -2, 3));
}

// --- Normalization ----------------------------------------------------------------------------

TYPED_TEST(Stages, NormalizeOrdinaryVector) {
  using T = TypeParam;
  expectNear(normalizeOrZero(Vec3<T>(3, 0, -4)), Vec3<T>(T(0.6), 0, T(-0.8)));
}

TYPED_TEST(Stages, NormalizeZeroGivesZero) {
  using T = TypeParam;
  EXPECT_EQ(normalizeOrZero(Vec3<T>(0)), Vec3<T>(0));
  EXPECT_EQ(normalizeOrZero(Vec3<T>(T(-0.0), 0, T(-0.0))), Vec3<T>(0));
}

TYPED_TEST(Stages, NormalizeIsUnitOverTheWholeFiniteFloatRange) {
  using T = TypeParam;
  // Naively, (3e-30)^2 underflows float to 0 and (3e30)^2 overflows to Inf.
  for (const float magnitude : {1e-30f, 1e30f, 3e38f / 5, FLT_MIN, 1e-44f}) {
    const Vec3<T> v(T(3.0f * magnitude / 5), T(0), T(-4.0f * magnitude / 5));
    const Vec3<T> n = normalizeOrZero(v);
    SCOPED_TRACE(magnitude);
    // The tiny inputs are 3:4 only up to float (denormal) rounding: compare the direction
    // with the ratio of what was passed in.
    EXPECT_NEAR(glm::length(n), T(1), 4 * kTol<T>);
    EXPECT_NEAR(n.x / -n.z, v.x / -v.z, 4 * kTol<T>);
  }
  // The largest finite float in every component.
  const Vec3<T> huge(T(FLT_MAX), T(-FLT_MAX), T(FLT_MAX));
  const T third = T(1) / std::sqrt(T(3));
  expectNear(normalizeOrZero(huge), Vec3<T>(third, -third, third), 2 * kTol<T>);
  // Denormal float inputs.
  const T d = T(std::numeric_limits<float>::denorm_min());
  expectNear(normalizeOrZero(Vec3<T>(3 * d, 4 * d, 0)), Vec3<T>(T(0.6), T(0.8), 0));
}

TYPED_TEST(Stages, NormalizeNonFiniteGivesNaNEverywhere) {
  using T = TypeParam;
  const T inf = std::numeric_limits<T>::infinity();
  const T nan = std::numeric_limits<T>::quiet_NaN();
  expectAllNaN(normalizeOrZero(Vec3<T>(inf, 0, 0)));
  expectAllNaN(normalizeOrZero(Vec3<T>(1, -inf, 1)));
  expectAllNaN(normalizeOrZero(Vec3<T>(0, 0, nan)));
}

// --- Exact sphere map -------------------------------------------------------------------------

TYPED_TEST(Stages, SphereMapLeftHandedHandValues) {
  using T = TypeParam;
  const auto left = [](T x, T y, T z) {
    return sphereMapCoordinates(Vec3<T>(x, y, z), Handedness::kLeft);
  };
  // Back at the viewer (-f): h = (0, 0, 2), m = 4: the centre.
  expectNear(left(0, 0, -1), Vec2<T>(T(0.5), T(0.5)));
  // The worked example: h = (0.96, 0, 1.28), |h| = 1.6, m = 3.2, s = 0.3 + 0.5.
  expectNear(left(T(0.96), 0, T(-0.28)), Vec2<T>(T(0.8), T(0.5)), 4 * kTol<T>);
  // Up in camera space is toward v = 0 (D3D's v points down): h = (0,1,1), m = 2 sqrt 2.
  const T q = T(1) / (2 * std::sqrt(T(2)));
  expectNear(left(0, 1, 0), Vec2<T>(T(0.5), T(0.5) - q));
  expectNear(left(1, 0, 0), Vec2<T>(T(0.5) + q, T(0.5)));
}

TYPED_TEST(Stages, SphereMapRightHandedHandValues) {
  using T = TypeParam;
  const auto right = [](T x, T y, T z) {
    return sphereMapCoordinates(Vec3<T>(x, y, z), Handedness::kRight);
  };
  // Back at the viewer is +z right-handed: h = (0, 0, 2), the centre.
  expectNear(right(0, 0, 1), Vec2<T>(T(0.5), T(0.5)));
  expectNear(right(T(0.96), 0, T(0.28)), Vec2<T>(T(0.8), T(0.5)), 4 * kTol<T>);
  // OpenGL's t points up: up in camera space is toward t = 1.
  const T q = T(1) / (2 * std::sqrt(T(2)));
  expectNear(right(0, 1, 0), Vec2<T>(T(0.5), T(0.5) + q));
}

TYPED_TEST(Stages, SphereMapHandednessesAreMirrorImages) {
  using T = TypeParam;
  // Flipping z turns one camera convention into the other, and flipping y turns v-down into
  // t-up: left(x, y, z) == right(x, -y, -z).
  const Vec3<T> r(T(0.2), T(-0.3), T(0.1));
  expectNear(sphereMapCoordinates(r, Handedness::kLeft),
             sphereMapCoordinates(Vec3<T>(r.x, -r.y, -r.z), Handedness::kRight));
}

TYPED_TEST(Stages, SphereMapForwardReflectionGivesTheCentreNotNaN) {
  using T = TypeParam;
  // m = 0 exactly: R along f.
  EXPECT_EQ(sphereMapCoordinates(Vec3<T>(0, 0, 1), Handedness::kLeft), Vec2<T>(T(0.5)));
  EXPECT_EQ(sphereMapCoordinates(Vec3<T>(0, 0, -1), Handedness::kRight), Vec2<T>(T(0.5)));
  // R = 0 (vertex at the eye) is not the singular point: h = (0,0,1), m = 2, the centre.
  EXPECT_EQ(sphereMapCoordinates(Vec3<T>(0), Handedness::kLeft), Vec2<T>(T(0.5)));
}

TYPED_TEST(Stages, SphereMapHugeReflectionDoesNotOverflow) {
  using T = TypeParam;
  // A reflection of an unnormalized 1e30 normal: m = 2e30 (1e60 when squared, Inf in float),
  // s = 1e30 / 2e30 + 1/2 = 1.
  expectNear(sphereMapCoordinates(Vec3<T>(T(1e30f), 0, 0), Handedness::kLeft),
             Vec2<T>(T(1), T(0.5)));
  const Vec2<T> nan_in =
      sphereMapCoordinates(Vec3<T>(std::numeric_limits<T>::quiet_NaN(), 0, 0), Handedness::kLeft);
  EXPECT_TRUE(std::isnan(nan_in.x) && std::isnan(nan_in.y));
}

// --- Generated coordinate ---------------------------------------------------------------------

TYPED_TEST(Stages, GenerateTexcoordEveryMode) {
  using T = TypeParam;
  SceneDesc scene;
  scene.handedness = Handedness::kLeft;
  const Vec3<T> p(0, 0, 5);
  const Vec3<T> n(T(0.6), 0, T(-0.8));
  const Vec2<T> uv(T(0.25), T(0.75));

  scene.texgen = TexGen::kNone;
  EXPECT_EQ(generateTexcoord(scene, p, n, uv), Vec4<T>(0));
  scene.texgen = TexGen::kPassThrough;
  EXPECT_EQ(generateTexcoord(scene, p, n, uv), Vec4<T>(T(0.25), T(0.75), 1, 0));
  scene.texgen = TexGen::kCameraSpaceNormal;
  EXPECT_EQ(generateTexcoord(scene, p, n, uv), Vec4<T>(n, 1));
  scene.texgen = TexGen::kCameraSpacePosition;
  EXPECT_EQ(generateTexcoord(scene, p, n, uv), Vec4<T>(p, 1));

  scene.texgen = TexGen::kReflection;
  scene.viewer = Viewer::kLocal;
  // Off-axis position so the two viewers differ: I = (0.6, 0, 0.8), N = (0,0,-1).
  expectNear(generateTexcoord(scene, Vec3<T>(3, 0, 4), Vec3<T>(0, 0, -1), uv),
             Vec4<T>(T(0.6), 0, T(-0.8), 1));
  scene.viewer = Viewer::kOrthogonal;
  EXPECT_EQ(generateTexcoord(scene, Vec3<T>(3, 0, 4), Vec3<T>(0, 0, -1), uv), Vec4<T>(0, 0, -1, 1));

  scene.texgen = TexGen::kSphereMap;
  scene.viewer = Viewer::kLocal;
  // R = (0.6, 0, -0.8): h = (0.6, 0, 1.8), |h| = sqrt(3.6), s = 0.6 / (2 sqrt 3.6) + 1/2.
  const T s = T(0.6) / (2 * std::sqrt(T(3.6))) + T(0.5);
  expectNear(generateTexcoord(scene, Vec3<T>(3, 0, 4), Vec3<T>(0, 0, -1), uv),
             Vec4<T>(s, T(0.5), 0, 1), 4 * kTol<T>);
  scene.viewer = Viewer::kOrthogonal;  // R = (0,0,-1): the centre
  EXPECT_EQ(generateTexcoord(scene, Vec3<T>(3, 0, 4), Vec3<T>(0, 0, -1), uv),
            Vec4<T>(T(0.5), T(0.5), 0, 1));
}

// --- Texture matrix ---------------------------------------------------------------------------

// Rows (1 2 3 4), (5 6 7 8), (9 10 11 12), (13 14 15 16): GLM stores it by columns.
template <class T>
Mat4<T> countingMatrix() {
  return glm::transpose(Mat4<T>(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16));
}

TYPED_TEST(Stages, TextureMatrixCounts) {
  using T = TypeParam;
  const Mat4<T> m = countingMatrix<T>();
  const Vec4<T> t(1, 0, -1, 2);
  // Row r . (1, 0, -1, 2) = a - c + 2d: 1 - 3 + 8 = 6, 5 - 7 + 16 = 14, 22, 30.
  EXPECT_EQ(applyTextureMatrix(m, t, 2, false, false), Vec4<T>(6, 14, 0, 0));
  EXPECT_EQ(applyTextureMatrix(m, t, 3, false, false), Vec4<T>(6, 14, 22, 0));
  EXPECT_EQ(applyTextureMatrix(m, t, 4, false, false), Vec4<T>(6, 14, 22, 30));
}

TYPED_TEST(Stages, TextureMatrixProjected) {
  using T = TypeParam;
  const Mat4<T> m = countingMatrix<T>();
  const Vec4<T> t(1, 0, -1, 2);
  // Without the per-vertex divide the divisor is emitted as is.
  EXPECT_EQ(applyTextureMatrix(m, t, 3, true, false), Vec4<T>(6, 14, 22, 0));
  EXPECT_EQ(applyTextureMatrix(m, t, 4, true, false), Vec4<T>(6, 14, 22, 30));
  // With it, the last written component divides the others and becomes 1.
  expectNear(applyTextureMatrix(m, t, 2, true, true), Vec4<T>(T(6) / 14, 1, 0, 0));
  expectNear(applyTextureMatrix(m, t, 3, true, true), Vec4<T>(T(6) / 22, T(14) / 22, 1, 0));
  expectNear(applyTextureMatrix(m, t, 4, true, true),
             Vec4<T>(T(6) / 30, T(14) / 30, T(22) / 30, 1));
  // divide_per_vertex without projected does nothing.
  EXPECT_EQ(applyTextureMatrix(m, t, 3, false, true), Vec4<T>(6, 14, 22, 0));
}

TYPED_TEST(Stages, TextureMatrixZeroDivisorIsIEEE) {
  using T = TypeParam;
  // Identity on (2, 0, 0, 1) with count 3: the divisor is component 2 = 0.
  const Vec4<T> out = applyTextureMatrix(Mat4<T>(1), Vec4<T>(2, 0, 0, 1), 3, true, true);
  EXPECT_EQ(out.x, std::numeric_limits<T>::infinity());
  EXPECT_TRUE(std::isnan(out.y));  // 0 / 0
  EXPECT_EQ(out.z, T(1));
}

TYPED_TEST(Stages, PassThroughOffsetsLiveInTheThirdColumn) {
  using T = TypeParam;
  Mat4<T> m(1);
  m[2] = Vec4<T>(T(0.5), T(0.25), 0, 1);  // the 2D offset column (multiplied by t.z = 1)
  m[3] = Vec4<T>(10, 10, 10, 10);         // multiplied by t.w = 0: no effect
  SceneDesc scene;
  scene.texgen = TexGen::kPassThrough;
  const Vec4<T> t = generateTexcoord(scene, Vec3<T>(0), Vec3<T>(0), Vec2<T>(T(0.25), T(0.5)));
  EXPECT_EQ(applyTextureMatrix(m, t, 2, false, false), Vec4<T>(T(0.75), T(0.75), 0, 0));
}

TYPED_TEST(Stages, GeneratedVectorsCarryWOne) {
  using T = TypeParam;
  Mat4<T> m(1);
  m[3] = Vec4<T>(T(0.5), T(0.5), 0, 1);  // an offset in the fourth column reaches (N_c, 1)
  SceneDesc scene;
  scene.texgen = TexGen::kCameraSpaceNormal;
  const Vec4<T> t = generateTexcoord(scene, Vec3<T>(0), Vec3<T>(T(0.25), T(-0.5), 0), Vec2<T>(0));
  EXPECT_EQ(applyTextureMatrix(m, t, 2, false, false), Vec4<T>(T(0.75), 0, 0, 0));
}

// --- Clip position ----------------------------------------------------------------------------

TYPED_TEST(Stages, ClipPosition) {
  using T = TypeParam;
  // A left-handed zero-to-one perspective with a 90 degree field of view, aspect 1, near 1 and
  // far 2: x' = x, y' = y, z' = 2z - 2, w' = z.
  Mat4<T> proj(0);
  proj[0][0] = 1;
  proj[1][1] = 1;
  proj[2][2] = 2;
  proj[2][3] = 1;
  proj[3][2] = -2;
  EXPECT_EQ(clipPosition(proj, Vec3<T>(1, 2, 3)), Vec4<T>(1, 2, 4, 3));
}

// --- Skinning ---------------------------------------------------------------------------------

// Streams over small vectors owned by the test.
struct SkinStreams {
  std::vector<uint8_t> u8[kMaxInfluences];
  std::vector<uint16_t> u16[kMaxInfluences];
  std::vector<float> weight[kMaxInfluences];
  InputStreams in() const {
    InputStreams s;
    for (uint32_t j = 0; j < kMaxInfluences; ++j) {
      s.bone_index_u8[j] = {u8[j].data(), u8[j].size()};
      s.bone_index_u16[j] = {u16[j].data(), u16[j].size()};
      s.weight[j] = {weight[j].data(), weight[j].size()};
    }
    return s;
  }
};

TEST(Skinning, ClampBoneIndex) {
  EXPECT_EQ(clampBoneIndex(0, 1), 0u);
  EXPECT_EQ(clampBoneIndex(2, 3), 2u);
  EXPECT_EQ(clampBoneIndex(3, 3), 2u);  // == bone_count: one past the end
  EXPECT_EQ(clampBoneIndex(255, 3), 2u);
  EXPECT_EQ(clampBoneIndex(65535, 65536), 65535u);
}

TYPED_TEST(Stages, ReadInfluencesClampsU8AndU16) {
  using T = TypeParam;
  SkinStreams s;
  s.u8[0] = {1, 200};
  s.u8[1] = {7, 2};
  s.u16[0] = {1, 60000};
  s.u16[1] = {7, 4};
  s.weight[0] = {0.5f, 0.25f};
  s.weight[1] = {0.5f, 0.75f};
  SceneDesc scene;
  scene.influences = 2;
  for (const IndexType type : {IndexType::kU8, IndexType::kU16}) {
    scene.index_type = type;
    const size_t bone_count = 5;
    const Influences<T> v0 = readInfluences<T>(scene, s.in(), 0, bone_count);
    EXPECT_EQ(v0.count, 2u);
    EXPECT_EQ(v0.bone[0], 1u);
    EXPECT_EQ(v0.bone[1], 4u);  // 7 clamps to the last of 5 bones
    const Influences<T> v1 = readInfluences<T>(scene, s.in(), 1, bone_count);
    EXPECT_EQ(v1.bone[0], 4u);  // 200 or 60000 clamps
    EXPECT_EQ(v1.bone[1], type == IndexType::kU8 ? 2u : 4u);
    EXPECT_EQ(v1.weight[0], T(0.25));
    EXPECT_EQ(v1.weight[1], T(0.75));
  }
}

TYPED_TEST(Stages, ImplicitLastWeight) {
  using T = TypeParam;
  SkinStreams s;
  s.u8[0] = {0};
  s.u8[1] = {1};
  s.u8[2] = {2};
  s.weight[0] = {0.5f};
  s.weight[1] = {0.125f};
  s.weight[2] = {99.0f};  // not read in implicit mode: only influences - 1 weights are stored
  SceneDesc scene;
  scene.influences = 3;
  scene.weight_mode = WeightMode::kImplicitLast;
  const Influences<T> v = readInfluences<T>(scene, s.in(), 0, 3);
  EXPECT_EQ(v.weight[0], T(0.5));
  EXPECT_EQ(v.weight[1], T(0.125));
  EXPECT_EQ(v.weight[2], T(0.375));  // 1 - (0.5 + 0.125)
  // One influence, nothing stored: the weight is 1.
  scene.influences = 1;
  EXPECT_EQ(readInfluences<T>(scene, s.in(), 0, 3).weight[0], T(1));
  // Stored weights above one give a negative last weight: never clamped.
  const T stored[3] = {T(0.75), T(0.5), T(0)};
  EXPECT_EQ(implicitLastWeight(stored, 2), T(-0.25));
  EXPECT_EQ(implicitLastWeight(stored, 0), T(1));
}

// Eight influences (glTF's JOINTS_0/WEIGHTS_0 and JOINTS_1/WEIGHTS_1): indices clamp in both
// halves, and an implied eighth weight is 1 minus the seven stored, summed left to right.
TYPED_TEST(Stages, EightInfluencesClampAndImplyTheLastWeight) {
  using T = TypeParam;
  SkinStreams s;
  const float stored[8] = {0.25f, 0.125f, 0.0625f, 0.0625f, 0.125f, 0.125f, 0.0625f, 99.0f};
  for (uint32_t j = 0; j < kMaxInfluences; ++j) {
    s.u8[j] = {static_cast<uint8_t>(j == 6 ? 250 : j)};
    s.u16[j] = {static_cast<uint16_t>(j == 6 ? 60000 : j)};
    s.weight[j] = {stored[j]};
  }
  SceneDesc scene;
  scene.influences = 8;
  for (const IndexType type : {IndexType::kU8, IndexType::kU16}) {
    scene.index_type = type;
    scene.weight_mode = WeightMode::kExplicit;
    const Influences<T> explicit_weights = readInfluences<T>(scene, s.in(), 0, 8);
    EXPECT_EQ(explicit_weights.count, 8u);
    for (uint32_t j = 0; j < 8; ++j) {
      EXPECT_EQ(explicit_weights.bone[j], j == 6 ? 7u : j);  // 250 or 60000 clamps to bone 7
      EXPECT_EQ(explicit_weights.weight[j], T(stored[j]));
    }
    scene.weight_mode = WeightMode::kImplicitLast;
    const Influences<T> implied = readInfluences<T>(scene, s.in(), 0, 8);
    EXPECT_EQ(implied.weight[6], T(0.0625));
    EXPECT_EQ(implied.weight[7], T(0.1875));  // 1 - 0.8125; the stored 99 is never read
  }
}

template <class T>
Frame<T> paletteFrame(const std::vector<glm::mat4>& bones, const glm::mat4& view = glm::mat4(1),
                      NormalMatrixMode mode = NormalMatrixMode::kInverseTranspose) {
  SceneDesc scene;
  scene.influences = 1;
  scene.bone_count = static_cast<uint32_t>(bones.size());
  scene.normal_matrix = mode;
  FrameConstants frame;
  frame.bones = bones.data();
  frame.bone_count = bones.size();
  frame.view = view;
  return prepareFrame<T>(scene, frame);
}

TYPED_TEST(Stages, SkinPositionBlendsWeightedBones) {
  using T = TypeParam;
  const std::vector<glm::mat4> bones = {
      glm::translate(glm::mat4(1), glm::vec3(1, 0, 0)),
      glm::translate(glm::mat4(1), glm::vec3(0, 2, 0)),
  };
  const Frame<T> frame = paletteFrame<T>(bones);
  Influences<T> inf;
  inf.count = 2;
  inf.bone[0] = 0;
  inf.bone[1] = 1;
  inf.weight[0] = T(0.25);
  inf.weight[1] = T(0.75);
  // 0.25 (1,1,1 + 1,0,0) + 0.75 (1,1,1 + 0,2,0) = (0.5, 0.25, 0.25) + (0.75, 2.25, 0.75).
  EXPECT_EQ(skinPosition(frame, inf, Vec3<T>(1)), Vec3<T>(T(1.25), T(2.5), 1));
  // Weights summing to 1.25 extrapolate: two identity bones scale the point by 1.25.
  const Frame<T> same = paletteFrame<T>({glm::mat4(1), glm::mat4(1)});
  inf.weight[0] = T(0.5);
  inf.weight[1] = T(0.75);
  EXPECT_EQ(skinPosition(same, inf, Vec3<T>(2, 4, -8)), Vec3<T>(T(2.5), 5, -10));
}

TYPED_TEST(Stages, SkinPositionBlendsEightBones) {
  using T = TypeParam;
  // Bone j translates by (j, 0, 0): eight weights of 1/8 move the point by the mean, 3.5.
  std::vector<glm::mat4> bones;
  for (int j = 0; j < 8; ++j) {
    bones.push_back(glm::translate(glm::mat4(1), glm::vec3(static_cast<float>(j), 0, 0)));
  }
  const Frame<T> frame = paletteFrame<T>(bones);
  Influences<T> inf;
  inf.count = 8;
  for (uint32_t j = 0; j < 8; ++j) {
    inf.bone[j] = 7 - j;
    inf.weight[j] = T(0.125);
  }
  EXPECT_EQ(skinPosition(frame, inf, Vec3<T>(1, 2, 3)), Vec3<T>(T(4.5), 2, 3));
  // Only the eighth influence weighted: the last bone alone.
  for (uint32_t j = 0; j < 7; ++j) inf.weight[j] = T(0);
  inf.weight[7] = T(1);
  inf.bone[7] = 5;
  EXPECT_EQ(skinPosition(frame, inf, Vec3<T>(1, 2, 3)), Vec3<T>(6, 2, 3));
}

TYPED_TEST(Stages, ViewIsAppliedAfterTheBone) {
  using T = TypeParam;
  // V rotates +x onto +y; B translates by (1,0,0). V*B*origin = (0,1,0); B*V*origin = (1,0,0).
  const glm::mat4 view = glm::rotate(glm::mat4(1), glm::radians(90.0f), glm::vec3(0, 0, 1));
  const Frame<T> frame = paletteFrame<T>({glm::translate(glm::mat4(1), glm::vec3(1, 0, 0))}, view);
  Influences<T> inf;
  inf.count = 1;
  inf.weight[0] = 1;
  expectNear(skinPosition(frame, inf, Vec3<T>(0)), Vec3<T>(0, 1, 0), T(1e-6));
}

TYPED_TEST(Stages, LastRowOfBoneAndViewIsIgnored) {
  using T = TypeParam;
  glm::mat4 bone = glm::translate(glm::mat4(1), glm::vec3(1, 2, 3));
  glm::mat4 view = glm::translate(glm::mat4(1), glm::vec3(0, 0, 5));
  const Mat4<T> clean = modelViewMatrix<T>(view, bone);
  for (int c = 0; c < 4; ++c) {
    bone[c][3] = 0.5f * static_cast<float>(c + 1);  // garbage projective row
    view[c][3] = -1.0f;
  }
  EXPECT_EQ(modelViewMatrix<T>(view, bone), clean);
  EXPECT_EQ(clean * Vec4<T>(0, 0, 0, 1), Vec4<T>(1, 2, 8, 1));
}

TYPED_TEST(Stages, UnskinnedUsesViewTimesWorld) {
  using T = TypeParam;
  SceneDesc scene;  // influences = 0
  FrameConstants fc;
  fc.world = glm::scale(glm::mat4(1), glm::vec3(2, 3, 4));
  fc.view = glm::translate(glm::mat4(1), glm::vec3(0, 0, 10));
  const Frame<T> frame = prepareFrame<T>(scene, fc);
  ASSERT_EQ(frame.skin.size(), 1u);
  const Influences<T> none;
  EXPECT_EQ(skinPosition(frame, none, Vec3<T>(1, 1, 1)), Vec3<T>(2, 3, 14));
  // The inverse transpose of diag(2, 3, 4) is diag(1/2, 1/3, 1/4).
  expectNear(skinNormal(frame, none, Vec3<T>(1, 1, 1)), Vec3<T>(T(0.5), T(1) / 3, T(0.25)));
}

// --- Normal matrices --------------------------------------------------------------------------

TYPED_TEST(Stages, NonUniformScaleKeepsTheNormalPerpendicular) {
  using T = TypeParam;
  const glm::mat4 bone = glm::rotate(glm::mat4(1), 0.7f, glm::normalize(glm::vec3(1, 2, 3))) *
                         glm::scale(glm::mat4(1), glm::vec3(3.0f, 0.5f, 1.25f));
  const Vec3<T> tangent(1, 2, -1);
  const Vec3<T> normal(1, 1, 3);  // tangent . normal = 1 + 2 - 3 = 0
  ASSERT_EQ(glm::dot(tangent, normal), T(0));
  for (const NormalMatrixMode mode :
       {NormalMatrixMode::kInverseTranspose, NormalMatrixMode::kBoneMatrix}) {
    const Frame<T> frame = paletteFrame<T>({bone}, glm::mat4(1), mode);
    Influences<T> inf;
    inf.count = 1;
    inf.weight[0] = 1;
    const Vec3<T> n_c = normalizeOrZero(skinNormal(frame, inf, normal));
    const Vec3<T> t_c = normalizeOrZero(Vec3<T>(frame.skin[0] * Vec4<T>(tangent, 0)));
    const T cosine = glm::dot(n_c, t_c);
    if (mode == NormalMatrixMode::kInverseTranspose) {
      EXPECT_NEAR(cosine, T(0), T(4e-7)) << "inverse transpose";
    } else {
      // The bone's own 3x3 tilts the normal under non-uniform scale: that is its known cost.
      EXPECT_GT(std::fabs(cosine), T(0.1)) << "bone matrix";
    }
  }
}

TEST(NormalMatrix, BoneMatrixModeIsTheMatrixItself) {
  const glm::dmat3 m(2, 0, 1, 0, 3, 0, 0, 0, 4);
  EXPECT_EQ(normalMatrix(m, NormalMatrixMode::kBoneMatrix), m);
}

TEST(NormalMatrix, InverseTransposeOfAGeneralMatrix) {
  const glm::dmat3 m(2, 1, 0, -1, 3, 0.5, 0.25, 0, 4);
  const glm::dmat3 n = normalMatrix(m, NormalMatrixMode::kInverseTranspose);
  const glm::dmat3 should_be_identity = glm::transpose(n) * m;
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(should_be_identity[c][r], c == r ? 1.0 : 0.0, 1e-15);
  }
  // The cofactor matrix is det * m^-T.
  const glm::dmat3 cof = cofactorMatrix(m);
  const double det = glm::determinant(m);
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(cof[c][r], det * n[c][r], 1e-14);
  }
}

TEST(NormalMatrix, SingularBoneUsesTheCofactor) {
  // A bone flattened onto the yz plane: det = 0. Its surface's normal can only be +-x, and
  // the cofactor diag(1*1, 0*1, 0*1) = diag(1, 0, 0) says exactly that.
  const glm::dmat3 flat(glm::dvec3(0, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
  EXPECT_EQ(normalMatrix(flat, NormalMatrixMode::kInverseTranspose),
            glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0), glm::dvec3(0)));
  // A bone scaled to zero altogether: the cofactor is zero, so the normal is zero (and stays
  // zero through normalization), never Inf or NaN.
  EXPECT_EQ(normalMatrix(glm::dmat3(0), NormalMatrixMode::kInverseTranspose), glm::dmat3(0));
}

TEST(NormalMatrix, InverseBeyondFloatRangeUsesTheCofactor) {
  // diag(1e-39, 1, 1): det != 0 in double, but m^-T = diag(1e39, 1, 1) exceeds FLT_MAX.
  const double tiny = 1e-39;
  const glm::dmat3 m(glm::dvec3(tiny, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
  EXPECT_EQ(normalMatrix(m, NormalMatrixMode::kInverseTranspose),
            glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, tiny, 0), glm::dvec3(0, 0, tiny)));
  // A small uniform scale whose inverse still fits in float keeps the inverse transpose.
  const glm::dmat3 inverse = normalMatrix(glm::dmat3(1e-20), NormalMatrixMode::kInverseTranspose);
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(inverse[c][r], c == r ? 1e20 : 0.0, 1e5);
  }
}

TYPED_TEST(Stages, SingularBoneInTheBlend) {
  using T = TypeParam;
  // Bone 0 flattens x to zero (cofactor diag(1, 0, 0)); bone 1 is the identity. Half of each:
  // N = 0.5 (1, 0, 0) + 0.5 (1, 1, 1) = (1, 0.5, 0.5) before normalization.
  const std::vector<glm::mat4> bones = {glm::scale(glm::mat4(1), glm::vec3(0, 1, 1)), glm::mat4(1)};
  const Frame<T> frame = paletteFrame<T>(bones);
  Influences<T> inf;
  inf.count = 2;
  inf.bone[0] = 0;
  inf.bone[1] = 1;
  inf.weight[0] = T(0.5);
  inf.weight[1] = T(0.5);
  EXPECT_EQ(skinNormal(frame, inf, Vec3<T>(1)), Vec3<T>(1, T(0.5), T(0.5)));
  // Fully collapsed bone alone: zero normal, and normalization keeps it zero.
  const Frame<T> collapsed = paletteFrame<T>({glm::scale(glm::mat4(1), glm::vec3(0))});
  inf.count = 1;
  inf.bone[0] = 0;
  inf.weight[0] = 1;
  EXPECT_EQ(normalizeOrZero(skinNormal(collapsed, inf, Vec3<T>(0, 0, 1))), Vec3<T>(0));
}

}  // namespace
}  // namespace vertexpipe::reference

namespace vertexpipe::reference {
namespace {

// Morph targets, worked by hand. Vertex 1 of a 3-vertex mesh, P = (1, 2, 3), N = (0, 0, 2):
//   target 0 (w = 0.5): dP = (2, 0, 0),  dN = (0, 2, 0)
//   target 1 (w = 0):   dP = (100, ...), skipped
//   target 2 (w = -1):  dP = (0, 1, -1), dN = (0, 0, 2)
//   P' = (1 + 1, 2 - 1, 3 + 1) = (2, 1, 4); N' = (0, 1, 2 - 2) = (0, 1, 0).
// Sparse: target 0 lists vertices {1, 2}, target 2 lists {0, 2}, so vertex 1 gets target 0 only:
//   P' = (2, 2, 3), N' = (0, 1, 2), renormalized (0, 1/sqrt5, 2/sqrt5).
template <class T>
void checkMorph() {
  const float position[3][3] = {{0, 1, 0}, {0, 2, 0}, {0, 3, 0}};
  const float normal[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 2, 0}};
  SceneDesc scene;
  scene.outputs = kOutputPosition | kOutputNormal;
  scene.morph.targets = 3;
  scene.morph.normals = true;
  // Dense deltas: [target][component][vertex].
  const float dense_p[3][3][3] = {{{9, 2, 9}, {9, 0, 9}, {9, 0, 9}},
                                  {{100, 100, 100}, {100, 100, 100}, {100, 100, 100}},
                                  {{9, 0, 9}, {9, 1, 9}, {9, -1, 9}}};
  const float dense_n[3][3][3] = {{{9, 0, 9}, {9, 2, 9}, {9, 0, 9}},
                                  {{100, 100, 100}, {100, 100, 100}, {100, 100, 100}},
                                  {{9, 0, 9}, {9, 0, 9}, {9, 2, 9}}};
  MorphTarget targets[3];
  for (int k = 0; k < 3; ++k) {
    for (int c = 0; c < 3; ++c) {
      targets[k].position[c] = {dense_p[k][c], 3};
      targets[k].normal[c] = {dense_n[k][c], 3};
    }
  }
  InputStreams in;
  for (int c = 0; c < 3; ++c) {
    in.position[c] = {position[c], 3};
    in.normal[c] = {normal[c], 3};
  }
  in.morph_targets = targets;
  in.morph_target_count = 3;
  const float weights[3] = {0.5f, 0.0f, -1.0f};
  FrameConstants frame;
  frame.morph_weights = weights;
  frame.morph_weight_count = 3;
  const Frame<T> prepared = prepareFrame<T>(scene, frame);
  const Vec3<T> p(1, 2, 3), n(0, 0, 2);
  expectNear(morphAttribute(scene, prepared, in, MorphAttribute::kPosition, 1, p),
             Vec3<T>(2, 1, 4));
  expectNear(morphAttribute(scene, prepared, in, MorphAttribute::kNormal, 1, n), Vec3<T>(0, 1, 0));

  // Sparse: the same targets as index lists; entry e of target 0 is vertex {1, 2}[e].
  scene.morph.form = MorphForm::kSparse;
  const uint32_t index0[2] = {1, 2}, index2[2] = {0, 2};
  const float sparse_p0[3][2] = {{2, 7}, {0, 7}, {0, 7}},
              sparse_n0[3][2] = {{0, 7}, {2, 7}, {0, 7}};
  const float other[2] = {50, 50};
  targets[0].index = {index0, 2};
  targets[1].index = {index2, 2};
  targets[2].index = {index2, 2};
  for (int c = 0; c < 3; ++c) {
    targets[0].position[c] = {sparse_p0[c], 2};
    targets[0].normal[c] = {sparse_n0[c], 2};
    for (int k = 1; k < 3; ++k) targets[k].position[c] = targets[k].normal[c] = {other, 2};
  }
  expectNear(morphDelta<T>(scene, in, 2, MorphAttribute::kPosition, 1), Vec3<T>(0));
  expectNear(morphDelta<T>(scene, in, 0, MorphAttribute::kPosition, 2), Vec3<T>(7, 7, 7));
  expectNear(morphAttribute(scene, prepared, in, MorphAttribute::kPosition, 1, p),
             Vec3<T>(2, 2, 3));
  const Vec3<T> morphed = morphAttribute(scene, prepared, in, MorphAttribute::kNormal, 1, n);
  expectNear(normalizeOrZero(morphed), Vec3<T>(0, 1 / std::sqrt(T(5)), 2 / std::sqrt(T(5))));

  // Through run(): renormalization happens before the transform, so with normalize off the
  // output normal is the unit N' (identity world and view).
  scene.morph.renormalize = true;
  scene.normalize = false;
  OutputBuffers<T> out;
  out.allocate(scene, 3);
  run<T>(scene, prepared, in, 1, 1, out.arrays());
  expectNear(Vec3<T>(out.normal[0][1], out.normal[1][1], out.normal[2][1]),
             Vec3<T>(0, 1 / std::sqrt(T(5)), 2 / std::sqrt(T(5))));
  expectNear(Vec3<T>(out.position[0][1], out.position[1][1], out.position[2][1]), Vec3<T>(2, 2, 3));
  // Vertex 0, N = 0: only target 2 (w = -1, deltas 50) lists it, N' = (-50, -50, -50).
  run<T>(scene, prepared, in, 0, 1, out.arrays());
  const T third = 1 / std::sqrt(T(3));
  expectNear(Vec3<T>(out.normal[0][0], out.normal[1][0], out.normal[2][0]),
             Vec3<T>(-third, -third, -third));
}

TEST(MorphStages, RenormalizesAfterTheSum) {
  checkMorph<float>();
  checkMorph<double>();
}

// Tangent deltas, worked by hand: one vertex, T = (1, 0, 0) with w = -1, one target of weight
// 0.5 with dT = (0, 2, 0): T' = (1, 1, 0), before the world matrix scale(2, 1, 1), so T_c =
// (2, 1, 0) (normalize_tangent off); renormalized, T' = (1, 1, 0) / sqrt2 and T_c = (sqrt2,
// 1 / sqrt2, 0). The handedness is not morphed: w stays -1 (det > 0).
template <class T>
void checkTangentMorph() {
  const float zero[1] = {0}, one[1] = {1}, minus_one[1] = {-1}, two[1] = {2};
  SceneDesc scene;
  scene.outputs = kOutputPosition | kOutputTangent;
  scene.normalize_tangent = false;
  scene.morph.targets = 1;
  scene.morph.positions = false;
  scene.morph.tangents = true;
  MorphTarget target;
  target.tangent[0] = {zero, 1};
  target.tangent[1] = {two, 1};
  target.tangent[2] = {zero, 1};
  InputStreams in;
  for (int c = 0; c < 3; ++c) in.position[c] = {zero, 1};
  in.tangent[0] = {one, 1};
  in.tangent[1] = in.tangent[2] = {zero, 1};
  in.tangent[3] = {minus_one, 1};
  in.morph_targets = &target;
  in.morph_target_count = 1;
  const float weight = 0.5f;
  FrameConstants frame;
  frame.world = glm::scale(glm::mat4(1), glm::vec3(2, 1, 1));
  frame.morph_weights = &weight;
  frame.morph_weight_count = 1;
  const Frame<T> prepared = prepareFrame<T>(scene, frame);
  expectNear(morphAttribute(scene, prepared, in, MorphAttribute::kTangent, 0, Vec3<T>(1, 0, 0)),
             Vec3<T>(1, 1, 0));
  OutputBuffers<T> out;
  out.allocate(scene, 1);
  run<T>(scene, prepared, in, 0, 1, out.arrays());
  expectNear(Vec3<T>(out.tangent[0][0], out.tangent[1][0], out.tangent[2][0]), Vec3<T>(2, 1, 0));
  EXPECT_EQ(out.tangent[3][0], T(-1));
  scene.morph.renormalize = true;
  run<T>(scene, prepared, in, 0, 1, out.arrays());
  const T root2 = std::sqrt(T(2));
  expectNear(Vec3<T>(out.tangent[0][0], out.tangent[1][0], out.tangent[2][0]),
             Vec3<T>(root2, 1 / root2, 0));
  EXPECT_EQ(out.tangent[3][0], T(-1));
}

TEST(MorphStages, TangentDeltasBeforeTheTransformWithoutTheirW) {
  checkTangentMorph<float>();
  checkTangentMorph<double>();
}

}  // namespace
}  // namespace vertexpipe::reference
