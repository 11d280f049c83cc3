// SPDX-License-Identifier: MIT
// The whole reference pipeline (prepareFrame + run) on tiny hand-built meshes, an independent
// GL_SPHERE_MAP cross-check, and the agreement of the float reference with the double one.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "vertexpipe/reference.h"

namespace vertexpipe::reference {
namespace {

// A mesh as separate float vectors, with the streams a scene reads.
struct Mesh {
  std::vector<float> position[3], normal[3], texcoord[2], weight[4];
  std::vector<uint8_t> u8[4];
  std::vector<uint16_t> u16[4];

  void addVertex(glm::vec3 p, glm::vec3 n, glm::vec2 uv = glm::vec2(0)) {
    for (int c = 0; c < 3; ++c) {
      position[c].push_back(p[c]);
      normal[c].push_back(n[c]);
    }
    texcoord[0].push_back(uv.x);
    texcoord[1].push_back(uv.y);
  }
  size_t size() const { return position[0].size(); }
  InputStreams streams() const {
    InputStreams in;
    for (int c = 0; c < 3; ++c) {
      in.position[c] = {position[c].data(), position[c].size()};
      in.normal[c] = {normal[c].data(), normal[c].size()};
    }
    for (int c = 0; c < 2; ++c) in.texcoord[c] = {texcoord[c].data(), texcoord[c].size()};
    for (int j = 0; j < 4; ++j) {
      in.weight[j] = {weight[j].data(), weight[j].size()};
      in.bone_index_u8[j] = {u8[j].data(), u8[j].size()};
      in.bone_index_u16[j] = {u16[j].data(), u16[j].size()};
    }
    return in;
  }
};

template <class T>
OutputBuffers<T> runScene(const SceneDesc& scene, const FrameConstants& fc, const Mesh& mesh) {
  OutputBuffers<T> out;
  out.allocate(scene, mesh.size());
  run<T>(scene, prepareFrame<T>(scene, fc), mesh.streams(), 0, mesh.size(), out.arrays());
  return out;
}

glm::dvec3 at(const std::vector<double> (&v)[3], size_t i) {
  return glm::dvec3(v[0][i], v[1][i], v[2][i]);
}

// The camera of the left-handed worked examples: the object 5 units ahead, down +z.
FrameConstants leftHandedCamera() {
  FrameConstants fc;
  fc.view = glm::translate(glm::mat4(1), glm::vec3(0, 0, 5));
  return fc;
}

TEST(Pipeline, WorkedExamplesEndToEnd) {
  Mesh mesh;
  mesh.addVertex(glm::vec3(0), glm::vec3(0, 0, -1));
  mesh.addVertex(glm::vec3(0), glm::vec3(0.6f, 0, -0.8f));
  SceneDesc scene;
  scene.texgen = TexGen::kReflection;
  scene.texcoord_count = 3;
  scene.outputs = kOutputPosition | kOutputNormal | kOutputTexcoord;
  const OutputBuffers<double> reflect = runScene<double>(scene, leftHandedCamera(), mesh);
  EXPECT_EQ(at(reflect.position, 0), glm::dvec3(0, 0, 5));
  const glm::dvec3 r0(reflect.texcoord[0][0], reflect.texcoord[1][0], reflect.texcoord[2][0]);
  const glm::dvec3 r1(reflect.texcoord[0][1], reflect.texcoord[1][1], reflect.texcoord[2][1]);
  EXPECT_EQ(r0, glm::dvec3(0, 0, -1));
  EXPECT_NEAR(r1.x, 0.96, 1e-7);  // 1e-7: the float inputs 0.6f and -0.8f are not exact
  EXPECT_NEAR(r1.y, 0.0, 1e-15);
  EXPECT_NEAR(r1.z, -0.28, 1e-7);

  scene.texgen = TexGen::kSphereMap;
  scene.texcoord_count = 2;
  const OutputBuffers<double> sphere = runScene<double>(scene, leftHandedCamera(), mesh);
  EXPECT_EQ(sphere.texcoord[0][0], 0.5);
  EXPECT_EQ(sphere.texcoord[1][0], 0.5);
  EXPECT_NEAR(sphere.texcoord[0][1], 0.8, 1e-7);
  EXPECT_NEAR(sphere.texcoord[1][1], 0.5, 1e-15);
}

TEST(Pipeline, WithoutNormalizeTheRawNormalIsReflected) {
  Mesh mesh;
  mesh.addVertex(glm::vec3(0), glm::vec3(0, 0, -2));
  SceneDesc scene;
  scene.normalize = false;
  scene.texgen = TexGen::kReflection;
  scene.texcoord_count = 3;
  scene.outputs = kOutputNormal | kOutputTexcoord;
  const OutputBuffers<double> out = runScene<double>(scene, leftHandedCamera(), mesh);
  EXPECT_EQ(at(out.normal, 0), glm::dvec3(0, 0, -2));
  // I = (0,0,1): R = I - 2(-2)(0,0,-2) = (0,0,-7).
  EXPECT_EQ(out.texcoord[2][0], -7.0);
}

TEST(Pipeline, ZeroNormalStaysZeroAndItsSphereMapIsTheCentre) {
  Mesh mesh;
  mesh.addVertex(glm::vec3(0), glm::vec3(0));
  SceneDesc scene;
  scene.texgen = TexGen::kSphereMap;
  scene.outputs = kOutputNormal | kOutputTexcoord;
  for (const Handedness h : {Handedness::kLeft, Handedness::kRight}) {
    scene.handedness = h;
    FrameConstants fc;
    // The object in front of the camera in either convention.
    fc.view = glm::translate(glm::mat4(1), glm::vec3(0, 0, h == Handedness::kLeft ? 5 : -5));
    const OutputBuffers<float> out = runScene<float>(scene, fc, mesh);
    // N = 0, so R = I = f: exactly the m = 0 point of the sphere map.
    for (int c = 0; c < 3; ++c) EXPECT_EQ(out.normal[c][0], 0.0f);
    EXPECT_EQ(out.texcoord[0][0], 0.5f);
    EXPECT_EQ(out.texcoord[1][0], 0.5f);
  }
}

TEST(Pipeline, VertexAtTheEye) {
  Mesh mesh;
  mesh.addVertex(glm::vec3(0), glm::vec3(0.6f, 0, -0.8f));
  SceneDesc scene;
  scene.texgen = TexGen::kReflection;
  scene.texcoord_count = 4;
  scene.outputs = kOutputTexcoord;
  const OutputBuffers<float> out = runScene<float>(scene, FrameConstants{}, mesh);
  // P_c = 0: R = 0 (not NaN), then (R, 1).
  for (int c = 0; c < 3; ++c) EXPECT_EQ(out.texcoord[c][0], 0.0f);
  EXPECT_EQ(out.texcoord[3][0], 1.0f);
}

TEST(Pipeline, SkinnedImplicitWeightsAndClampedIndices) {
  Mesh mesh;
  mesh.addVertex(glm::vec3(1, 0, 0), glm::vec3(0, 0, -1));
  mesh.addVertex(glm::vec3(1, 0, 0), glm::vec3(0, 0, -1));
  // Vertex 0: bones 0 and 1; vertex 1: indices far past the palette, both clamp to bone 2.
  for (const IndexType type : {IndexType::kU8, IndexType::kU16}) {
    mesh.u8[0] = {0, 250};
    mesh.u8[1] = {1, 3};
    mesh.u16[0] = {0, 65535};
    mesh.u16[1] = {1, 3};
    mesh.weight[0] = {0.25f, 0.5f};  // stored; the second weight is implied
    const std::vector<glm::mat4> bones = {
        glm::mat4(1),
        glm::translate(glm::mat4(1), glm::vec3(0, 4, 0)),
        glm::translate(glm::mat4(1), glm::vec3(0, 0, 8)),
    };
    SceneDesc scene;
    scene.influences = 2;
    scene.weight_mode = WeightMode::kImplicitLast;
    scene.index_type = type;
    scene.bone_count = 3;
    FrameConstants fc;
    fc.bones = bones.data();
    fc.bone_count = bones.size();
    SCOPED_TRACE(type == IndexType::kU8 ? "u8" : "u16");
    const OutputBuffers<double> out = runScene<double>(scene, fc, mesh);
    // 0.25 (1,0,0) + 0.75 (1,4,0) = (1, 3, 0).
    EXPECT_EQ(at(out.position, 0), glm::dvec3(1, 3, 0));
    // Both influences use bone 2: 0.5 (1,0,8) + 0.5 (1,0,8).
    EXPECT_EQ(at(out.position, 1), glm::dvec3(1, 0, 8));
  }
}

TEST(Pipeline, NormalMatricesComeFromTheDoubleProduct) {
  // 7 * float(1/7) = 1.0000000447: 1 in a float product, whose inverse would be exactly 1.
  // From the double product the inverse is 0.99999995529, which rounds to 0.99999994f.
  Mesh mesh;
  mesh.addVertex(glm::vec3(0), glm::vec3(1, 0, 0));
  SceneDesc scene;
  scene.normalize = false;
  scene.outputs = kOutputNormal;
  FrameConstants fc;
  fc.view = glm::scale(glm::mat4(1), glm::vec3(7));
  fc.world = glm::scale(glm::mat4(1), glm::vec3(1.0f / 7));
  const OutputBuffers<float> out = runScene<float>(scene, fc, mesh);
  const float expected = static_cast<float>(1.0 / (7.0 * double{1.0f / 7}));
  ASSERT_NE(expected, 1.0f);
  EXPECT_EQ(out.normal[0][0], expected);
}

TEST(Pipeline, TextureMatrixCountsAndProjection) {
  Mesh mesh;
  mesh.addVertex(glm::vec3(2, 4, 8), glm::vec3(0, 0, 1));
  SceneDesc scene;
  scene.texgen = TexGen::kCameraSpacePosition;  // t = (2, 4, 8, 1)
  scene.outputs = kOutputTexcoord;
  FrameConstants fc;
  fc.texture[3] = glm::vec4(1, 1, 1, 2);  // t' = (3, 5, 9, 2)
  std::vector<double> tex[4];
  const auto runWith = [&](uint32_t count, bool projected, bool divide) {
    scene.texcoord_count = count;
    scene.projected = projected;
    scene.divide_per_vertex = divide;
    OutputArrays<double> arrays;
    for (int c = 0; c < 4; ++c) {
      tex[c].assign(1, -123.0);  // a sentinel: components >= count must keep it
      arrays.texcoord[c] = tex[c].data();
    }
    run<double>(scene, prepareFrame<double>(scene, fc), mesh.streams(), 0, 1, arrays);
    return std::vector<double>{tex[0][0], tex[1][0], tex[2][0], tex[3][0]};
  };
  using V = std::vector<double>;
  EXPECT_EQ(runWith(2, false, false), (V{3, 5, -123, -123}));
  EXPECT_EQ(runWith(3, false, false), (V{3, 5, 9, -123}));
  EXPECT_EQ(runWith(4, false, false), (V{3, 5, 9, 2}));
  EXPECT_EQ(runWith(3, true, false), (V{3, 5, 9, -123}));  // divisor left to the rasterizer
  EXPECT_EQ(runWith(2, true, true), (V{3.0 / 5, 1, -123, -123}));
  EXPECT_EQ(runWith(3, true, true), (V{3.0 / 9, 5.0 / 9, 1, -123}));
  EXPECT_EQ(runWith(4, true, true), (V{1.5, 2.5, 4.5, 1}));
}

TEST(Pipeline, ClipOutputAndVertexRange) {
  Mesh mesh;
  for (int i = 0; i < 4; ++i) mesh.addVertex(glm::vec3(float(i), 0, 0), glm::vec3(0, 0, 1));
  SceneDesc scene;
  scene.outputs = kOutputPosition | kOutputClip;
  FrameConstants fc;
  fc.projection = glm::scale(glm::mat4(1), glm::vec3(2, 2, 2));
  fc.projection[2][3] = 1;  // w' = z + 1
  OutputBuffers<float> out;
  out.allocate(scene, mesh.size());
  for (auto& v : out.clip) v.assign(mesh.size(), -1.0f);
  for (auto& v : out.position) v.assign(mesh.size(), -1.0f);
  run<float>(scene, prepareFrame<float>(scene, fc), mesh.streams(), 1, 2, out.arrays());
  // Only vertices 1 and 2 are written.
  EXPECT_EQ(out.position[0], (std::vector<float>{-1, 1, 2, -1}));
  EXPECT_EQ(out.clip[0], (std::vector<float>{-1, 2, 4, -1}));
  EXPECT_EQ(out.clip[3][1], 1.0f);
  EXPECT_EQ(out.clip[2][2], 0.0f);
}

TEST(Pipeline, OutputBuffersHoldExactlyTheSceneOutputs) {
  SceneDesc scene;
  scene.texgen = TexGen::kReflection;
  scene.texcoord_count = 3;
  scene.outputs = kOutputNormal | kOutputTexcoord;
  OutputBuffers<float> out;
  out.allocate(scene, 7);
  const OutputArrays<float> a = out.arrays();
  for (int c = 0; c < 3; ++c) EXPECT_EQ(a.position[c], nullptr);
  for (int c = 0; c < 4; ++c) EXPECT_EQ(a.clip[c], nullptr);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(out.normal[c].size(), 7u);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(out.texcoord[c].size(), 7u);
  EXPECT_EQ(a.texcoord[3], nullptr);
}

// --- OpenGL's GL_SPHERE_MAP, written from the OpenGL specification independently ------------

// u = unit eye-to-vertex vector, r = u - 2 n'(n' . u), m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2),
// (s, t) = (rx / m + 1/2, ry / m + 1/2), with n' the unit eye-space normal.
glm::dvec2 glSphereMap(glm::dvec3 eye_position, glm::dvec3 eye_normal) {
  const glm::dvec3 u = eye_position / std::sqrt(glm::dot(eye_position, eye_position));
  const glm::dvec3 n = eye_normal / std::sqrt(glm::dot(eye_normal, eye_normal));
  const double d = n.x * u.x + n.y * u.y + n.z * u.z;
  const double rx = u.x - 2 * n.x * d;
  const double ry = u.y - 2 * n.y * d;
  const double rz = u.z - 2 * n.z * d;
  const double m = 2 * std::sqrt(rx * rx + ry * ry + (rz + 1) * (rz + 1));
  return glm::dvec2(rx / m + 0.5, ry / m + 0.5);
}

TEST(Pipeline, RightHandedSphereMapIsGlSphereMap) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  Mesh mesh;
  for (int i = 0; i < 200; ++i) {
    mesh.addVertex(glm::vec3(unit(gen), unit(gen), unit(gen)),
                   glm::vec3(unit(gen), unit(gen), unit(gen)));
  }
  SceneDesc scene;
  scene.handedness = Handedness::kRight;
  scene.texgen = TexGen::kSphereMap;
  scene.outputs = kOutputPosition | kOutputNormal | kOutputTexcoord;
  FrameConstants fc;
  fc.world = glm::rotate(glm::mat4(1), 0.5f, glm::vec3(1, 0, 0));
  fc.view = glm::lookAtRH(glm::vec3(1, 2, 6), glm::vec3(0), glm::vec3(0, 1, 0));
  const OutputBuffers<double> out = runScene<double>(scene, fc, mesh);
  for (size_t i = 0; i < mesh.size(); ++i) {
    const glm::dvec2 gl = glSphereMap(at(out.position, i), at(out.normal, i));
    const glm::dvec2 got(out.texcoord[0][i], out.texcoord[1][i]);
    // The same formula evaluated differently (prescaled, other operation order).
    EXPECT_NEAR(got.x, gl.x, 1e-12) << "vertex " << i;
    EXPECT_NEAR(got.y, gl.y, 1e-12) << "vertex " << i;
  }
}

// --- Float against double ---------------------------------------------------------------------

glm::mat4 randomBone(std::mt19937& gen) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_real_distribution<float> scale(0.5f, 2.0f);
  const glm::vec3 axis = glm::normalize(glm::vec3(u(gen), u(gen), u(gen)) + glm::vec3(0, 0, 2));
  return glm::translate(glm::mat4(1), glm::vec3(u(gen), u(gen), u(gen))) *
         glm::rotate(glm::mat4(1), 3.0f * u(gen), axis) *
         glm::scale(glm::mat4(1), glm::vec3(scale(gen), scale(gen), scale(gen)));
}

// Largest differences between the float and the double reference over one scene.
struct Agreement {
  double position_relative = 0;  // |p_f - p_d| / |p_d|
  double normal_angle = 0;       // radians
  double normal_length = 0;      // | |n_f| - 1 |
  double texcoord = 0;           // |t_f - t_d| in texture units (sphere map: times m / 4)
};

double angleBetween(glm::dvec3 a, glm::dvec3 b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

Agreement floatAgainstDouble(uint32_t seed) {
  constexpr size_t kVertices = 2000;
  constexpr uint32_t kBones = 16;
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_real_distribution<float> positive(0.05f, 1.0f);
  Mesh mesh;
  for (size_t i = 0; i < kVertices; ++i) {
    mesh.addVertex(glm::vec3(unit(gen), unit(gen), unit(gen)),
                   glm::vec3(unit(gen), unit(gen), unit(gen)),
                   glm::vec2(positive(gen), positive(gen)));
    float w[4];
    float sum = 0;
    for (float& x : w) sum += (x = positive(gen));
    for (int j = 0; j < 4; ++j) {
      mesh.weight[j].push_back(w[j] / sum);
      mesh.u8[j].push_back(static_cast<uint8_t>(gen() % kBones));
    }
  }
  std::vector<glm::mat4> bones;
  for (uint32_t b = 0; b < kBones; ++b) bones.push_back(randomBone(gen));
  FrameConstants fc;
  fc.bones = bones.data();
  fc.bone_count = bones.size();
  fc.view = glm::lookAtLH(glm::vec3(1, 2, -6), glm::vec3(0), glm::vec3(0, 1, 0));
  fc.projection = glm::perspectiveLH_ZO(1.0f, 1.5f, 0.1f, 100.0f);
  fc.texture = glm::mat4(0.25f);
  fc.texture[3] = glm::vec4(0.5f, 0.5f, 0, 1);

  Agreement worst;
  for (const TexGen texgen :
       {TexGen::kPassThrough, TexGen::kCameraSpaceNormal, TexGen::kCameraSpacePosition,
        TexGen::kReflection, TexGen::kSphereMap}) {
    for (const Viewer viewer : {Viewer::kLocal, Viewer::kOrthogonal}) {
      SceneDesc scene;
      scene.influences = 4;
      scene.bone_count = kBones;
      scene.texgen = texgen;
      scene.viewer = viewer;
      scene.texcoord_count = 3;
      scene.outputs = kOutputPosition | kOutputClip | kOutputNormal | kOutputTexcoord;
      const OutputBuffers<float> f = runScene<float>(scene, fc, mesh);
      const OutputBuffers<double> d = runScene<double>(scene, fc, mesh);
      // The sphere map's sensitivity to R grows as 1/m near the forward axis: weigh its error
      // by m / 4 (1 at the centre), so one bound covers the whole map.
      SceneDesc reflection_scene = scene;
      reflection_scene.texgen = TexGen::kReflection;
      const OutputBuffers<double> r = runScene<double>(reflection_scene, fc, mesh);
      for (size_t i = 0; i < kVertices; ++i) {
        const glm::dvec3 pd = at(d.position, i);
        const glm::dvec3 pf(f.position[0][i], f.position[1][i], f.position[2][i]);
        worst.position_relative =
            std::max(worst.position_relative, glm::length(pf - pd) / glm::length(pd));
        const glm::dvec3 nd = at(d.normal, i);
        const glm::dvec3 nf(f.normal[0][i], f.normal[1][i], f.normal[2][i]);
        worst.normal_angle = std::max(worst.normal_angle, angleBetween(nf, nd));
        worst.normal_length = std::max(worst.normal_length, std::fabs(glm::length(nf) - 1));
        double weight = 1;
        if (texgen == TexGen::kSphereMap) {
          const glm::dvec3 rd(r.texcoord[0][i], r.texcoord[1][i], r.texcoord[2][i]);
          const glm::dvec3 rv(rd.x, rd.y, 1 - rd.z);  // left-handed half vector
          weight = 2 * glm::length(rv) / 4;
        }
        for (int c = 0; c < 3; ++c) {
          const double diff = std::fabs(double{f.texcoord[c][i]} - d.texcoord[c][i]);
          worst.texcoord = std::max(worst.texcoord, diff * weight);
        }
      }
    }
  }
  return worst;
}

TEST(Pipeline, FloatAgreesWithDouble) {
  for (const uint32_t seed : {0x5eedu, 1u, 2u}) {
    const Agreement worst = floatAgainstDouble(seed);
    std::printf(
        "float vs double reference, seed %#x: position %.3g relative, normal %.3g rad, "
        "|len-1| %.3g, texcoord %.3g\n",
        seed, worst.position_relative, worst.normal_angle, worst.normal_length, worst.texcoord);
    // The stated tolerances (docs/semantics.md): a few float ulps of the magnitudes involved.
    EXPECT_LT(worst.position_relative, 1e-6);
    EXPECT_LT(worst.normal_angle, 1e-6);
    EXPECT_LT(worst.normal_length, 5e-7);
    EXPECT_LT(worst.texcoord, 1e-6);
  }
}

}  // namespace
}  // namespace vertexpipe::reference
