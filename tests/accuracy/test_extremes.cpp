// SPDX-License-Identifier: MIT
// The extremes suite (issue 5 item 3): every case of docs/accuracy.md's "Extreme inputs" table,
// checked through the public Plan API on every ISA this CPU has and in every precision mode.
// Exact and deterministic must give the documented result everywhere; fast and refined are
// checked inside their valid range and, outside it, only for staying inside the buffers (the
// guards of GuardedOutputs) and for the results decision 4 still fixes (zero, NaN, DAZ).
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>

#include <glm/ext/matrix_transform.hpp>

#include "accuracy_harness.h"

#if defined(__SSE__) || defined(__x86_64__) || defined(_M_X64)
#include <xmmintrin.h>
#define VERTEXPIPE_TEST_HAVE_MXCSR 1
#endif

namespace vertexpipe::accuracy_test {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kDenormal = 1e-40f;

// Unskinned, identity world and view: N_c is the input normal, P_c the input position.
SceneDesc normalScene(Precision p) {
  SceneDesc s;
  s.normalize = true;
  s.outputs = kOutputPosition | kOutputNormal;
  s.precision = p;
  return s;
}

// Reflection vector out through an identity texture matrix, three components.
SceneDesc reflectionScene(Precision p, Viewer viewer, Handedness h = Handedness::kLeft) {
  SceneDesc s = normalScene(p);
  s.texgen = TexGen::kReflection;
  s.viewer = viewer;
  s.handedness = h;
  s.texcoord_count = 3;
  s.outputs |= kOutputTexcoord;
  return s;
}

SceneDesc sphereScene(Precision p, Viewer viewer, Handedness h = Handedness::kLeft) {
  SceneDesc s = reflectionScene(p, viewer, h);
  s.texgen = TexGen::kSphereMap;
  s.texcoord_count = 2;
  return s;
}

glm::vec3 scaledDirection(double length) {
  return glm::vec3(static_cast<float>(0.6 * length), 0.0f, static_cast<float>(-0.8 * length));
}

void expectUnit(glm::vec3 got, glm::dvec3 direction, Precision p, const char* what) {
  const glm::dvec3 g(got);
  EXPECT_LE(std::fabs(glm::length(g) - 1.0), unitLengthBound(p))
      << what << ": length " << glm::length(g) << " (" << got.x << ", " << got.y << ", " << got.z
      << ")";
  EXPECT_LE(angleBetween(g, direction), kDirectionBound) << what;
}

// A reflection vector: unit and in `direction` within the reflection bounds of the mode.
void expectReflection(glm::vec3 got, glm::dvec3 direction, Precision p, const char* what) {
  const glm::dvec3 g(got);
  EXPECT_LE(std::fabs(glm::length(g) - 1.0), reflectionLengthBound(p))
      << what << ": length " << glm::length(g) << " (" << got.x << ", " << got.y << ", " << got.z
      << ")";
  EXPECT_LE(angleBetween(g, direction), reflectionDirectionBound(p)) << what;
}

void expectZero(glm::vec3 v, const char* what) {
  EXPECT_TRUE(v.x == 0.0f && v.y == 0.0f && v.z == 0.0f)
      << what << ": (" << v.x << ", " << v.y << ", " << v.z << ")";
}

void expectNan(glm::vec3 v, const char* what) {
  EXPECT_TRUE(allNan(v)) << what << ": (" << v.x << ", " << v.y << ", " << v.z << ")";
}

// ---------------------------------------------------------------------------------------------
// Normal lengths.

using NormalLengths = IsaPrecisionTest;

TEST_P(NormalLengths, DocumentedResultPerLength) {
  const Precision p = precision();
  const double lengths[] = {1e-30, 1e-20, 1e-18, 1.0, 1e18, 1e20, 1e30};
  std::vector<Vertex> v;
  for (double len : lengths) v.push_back({glm::vec3(1, 2, 3), scaledDirection(len)});
  const size_t zero = v.size();
  v.push_back({glm::vec3(1), glm::vec3(0.0f)});
  const size_t denormal = v.size();
  v.push_back({glm::vec3(1), glm::vec3(kDenormal, 0.0f, 0.0f)});
  const size_t denormal_mixed = v.size();
  v.push_back({glm::vec3(1), glm::vec3(kDenormal, -2.0f * kDenormal, 2.0f * kDenormal)});
  const size_t with_nan = v.size();
  v.push_back({glm::vec3(1), glm::vec3(0.0f, kNan, -1.0f)});
  const size_t with_inf = v.size();
  v.push_back({glm::vec3(1), glm::vec3(kInf, 0.0f, -1.0f)});
  const size_t with_neg_inf = v.size();
  v.push_back({glm::vec3(1), glm::vec3(0.0f, 0.0f, -kInf)});

  const meshdata::MeshData mesh = meshOf(v);
  GuardedOutputs out;
  ASSERT_TRUE(runPlan(normalScene(p), FrameConstants{}, mesh, isa(), &out));

  for (size_t i = 0; i < std::size(lengths); ++i) {
    const bool in_range = lengths[i] >= kFastRangeMin && lengths[i] <= kFastRangeMax;
    if (fastRange(p) && !in_range) continue;  // unspecified; the guards were checked
    const std::string what = "length " + std::to_string(lengths[i]);
    expectUnit(out.normalAt(i), glm::dvec3(0.6, 0.0, -0.8), p, what.c_str());
  }
  expectZero(out.normalAt(zero), "zero normal");
  if (fastRange(p)) {
    // Denormals read as zero under DAZ, and zero normalizes to zero.
    expectZero(out.normalAt(denormal), "denormal normal (DAZ)");
    expectZero(out.normalAt(denormal_mixed), "denormal normal (DAZ)");
  } else {
    expectUnit(out.normalAt(denormal), glm::dvec3(1, 0, 0), p, "denormal normal");
    expectUnit(out.normalAt(denormal_mixed), glm::dvec3(1, -2, 2), p, "denormal normal");
  }
  expectNan(out.normalAt(with_nan), "NaN component");
  if (!fastRange(p)) {
    expectNan(out.normalAt(with_inf), "+Inf component");
    expectNan(out.normalAt(with_neg_inf), "-Inf component");
  }
}

VERTEXPIPE_INSTANTIATE_ISA_PRECISION(NormalLengths);

// ---------------------------------------------------------------------------------------------
// Vertices at and near the eye, grazing reflections, huge and tiny positions.

using Reflections = IsaPrecisionTest;

TEST_P(Reflections, EyeGrazingAndWorkedExamples) {
  const Precision p = precision();
  const std::vector<Vertex> v = {
      {glm::vec3(0.0f), glm::vec3(0, 0, -1)},                    // 0: at the eye
      {glm::vec3(0, 0, 5), glm::vec3(0, 0, -1)},                 // 1: semantics worked example
      {glm::vec3(0, 0, 5), glm::vec3(0.6f, 0.0f, -0.8f)},        // 2: worked example
      {glm::vec3(1, 0, 0), glm::vec3(0, 0, -1)},                 // 3: exactly grazing
      {glm::vec3(1, 0, 1e-6f), glm::vec3(0, 0, -1)},             // 4: grazing by 1e-6
      {glm::vec3(1e-30f, 0, 0), glm::vec3(0, 0, -1)},            // 5: 1e-30 from the eye
      {glm::vec3(1e-30f, 1e-30f, 1e-30f), glm::vec3(0, 0, -1)},  // 6
      {glm::vec3(1e30f, 0, 0), glm::vec3(0, 0, -1)},             // 7: huge
      {glm::vec3(1e-18f, 0, 0), glm::vec3(0, 0, -1)},            // 8: fast range minimum
      {glm::vec3(1e18f, 0, 0), glm::vec3(0, 0, -1)},             // 9: fast range maximum
  };
  const meshdata::MeshData mesh = meshOf(v);
  GuardedOutputs out;
  ASSERT_TRUE(runPlan(reflectionScene(p, Viewer::kLocal), FrameConstants{}, mesh, isa(), &out));
  auto r = [&](size_t i) { return glm::vec3(out.texcoordAt(i)); };

  expectZero(r(0), "vertex at the eye: R = 0");
  expectReflection(r(1), glm::dvec3(0, 0, -1), p, "facing the camera");
  expectReflection(r(2), glm::dvec3(0.96, 0, -0.28), p, "worked example (0.96, 0, -0.28)");
  expectReflection(r(3), glm::dvec3(1, 0, 0), p, "exactly grazing: R = I");
  {
    // Grazing by 1e-6: R keeps I's x and mirrors its z; the angle with N is preserved.
    const glm::dvec3 i = glm::normalize(glm::dvec3(1, 0, 1e-6f));
    expectReflection(r(4), glm::dvec3(i.x, 0, -i.z), p, "grazing 1e-6");
    EXPECT_NEAR(glm::dot(glm::dvec3(r(4)), glm::dvec3(0, 0, -1)), i.z, reflectionLengthBound(p));
  }
  expectReflection(r(8), glm::dvec3(1, 0, 0), p, "|P_c| = 1e-18");
  expectReflection(r(9), glm::dvec3(1, 0, 0), p, "|P_c| = 1e18");
  if (!fastRange(p)) {
    expectReflection(r(5), glm::dvec3(1, 0, 0), p, "1e-30 from the eye");
    expectReflection(r(6), glm::dvec3(1, 1, -1), p, "(1e-30, 1e-30, 1e-30)");
    expectReflection(r(7), glm::dvec3(1, 0, 0), p, "|P_c| = 1e30");
  }
  // Positions pass through unchanged (identity view): no root involved, every mode.
  EXPECT_EQ(out.positionAt(7), glm::vec3(1e30f, 0, 0));
  EXPECT_EQ(out.positionAt(5), glm::vec3(1e-30f, 0, 0));
}

TEST_P(Reflections, OrthogonalViewerBothHandednesses) {
  const Precision p = precision();
  const std::vector<Vertex> v = {
      {glm::vec3(3, 2, 1), glm::vec3(0, 0, -1)},
      {glm::vec3(0.0f), glm::vec3(0.6f, 0.0f, -0.8f)},  // at the eye: irrelevant when orthogonal
      {glm::vec3(1e30f), glm::vec3(1, 0, 0)},           // grazing: R = f
  };
  const meshdata::MeshData mesh = meshOf(v);
  GuardedOutputs left, right;
  ASSERT_TRUE(runPlan(reflectionScene(p, Viewer::kOrthogonal, Handedness::kLeft), FrameConstants{},
                      mesh, isa(), &left));
  ASSERT_TRUE(runPlan(reflectionScene(p, Viewer::kOrthogonal, Handedness::kRight), FrameConstants{},
                      mesh, isa(), &right));
  // Left-handed f = (0,0,1): R = (-2NzNx, -2NzNy, 1 - 2Nz^2).
  expectReflection(glm::vec3(left.texcoordAt(0)), glm::dvec3(0, 0, -1), p, "left, facing");
  expectReflection(glm::vec3(left.texcoordAt(1)), glm::dvec3(0.96, 0, -0.28), p, "left, 0.6/-0.8");
  expectReflection(glm::vec3(left.texcoordAt(2)), glm::dvec3(0, 0, 1), p, "left, grazing: R = f");
  // Right-handed f = (0,0,-1).
  expectReflection(glm::vec3(right.texcoordAt(0)), glm::dvec3(0, 0, 1), p, "right, N = -f");
  expectReflection(glm::vec3(right.texcoordAt(1)), glm::dvec3(-0.96, 0, 0.28), p,
                   "right, 0.6/-0.8");
  expectReflection(glm::vec3(right.texcoordAt(2)), glm::dvec3(0, 0, -1), p,
                   "right, grazing: R = f");
}

VERTEXPIPE_INSTANTIATE_ISA_PRECISION(Reflections);

// ---------------------------------------------------------------------------------------------
// The sphere map's singular point m = 0 and its prescaling.

using SphereMap = IsaPrecisionTest;

TEST_P(SphereMap, ForwardAxisEyeAndHugeReflections) {
  const Precision p = precision();
  const std::vector<Vertex> v = {
      {glm::vec3(0, 0, 5), glm::vec3(1, 0, 0)},            // 0: I = f, N _|_ f: R = f, m = 0
      {glm::vec3(0.0f), glm::vec3(0, 0, -1)},              // 1: at the eye: R = 0
      {glm::vec3(0, 0, 5), glm::vec3(0.6f, 0.0f, -0.8f)},  // 2: R = (0.96, 0, -0.28)
      {glm::vec3(0, 0, 5), glm::vec3(0, 0, -1)},           // 3: R = -f
  };
  const meshdata::MeshData mesh = meshOf(v);
  GuardedOutputs local, ortho, right;
  ASSERT_TRUE(runPlan(sphereScene(p, Viewer::kLocal), FrameConstants{}, mesh, isa(), &local));
  ASSERT_TRUE(runPlan(sphereScene(p, Viewer::kOrthogonal), FrameConstants{}, mesh, isa(), &ortho));
  ASSERT_TRUE(runPlan(sphereScene(p, Viewer::kLocal, Handedness::kRight), FrameConstants{}, mesh,
                      isa(), &right));
  const glm::vec4 centre(0.5f, 0.5f, 0.0f, 0.0f);
  // m = 0 gives the centre in every mode (never NaN), both viewers.
  EXPECT_EQ(local.texcoordAt(0), centre) << "local, R = f (m = 0)";
  EXPECT_EQ(ortho.texcoordAt(0), centre) << "orthogonal, R = f (m = 0)";
  EXPECT_EQ(local.texcoordAt(1), centre) << "vertex at the eye: R = 0, m = 2";
  // s = Rx/m + 1/2 with m = 2 sqrt(0.96^2 + 1.28^2) = 3.2: (0.8, 0.5).
  const double tolerance = reflectionLengthBound(p) + 1e-7;
  EXPECT_NEAR(local.texcoordAt(2).x, 0.8, tolerance);
  EXPECT_NEAR(local.texcoordAt(2).y, 0.5, tolerance);
  EXPECT_NEAR(local.texcoordAt(3).x, 0.5, tolerance);
  EXPECT_NEAR(local.texcoordAt(3).y, 0.5, tolerance);
  // Right-handed: the camera looks down -z, so P_c = (0,0,5) is behind it and I = (0,0,1):
  // N = (1,0,0) still gives R = (0,0,1), now -f, m = 2 sqrt(0 + 0 + 2^2): the centre.
  EXPECT_NEAR(right.texcoordAt(0).x, 0.5, tolerance);
  EXPECT_NEAR(right.texcoordAt(0).y, 0.5, tolerance);

  // Right-handed m = 0: R = f = (0,0,-1), e.g. a vertex in front (P_c.z < 0) with N _|_ f.
  const meshdata::MeshData front = meshOf({{glm::vec3(0, 0, -5), glm::vec3(0, 1, 0)}});
  GuardedOutputs right_front;
  ASSERT_TRUE(runPlan(sphereScene(p, Viewer::kLocal, Handedness::kRight), FrameConstants{}, front,
                      isa(), &right_front));
  EXPECT_EQ(right_front.texcoordAt(0), centre) << "right-handed, R = f (m = 0)";
}

TEST_P(SphereMap, ExactModesPrescaleHugeReflections) {
  const Precision p = precision();
  // Without normalization the raw normal enters the reflection: N = 1e18 * (0.6, 0, -0.8)
  // gives |R| of about 1.6e36, whose square overflows float. Exact modes prescale m.
  SceneDesc scene = sphereScene(p, Viewer::kLocal);
  scene.normalize = false;
  const meshdata::MeshData mesh = meshOf({{glm::vec3(0, 0, 5), scaledDirection(1e18)}});
  GuardedOutputs out;
  ASSERT_TRUE(runPlan(scene, FrameConstants{}, mesh, isa(), &out));
  if (fastRange(p)) return;  // |R| is far outside [1e-18, 1e18]: unspecified
  EXPECT_NEAR(out.texcoordAt(0).x, 0.8, 1e-6);
  EXPECT_NEAR(out.texcoordAt(0).y, 0.5, 1e-6);
}

VERTEXPIPE_INSTANTIATE_ISA_PRECISION(SphereMap);

// ---------------------------------------------------------------------------------------------
// Non-uniform scales, singular bones, weights that do not sum to one.

// Compares positions and normals with the double reference inside the documented bounds.
void expectMatchesReference(const SceneDesc& scene, const FrameConstants& frame,
                            const meshdata::MeshData& mesh, const GuardedOutputs& out,
                            Precision p) {
  const reference::OutputBuffers<double> ref = runReference(scene, frame, mesh);
  for (size_t i = 0; i < mesh.vertexCount(); ++i) {
    const glm::dvec3 rp(ref.position[0][i], ref.position[1][i], ref.position[2][i]);
    const glm::dvec3 gp(out.positionAt(i));
    EXPECT_LE(glm::length(gp - rp), kPositionRelativeBound * std::max(glm::length(rp), 1.0))
        << "position of vertex " << i;
    if ((scene.outputs & kOutputNormal) == 0) continue;
    const glm::dvec3 rn(ref.normal[0][i], ref.normal[1][i], ref.normal[2][i]);
    const glm::dvec3 gn(out.normalAt(i));
    if (glm::length(rn) == 0.0) {
      expectZero(out.normalAt(i), "zero reference normal");
      continue;
    }
    EXPECT_LE(angleBetween(gn, rn), kDirectionBound) << "normal direction of vertex " << i;
    if (scene.normalize) {
      EXPECT_LE(std::fabs(glm::length(gn) - 1.0), unitLengthBound(p))
          << "normal length of vertex " << i;
    }
  }
}

using Transforms = IsaPrecisionTest;

TEST_P(Transforms, NonUniformScalesFrom1e6To1e_6) {
  const Precision p = precision();
  const std::vector<glm::mat4> bones = {
      glm::scale(glm::mat4(1.0f), glm::vec3(1e-6f, 1.0f, 1.0f)),
      glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 1e6f, 1.0f)),
      glm::scale(glm::mat4(1.0f), glm::vec3(1e-6f, 1.0f, 1e6f)),
      glm::scale(glm::mat4(1.0f), glm::vec3(1e6f, 1e6f, 1e-6f)),
      glm::rotate(glm::mat4(1.0f), 0.7f, glm::vec3(1, 2, 3)) *
          glm::scale(glm::mat4(1.0f), glm::vec3(1e-3f, 1e3f, 1.0f)),
  };
  std::vector<Vertex> v;
  const glm::vec3 normals[] = {glm::normalize(glm::vec3(1, 1, 1)),
                               glm::normalize(glm::vec3(0.2f, -0.9f, 0.4f)), glm::vec3(0, 0, -1)};
  for (uint16_t b = 0; b < bones.size(); ++b)
    for (const glm::vec3& n : normals) {
      Vertex x{glm::vec3(0.5f, -2.0f, 3.0f), n};
      x.bones[0] = b;
      v.push_back(x);
    }
  const meshdata::MeshData mesh = meshOf(v, 1, bones);
  SceneDesc scene = normalScene(p);
  scene.influences = 1;
  scene.bone_count = static_cast<uint32_t>(bones.size());
  FrameConstants frame;
  frame.bones = mesh.palette.data();
  frame.bone_count = mesh.palette.size();
  GuardedOutputs out;
  ASSERT_TRUE(runPlan(scene, frame, mesh, isa(), &out));
  expectMatchesReference(scene, frame, mesh, out, p);
}

TEST_P(Transforms, SingularBonesUseTheCofactorMatrix) {
  const Precision p = precision();
  const std::vector<glm::mat4> bones = {
      glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 1.0f, 0.0f)),  // flattened along z
      glm::scale(glm::mat4(1.0f), glm::vec3(0.0f)),              // scaled to nothing
      glm::mat4(1.0f),
  };
  Vertex flattened{glm::vec3(1, 2, 3), glm::vec3(0.6f, 0.0f, -0.8f)};
  Vertex vanished = flattened;
  vanished.bones[0] = 1;
  Vertex half = flattened;
  half.bones[0] = 1;
  half.bones[1] = 2;
  half.weights[0] = 0.5f;
  half.weights[1] = 0.5f;
  const meshdata::MeshData mesh = meshOf({flattened, vanished, half}, 2, bones);
  SceneDesc scene = normalScene(p);
  scene.influences = 2;
  scene.bone_count = 3;
  FrameConstants frame;
  frame.bones = mesh.palette.data();
  frame.bone_count = mesh.palette.size();
  GuardedOutputs out;
  ASSERT_TRUE(runPlan(scene, frame, mesh, isa(), &out));
  // cof(diag(1,1,0)) = diag(0,0,1): the normal turns to the flattened axis.
  expectUnit(out.normalAt(0), glm::dvec3(0, 0, -1), p, "bone flattened along z");
  EXPECT_EQ(out.positionAt(0), glm::vec3(1, 2, 0));
  // cof(0) = 0: no direction left; zero normalizes to zero.
  expectZero(out.normalAt(1), "bone scaled to zero");
  expectZero(out.positionAt(1), "bone scaled to zero: position");
  // Half on the vanished bone: the other bone alone sets the direction, P halves.
  expectUnit(out.normalAt(2), glm::dvec3(0.6, 0, -0.8), p, "half on a vanished bone");
  EXPECT_EQ(out.positionAt(2), glm::vec3(0.5f, 1.0f, 1.5f));
}

TEST_P(Transforms, WeightsAreNeverRenormalised) {
  const Precision p = precision();
  const std::vector<glm::mat4> bones = {
      glm::translate(glm::mat4(1.0f), glm::vec3(1, 0, 0)) *
          glm::rotate(glm::mat4(1.0f), 0.5f, glm::vec3(0, 1, 0)),
      glm::translate(glm::mat4(1.0f), glm::vec3(0, 2, 0)) *
          glm::scale(glm::mat4(1.0f), glm::vec3(2.0f)),
  };
  auto vertex = [](uint16_t b0, float w0, uint16_t b1, float w1) {
    Vertex x{glm::vec3(0.3f, -0.7f, 1.1f), glm::normalize(glm::vec3(0.2f, 0.5f, -0.8f))};
    x.bones[0] = b0;
    x.bones[1] = b1;
    x.weights[0] = w0;
    x.weights[1] = w1;
    return x;
  };
  const std::vector<Vertex> v = {
      vertex(0, 0.5f, 0, -0.5f),   // 0: sum 0 on one bone: P_c = 0, N_c = 0 -> 0
      vertex(0, 0.5f, 1, -0.5f),   // 1: sum 0 across bones
      vertex(0, 0.25f, 1, 0.25f),  // 2: sum 0.5
      vertex(0, 0.6f, 1, 0.6f),    // 3: sum 1.2 (extrapolates)
      vertex(0, 1.5f, 1, -0.5f),   // 4: a negative weight
      vertex(1, 1.0f, 0, 0.0f),    // 5: all weight on one bone
  };
  const meshdata::MeshData mesh = meshOf(v, 2, bones);
  SceneDesc scene = normalScene(p);
  scene.influences = 2;
  scene.bone_count = 2;
  FrameConstants frame;
  frame.bones = mesh.palette.data();
  frame.bone_count = mesh.palette.size();
  GuardedOutputs out;
  ASSERT_TRUE(runPlan(scene, frame, mesh, isa(), &out));
  expectZero(out.positionAt(0), "weights 0.5, -0.5 on one bone: position");
  expectZero(out.normalAt(0), "weights 0.5, -0.5 on one bone: normal");
  expectMatchesReference(scene, frame, mesh, out, p);
  // All weight on bone 1: P_c = 2 P + (0, 2, 0).
  const glm::vec3 expected = 2.0f * glm::vec3(0.3f, -0.7f, 1.1f) + glm::vec3(0, 2, 0);
  EXPECT_LE(glm::length(out.positionAt(5) - expected), 1e-6f);

  // Implicit last weight: w2 = 1 - (w0 + w1), summed left to right; (0.7, 0.5) -> -0.2.
  SceneDesc implicit = scene;
  implicit.weight_mode = WeightMode::kImplicitLast;
  implicit.influences = 3;
  std::vector<Vertex> vi = {vertex(0, 0.7f, 1, 0.5f), vertex(0, 0.0f, 1, 0.0f)};
  for (Vertex& x : vi) x.bones[2] = 1;
  const meshdata::MeshData mesh_implicit = meshOf(vi, 3, bones);
  frame.bones = mesh_implicit.palette.data();
  GuardedOutputs out_implicit;
  ASSERT_TRUE(runPlan(implicit, frame, mesh_implicit, isa(), &out_implicit));
  expectMatchesReference(implicit, frame, mesh_implicit, out_implicit, p);
}

// Eight influences, the run-time count's path: weights summing to one over eight bones, to
// 1.25 (never renormalised), all on the eighth influence, and the eighth implied.
TEST_P(Transforms, EightInfluencesSumAndImplyTheLastWeight) {
  const Precision p = precision();
  std::vector<glm::mat4> bones;
  for (int b = 0; b < 8; ++b) {
    bones.push_back(glm::translate(glm::mat4(1.0f), glm::vec3(static_cast<float>(b), 0, 0)) *
                    glm::rotate(glm::mat4(1.0f), 0.2f * static_cast<float>(b), glm::vec3(0, 1, 0)));
  }
  auto vertex = [](const float(&w)[8]) {
    Vertex x{glm::vec3(0.3f, -0.7f, 1.1f), glm::normalize(glm::vec3(0.2f, 0.5f, -0.8f))};
    for (int j = 0; j < 8; ++j) {
      x.bones[j] = static_cast<uint16_t>(7 - j);
      x.weights[j] = w[j];
    }
    return x;
  };
  const std::vector<Vertex> v = {
      vertex({0.125f, 0.125f, 0.125f, 0.125f, 0.125f, 0.125f, 0.125f, 0.125f}),  // sum 1
      vertex({0.25f, 0.125f, 0.125f, 0.125f, 0.25f, 0.125f, 0.125f, 0.125f}),    // sum 1.25
      vertex({0, 0, 0, 0, 0, 0, 0, 1.0f}),                                       // bone 0 alone
      vertex({0.5f, 0, 0, 0, 0.25f, 0.25f, 0.25f, 0}),  // implied eighth: -0.25
  };
  const meshdata::MeshData mesh = meshOf(v, 8, bones);
  SceneDesc scene = normalScene(p);
  scene.influences = 8;
  scene.bone_count = 8;
  FrameConstants frame;
  frame.bones = mesh.palette.data();
  frame.bone_count = mesh.palette.size();
  for (WeightMode mode : {WeightMode::kExplicit, WeightMode::kImplicitLast}) {
    for (IndexType type : {IndexType::kU8, IndexType::kU16}) {
      scene.weight_mode = mode;
      scene.index_type = type;
      GuardedOutputs out;
      ASSERT_TRUE(runPlan(scene, frame, mesh, isa(), &out));
      expectMatchesReference(scene, frame, mesh, out, p);
      // The mean of the translations 0..7 in x is 3.5 (rotations keep y).
      EXPECT_NEAR(out.positionAt(0).y, -0.7f, 1e-6f);
      if (mode == WeightMode::kExplicit) {
        // All weight on the eighth influence, bone 0: the point unmoved.
        EXPECT_LE(glm::length(out.positionAt(2) - glm::vec3(0.3f, -0.7f, 1.1f)), 1e-6f);
      }
    }
  }
}

TEST_P(Transforms, HugeAndTinyCoordinates) {
  const Precision p = precision();
  const std::vector<Vertex> v = {
      {glm::vec3(1e30f, -1e30f, 2e30f), glm::vec3(0, 0, -1)},
      {glm::vec3(-3e30f, 1e29f, 0.0f), glm::vec3(0, 0, -1)},
      {glm::vec3(1e-30f, 2e-30f, -1e-30f), glm::vec3(0, 0, -1)},
      {glm::vec3(1e-20f, -1e-25f, 3e-30f), glm::vec3(0, 0, -1)},
  };
  const meshdata::MeshData mesh = meshOf(v);
  SceneDesc scene = normalScene(p);
  FrameConstants frame;
  frame.world = glm::rotate(glm::mat4(1.0f), 0.4f, glm::vec3(3, -1, 2));
  GuardedOutputs out;
  ASSERT_TRUE(runPlan(scene, frame, mesh, isa(), &out));
  const reference::OutputBuffers<double> ref = runReference(scene, frame, mesh);
  for (size_t i = 0; i < v.size(); ++i) {
    const glm::dvec3 rp(ref.position[0][i], ref.position[1][i], ref.position[2][i]);
    EXPECT_LE(glm::length(glm::dvec3(out.positionAt(i)) - rp),
              kPositionRelativeBound * glm::length(rp))
        << "vertex " << i;
  }

  // Denormal positions: exact modes keep them; fast and refined read them as zero (DAZ).
  const meshdata::MeshData denormal = meshOf({{glm::vec3(kDenormal, 0, -kDenormal)}});
  GuardedOutputs out_denormal;
  ASSERT_TRUE(runPlan(scene, FrameConstants{}, denormal, isa(), &out_denormal));
  if (fastRange(p)) {
    expectZero(out_denormal.positionAt(0), "denormal position under DAZ");
  } else {
    EXPECT_EQ(out_denormal.positionAt(0), glm::vec3(kDenormal, 0, -kDenormal));
  }
}

VERTEXPIPE_INSTANTIATE_ISA_PRECISION(Transforms);

// ---------------------------------------------------------------------------------------------
// Tangents: zero, along the normal, NaN w, mirrored matrices (docs/semantics.md, section 3a).

// Every tangent switch on: Gram-Schmidt, normalization, the bitangent, w flipped under a mirror.
SceneDesc tangentScene(Precision p) {
  SceneDesc s = normalScene(p);
  s.outputs |= kOutputTangent | kOutputBitangent;
  s.orthogonalize_tangent = true;
  return s;
}

uint32_t bitsOf(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

using TangentExtremes = IsaPrecisionTest;

TEST_P(TangentExtremes, ZeroTangent) {
  for (bool orthogonalize : {false, true}) {
    SceneDesc scene = tangentScene(precision());
    scene.orthogonalize_tangent = orthogonalize;
    std::vector<Vertex> v(5);
    for (Vertex& x : v) x.tangent = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    GuardedOutputs out;
    ASSERT_TRUE(runPlan(scene, FrameConstants{}, meshOf(v), isa(), &out));
    for (size_t i = 0; i < v.size(); ++i) {
      expectZero(glm::vec3(out.tangentAt(i)), "zero tangent");
      expectZero(out.bitangentAt(i), "bitangent of a zero tangent");
      EXPECT_EQ(out.tangentAt(i).w, 1.0f);
    }
  }
}

TEST_P(TangentExtremes, TangentParallelToTheNormal) {
  // Along the normal exactly, and within rounding of it after a rotation (which moves N by the
  // inverse transpose and T by the matrix: the same rotation, up to rounding).
  const glm::vec3 n = glm::normalize(glm::vec3(0.3f, -0.5f, -0.8f));
  std::vector<Vertex> v;
  for (float scale : {1.0f, -2.0f, 1e-20f, 1e20f}) {
    Vertex x{glm::vec3(1.0f), n};
    x.tangent = glm::vec4(n * scale, -1.0f);
    v.push_back(x);
  }
  FrameConstants frame;
  frame.world = glm::rotate(glm::mat4(1.0f), 0.9f, glm::vec3(1.0f, 2.0f, -1.0f));
  GuardedOutputs out;
  ASSERT_TRUE(runPlan(tangentScene(precision()), frame, meshOf(v), isa(), &out));
  for (size_t i = 0; i < v.size(); ++i) {
    expectZero(glm::vec3(out.tangentAt(i)), "tangent along the normal");
    expectZero(out.bitangentAt(i), "bitangent of a tangent along the normal");
  }
  // A tangent 1e-3 rad off the normal keeps its perpendicular part, normalized, in the
  // reference's direction: Gram-Schmidt's angle error grows as the float rounding of T_c and
  // N_c divided by the sine of their angle, here 1e-3.
  const glm::vec3 off = glm::normalize(glm::cross(n, glm::vec3(1, 0, 0)));
  Vertex x{glm::vec3(1.0f), n};
  x.tangent = glm::vec4(n + 1e-3f * off, 1.0f);
  const SceneDesc scene = tangentScene(precision());
  const meshdata::MeshData nearly = meshOf({x});
  ASSERT_TRUE(runPlan(scene, FrameConstants{}, nearly, isa(), &out));
  const reference::OutputBuffers<double> ref = runReference(scene, FrameConstants{}, nearly);
  const glm::dvec3 want(ref.tangent[0][0], ref.tangent[1][0], ref.tangent[2][0]);
  const glm::dvec3 got(glm::vec3(out.tangentAt(0)));
  EXPECT_LE(std::fabs(glm::length(got) - 1.0), unitLengthBound(precision()));
  EXPECT_LE(angleBetween(got, want), 4.0 * FLT_EPSILON / 1e-3) << "nearly parallel";
}

TEST_P(TangentExtremes, NaNTangentW) {
  const uint32_t kNaNs[] = {0x7FC00000u, 0xFFC00001u, 0x7F800001u, 0x7FFFFFFFu};
  for (TangentSign sign : {TangentSign::kFlipWhenMirrored, TangentSign::kCopy}) {
    for (bool mirrored : {false, true}) {
      SceneDesc scene = tangentScene(precision());
      scene.tangent_sign = sign;
      std::vector<Vertex> v;
      for (uint32_t bits : kNaNs) {
        Vertex x;
        float w;
        std::memcpy(&w, &bits, sizeof w);
        x.tangent.w = w;
        v.push_back(x);
      }
      FrameConstants frame;
      if (mirrored) frame.world = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, -1.0f, 1.0f));
      GuardedOutputs out;
      ASSERT_TRUE(runPlan(scene, frame, meshOf(v), isa(), &out));
      const uint32_t flip = mirrored && sign == TangentSign::kFlipWhenMirrored ? 0x80000000u : 0u;
      for (size_t i = 0; i < v.size(); ++i) {
        EXPECT_EQ(bitsOf(out.tangentAt(i).w), kNaNs[i] ^ flip) << "w of vertex " << i;
        expectNan(out.bitangentAt(i), "bitangent of a NaN w");
        expectUnit(glm::vec3(out.tangentAt(i)), glm::dvec3(1, 0, 0), precision(), "tangent");
      }
    }
  }
}

TEST_P(TangentExtremes, MirroredMatrixFlipsW) {
  // One mirrored bone, one plain, and a blend of a mirrored bone with a plain one of larger
  // weight (det > 0: not flipped). The bitangent of the mirrored bone stays the transformed one.
  const glm::mat4 rotation = glm::rotate(glm::mat4(1.0f), 0.4f, glm::vec3(0.0f, 1.0f, 0.0f));
  const glm::mat4 mirror = rotation * glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f));
  const std::vector<glm::mat4> bones = {rotation, mirror};
  std::vector<Vertex> v(3);
  v[0].bones[0] = 0;
  v[1].bones[0] = 1;
  v[2].bones[0] = 0, v[2].bones[1] = 1, v[2].weights[0] = 0.75f, v[2].weights[1] = 0.25f;
  const meshdata::MeshData mesh = meshOf(v, 2, bones);
  FrameConstants frame;
  frame.bones = mesh.palette.data();
  frame.bone_count = mesh.palette.size();
  for (TangentSign sign : {TangentSign::kFlipWhenMirrored, TangentSign::kCopy}) {
    SceneDesc scene = tangentScene(precision());
    scene.influences = 2;
    scene.bone_count = 2;
    scene.tangent_sign = sign;
    GuardedOutputs out;
    ASSERT_TRUE(runPlan(scene, frame, mesh, isa(), &out));
    const bool flips = sign == TangentSign::kFlipWhenMirrored;
    EXPECT_EQ(out.tangentAt(0).w, 1.0f);
    EXPECT_EQ(out.tangentAt(1).w, flips ? -1.0f : 1.0f);
    EXPECT_EQ(out.tangentAt(2).w, 1.0f);
    // The input bitangent cross(N, T) * w = cross((0, 0, -1), (1, 0, 0)) = (0, -1, 0), moved by
    // the mirrored bone, is (0, -1, 0) again; without the flip it comes out reversed.
    const glm::dvec3 moved(glm::mat3(mirror) * glm::vec3(0.0f, -1.0f, 0.0f));
    const glm::dvec3 b(out.bitangentAt(1));
    EXPECT_LE(angleBetween(b, flips ? moved : -moved), reflectionDirectionBound(precision()));
  }
}

VERTEXPIPE_INSTANTIATE_ISA_PRECISION(TangentExtremes);

// ---------------------------------------------------------------------------------------------
// The caller's floating-point control state.

#if VERTEXPIPE_TEST_HAVE_MXCSR
// Morph targets (semantics.md section 2a) against the double reference. The kernels sum in
// float from P, target by target; the bound is the one of recursive summation: per component,
// |got - reference| <= (K + 1) 2^-23 (|P| + sum_k |w_k d_k|), whatever cancellation leaves.
struct MorphCase {
  std::vector<Vertex> vertices;
  std::vector<std::vector<glm::vec3>> position_deltas, normal_deltas;  // [target][vertex]
  std::vector<float> weights;
};

// Runs `scene` (dense targets) on `isa` and checks every vertex against the reference.
void expectMorphMatchesReference(const SceneDesc& scene, const MorphCase& c, Isa isa,
                                 GuardedOutputs* out) {
  const meshdata::MeshData mesh = meshOf(c.vertices);
  const size_t n = mesh.vertexCount(), targets = c.weights.size();
  std::vector<std::vector<float>> deltas(targets, std::vector<float>(6 * n));
  std::vector<MorphTarget> streams(targets);
  for (size_t k = 0; k < targets; ++k) {
    for (int a = 0; a < 3; ++a) {
      for (size_t v = 0; v < n; ++v) {
        deltas[k][a * n + v] = c.position_deltas[k][v][a];
        deltas[k][(3 + a) * n + v] = c.normal_deltas[k][v][a];
      }
      streams[k].position[a] = {deltas[k].data() + a * n, n};
      if (scene.morph.normals) streams[k].normal[a] = {deltas[k].data() + (3 + a) * n, n};
    }
  }
  InputStreams in = mesh.streams(scene);
  in.morph_targets = streams.data();
  in.morph_target_count = targets;
  FrameConstants frame;
  frame.morph_weights = c.weights.data();
  frame.morph_weight_count = targets;
  PlanOptions options;
  options.isa = isa;
  Plan plan;
  ASSERT_TRUE(Plan::create(scene, options, &plan).ok());
  ASSERT_TRUE(plan.setFrame(frame).ok());
  out->allocate(scene, n);
  const Status s = plan.run(in, out->streams(), n);
  ASSERT_TRUE(s.ok()) << s.field << ": " << s.message;
  EXPECT_TRUE(out->guardsIntact());

  reference::OutputBuffers<double> ref;
  ref.allocate(scene, n);
  reference::run<double>(scene, reference::prepareFrame<double>(scene, frame), in, 0, n,
                         ref.arrays());
  const double u = std::ldexp(1.0, -23) * static_cast<double>(targets + 1);
  for (size_t v = 0; v < n; ++v) {
    for (int a = 0; a < 3; ++a) {
      double magnitude = std::fabs(c.vertices[v].position[a]);
      for (size_t k = 0; k < targets; ++k) {
        magnitude += std::fabs(double{c.weights[k]} * c.position_deltas[k][v][a]);
      }
      EXPECT_LE(std::fabs(out->position[a][v] - ref.position[a][v]), u * magnitude)
          << "position " << a << " of vertex " << v;
    }
    if (!scene.morph.normals) continue;
    const glm::dvec3 rn(ref.normal[0][v], ref.normal[1][v], ref.normal[2][v]);
    if (glm::length(rn) == 0.0) {
      expectZero(out->normalAt(v), "zero morphed normal");
    } else if (scene.morph.renormalize || scene.normalize) {
      EXPECT_LE(angleBetween(glm::dvec3(out->normalAt(v)), rn), kDirectionBound)
          << "normal of vertex " << v;
    }
  }
}

TEST_P(Transforms, MorphTargetsAgainstTheDoubleReference) {
  SceneDesc scene = normalScene(precision());
  scene.normalize = false;  // what reaches the output is the morph's (renormalized) normal
  scene.morph.normals = true;
  scene.morph.renormalize = true;
  // 64 targets, every weight non-zero, mixed signs and magnitudes 1e-3..1e3.
  MorphCase many;
  for (int v = 0; v < 37; ++v) {
    many.vertices.push_back({glm::vec3(0.5f * v - 9.0f, 1.0f, -2.0f), glm::vec3(0, 0, -1)});
  }
  for (uint32_t k = 0; k < kMaxMorphTargets; ++k) {
    const float w = std::ldexp(k % 2 == 0 ? 1.0f : -1.0f, static_cast<int>(k % 21) - 10);
    many.weights.push_back(w);
    std::vector<glm::vec3> dp, dn;
    for (int v = 0; v < 37; ++v) {
      dp.push_back(glm::vec3(0.01f * (v - 18), 0.3f / (k + 1), std::sin(float(k + v))) / w);
      dn.push_back(glm::vec3(0.001f * k, -0.002f * v, 0.0f));
    }
    many.position_deltas.push_back(dp);
    many.normal_deltas.push_back(dn);
  }
  scene.morph.targets = kMaxMorphTargets;
  GuardedOutputs out;
  expectMorphMatchesReference(scene, many, isa(), &out);

  // Exact cancellation: P = (1, 2, 3) + 1 * (-1, -2, -3) = 0, N = (0, 0, -1) + 1 * (0, 0, 1) = 0
  // (renormalized: stays zero); then a morphed normal of length 1e-30, renormalized to unit in
  // every mode (the renormalization is exact: prescaled, and 1e-30 is no denormal).
  MorphCase cancel;
  cancel.vertices = {{glm::vec3(1, 2, 3), glm::vec3(0, 0, -1)},
                     {glm::vec3(1, 2, 3), glm::vec3(0, 0, -1)}};
  cancel.weights = {1.0f};
  cancel.position_deltas = {{glm::vec3(-1, -2, -3), glm::vec3(0)}};
  cancel.normal_deltas = {{glm::vec3(0, 0, 1), glm::vec3(6e-31f, 0.0f, 1.0f - 8e-31f)}};
  scene.morph.targets = 1;
  GuardedOutputs cancelled;
  expectMorphMatchesReference(scene, cancel, isa(), &cancelled);
  expectZero(cancelled.positionAt(0), "cancelled position");
  expectZero(cancelled.normalAt(0), "cancelled normal");
  // (6e-31, 0, -8e-31) in float: the -1 + (1 - 8e-31) rounds to 0 in float, so the morphed
  // normal is (6e-31, 0, 0) and renormalizes to (1, 0, 0).
  EXPECT_EQ(cancelled.normalAt(1), glm::vec3(1, 0, 0));
}

using CallerMxcsr = IsaPrecisionTest;

TEST_P(CallerMxcsr, ModeStateIsSetAndTheCallersRestored) {
  const Precision p = precision();
  constexpr unsigned kFtzDaz = 0x8040u;  // FTZ (bit 15) | DAZ (bit 6)
  const meshdata::MeshData mesh = meshOf({{glm::vec3(1, 2, 3), glm::vec3(kDenormal, 0, 0)}});
  PlanOptions options;
  options.isa = isa();
  options.honour_environment = false;
  Plan plan;
  ASSERT_TRUE(Plan::create(normalScene(p), options, &plan).ok());
  ASSERT_TRUE(plan.setFrame(FrameConstants{}).ok());

  const unsigned original = _mm_getcsr();
  for (const bool caller_flushes : {false, true}) {
    // Round toward zero as well, so a restore that only fixes FTZ/DAZ is caught.
    const unsigned caller =
        ((original & ~kFtzDaz) & ~0x6000u) | 0x6000u | (caller_flushes ? kFtzDaz : 0u);
    GuardedOutputs out;
    out.allocate(normalScene(p), 1);
    _mm_setcsr(caller);
    const Status s = plan.run(mesh.streams(normalScene(p)), out.streams(), 1);
    const unsigned after = _mm_getcsr();
    _mm_setcsr(original);
    ASSERT_TRUE(s.ok()) << s.message;
    EXPECT_EQ(after, caller) << "run() must restore the caller's MXCSR";
    const std::string what =
        std::string("denormal normal, caller FTZ/DAZ ") + (caller_flushes ? "on" : "off");
    if (fastRange(p))
      expectZero(out.normalAt(0), what.c_str());
    else
      expectUnit(out.normalAt(0), glm::dvec3(1, 0, 0), p, what.c_str());
  }
}

VERTEXPIPE_INSTANTIATE_ISA_PRECISION(CallerMxcsr);
#endif

}  // namespace
}  // namespace vertexpipe::accuracy_test
