// SPDX-License-Identifier: MIT
// Randomised property tests (issue 5 item 4). Fixed seeds, so a failure reproduces; each test
// prints how many vertices it checked. The bounds are those of accuracy_harness.h and
// docs/accuracy.md.
#include <cmath>
#include <cstdio>
#include <cstring>

#include <glm/ext/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "accuracy_harness.h"

namespace vertexpipe::accuracy_test {
namespace {

// The sanitizer build runs the same checks on fewer vertices.
#if defined(__SANITIZE_ADDRESS__)
constexpr size_t kScale = 16;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr size_t kScale = 16;
#else
constexpr size_t kScale = 1;
#endif
#else
constexpr size_t kScale = 1;
#endif

void reportCount(const char* property, size_t vertices, Isa isa, Precision p) {
  std::printf("[ property ] %s: %zu random vertices checked (%s, %s)\n", property, vertices,
              isaName(isa), precisionName(p));
}

glm::vec3 randomUnit(meshdata::Rng& rng) {
  for (;;) {
    const glm::vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const float d = glm::dot(v, v);
    if (d > 1e-4f && d <= 1.0f) return v / std::sqrt(d);
  }
}

// Log-uniform length in [10^lo, 10^hi].
float randomLength(meshdata::Rng& rng, float lo, float hi) {
  return std::pow(10.0f, rng.uniform(lo, hi));
}

using Properties = IsaPrecisionTest;

// Normalized normals have |length - 1| within the mode's bound, for lengths across the fast
// modes' whole valid range and under non-uniform world scales.
TEST_P(Properties, NormalizedNormalsAreUnit) {
  const Precision p = precision();
  const size_t n = 200000 / kScale;
  meshdata::Rng rng(0xacc0001);
  std::vector<Vertex> v(n);
  for (Vertex& x : v) {
    x.position = randomUnit(rng) * rng.uniform(0.5f, 2.0f);
    x.normal = randomUnit(rng) * randomLength(rng, -15.0f, 15.0f);
  }
  const meshdata::MeshData mesh = meshOf(v);
  SceneDesc scene;
  scene.normalize = true;
  scene.outputs = kOutputNormal;
  scene.precision = p;
  FrameConstants frame;
  frame.world = glm::rotate(glm::mat4(1.0f), 1.1f, glm::vec3(1, -2, 0.5f)) *
                glm::scale(glm::mat4(1.0f), glm::vec3(0.01f, 3.0f, 70.0f));
  GuardedOutputs out;
  ASSERT_TRUE(runPlan(scene, frame, mesh, isa(), &out));
  double worst = 0.0;
  size_t worst_vertex = 0;
  for (size_t i = 0; i < n; ++i) {
    const double e = std::fabs(glm::length(glm::dvec3(out.normalAt(i))) - 1.0);
    if (!(e <= worst)) {
      worst = e;
      worst_vertex = i;
    }
  }
  EXPECT_LE(worst, unitLengthBound(p)) << "vertex " << worst_vertex;
  reportCount("normalized normals unit", n, isa(), p);
}

// Reflection preserves length (|R| = |I| = 1 for a unit normal) and the angle with the normal
// (R.N = -I.N). I is recomputed in double from the plan's own P_c output.
TEST_P(Properties, ReflectionPreservesLengthAndAngle) {
  const Precision p = precision();
  const size_t n = 200000 / kScale;
  meshdata::Rng rng(0xacc0002);
  std::vector<Vertex> v(n);
  for (Vertex& x : v) {
    x.position = randomUnit(rng) * randomLength(rng, -3.0f, 3.0f);
    x.normal = randomUnit(rng);
  }
  const meshdata::MeshData mesh = meshOf(v);
  SceneDesc scene;
  scene.normalize = true;
  scene.texgen = TexGen::kReflection;
  scene.viewer = Viewer::kLocal;
  scene.texcoord_count = 3;
  scene.outputs = kOutputPosition | kOutputNormal | kOutputTexcoord;
  scene.precision = p;
  GuardedOutputs out;
  ASSERT_TRUE(runPlan(scene, FrameConstants{}, mesh, isa(), &out));
  // R = I - 2 (N.I) N with both I and N carrying the normalization error (see
  // reflectionLengthBound).
  const double bound = reflectionLengthBound(p);
  double worst_length = 0.0, worst_angle = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec3 r(glm::vec3(out.texcoordAt(i)));
    const glm::dvec3 nrm(out.normalAt(i));
    const glm::dvec3 eye_ray = glm::normalize(glm::dvec3(out.positionAt(i)));
    worst_length = std::max(worst_length, std::fabs(glm::length(r) - 1.0));
    worst_angle = std::max(worst_angle, std::fabs(glm::dot(r, nrm) + glm::dot(eye_ray, nrm)));
  }
  EXPECT_LE(worst_length, bound);
  EXPECT_LE(worst_angle, bound);
  reportCount("reflection keeps length and angle", n, isa(), p);
}

// Rigid bones (rotation + translation) keep unit normals unit without any normalization: one
// influence, weight 1, so the only error is the float matrix product.
TEST_P(Properties, RigidBonesKeepUnitNormalsUnit) {
  const Precision p = precision();
  const size_t n = 200000 / kScale;
  constexpr uint32_t kBones = 32;
  meshdata::Rng rng(0xacc0003);
  std::vector<glm::mat4> bones;
  for (uint32_t b = 0; b < kBones; ++b) {
    const glm::quat q = glm::normalize(glm::quat(rng.uniform(-1, 1), rng.uniform(-1, 1),
                                                 rng.uniform(-1, 1), rng.uniform(-1, 1) + 2.0f));
    bones.push_back(glm::translate(glm::mat4(1.0f), randomUnit(rng) * 3.0f) * glm::mat4_cast(q));
  }
  std::vector<Vertex> v(n);
  for (Vertex& x : v) {
    x.position = randomUnit(rng);
    x.normal = randomUnit(rng);
    x.bones[0] = static_cast<uint16_t>(rng.below(kBones));
  }
  const meshdata::MeshData mesh = meshOf(v, 1, bones);
  SceneDesc scene;
  scene.influences = 1;
  scene.bone_count = kBones;
  scene.normalize = false;
  scene.outputs = kOutputNormal;
  scene.precision = p;
  FrameConstants frame;
  frame.bones = mesh.palette.data();
  frame.bone_count = kBones;
  frame.view = glm::rotate(glm::mat4(1.0f), 0.3f, glm::vec3(0, 1, 0));
  GuardedOutputs out;
  ASSERT_TRUE(runPlan(scene, frame, mesh, isa(), &out));
  double worst = 0.0;
  for (size_t i = 0; i < n; ++i)
    worst = std::max(worst, std::fabs(glm::length(glm::dvec3(out.normalAt(i))) - 1.0));
  // The input is unit to within 2^-24 per component, the float rotation to 2^-24 per entry,
  // and three products and sums round: under 8 ulps of 1.
  EXPECT_LE(worst, 8.0 * 0x1p-24);
  reportCount("rigid bones keep normals unit", n, isa(), p);
}

// As the eye recedes, the local viewer's reflection tends to the orthogonal one: the eye ray
// differs from f by at most |(x, y)| / d radians, so R turns by at most twice that.
TEST_P(Properties, OrthogonalReflectionIsTheDistantLocalOne) {
  const Precision p = precision();
  const size_t n = 50000 / kScale;
  meshdata::Rng rng(0xacc0004);
  std::vector<Vertex> v(n);
  for (Vertex& x : v) {
    x.position = glm::vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    x.normal = randomUnit(rng);
    if (x.normal.z > 0.0f) x.normal.z = -x.normal.z;  // facing the camera (left-handed)
  }
  const meshdata::MeshData mesh = meshOf(v);
  SceneDesc scene;
  scene.normalize = true;
  scene.texgen = TexGen::kReflection;
  scene.texcoord_count = 3;
  scene.outputs = kOutputTexcoord;
  scene.precision = p;
  SceneDesc ortho = scene;
  ortho.viewer = Viewer::kOrthogonal;
  GuardedOutputs far_ortho;
  ASSERT_TRUE(runPlan(ortho, FrameConstants{}, mesh, isa(), &far_ortho));
  double previous = INFINITY;
  for (const float distance : {1e1f, 1e3f, 1e5f}) {
    FrameConstants frame;
    frame.world = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, distance));
    GuardedOutputs local;
    ASSERT_TRUE(runPlan(scene, frame, mesh, isa(), &local));
    double worst = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec3 a(glm::vec3(local.texcoordAt(i))), b(glm::vec3(far_ortho.texcoordAt(i)));
      worst = std::max(worst, angleBetween(a, b));
    }
    // |(x, y)| <= sqrt(2) and the eye distance is at least distance - 1.
    const double bound =
        2.0 * std::sqrt(2.0) / (distance - 1.0) + 2.0 * reflectionDirectionBound(p);
    EXPECT_LE(worst, bound) << "eye at distance " << distance;
    EXPECT_LT(worst, previous) << "the difference must shrink as the eye recedes";
    previous = worst;
  }
  reportCount("orthogonal = receding local reflection", 3 * n, isa(), p);
}

VERTEXPIPE_INSTANTIATE_ISA_PRECISION(Properties);

// ---------------------------------------------------------------------------------------------
// Deterministic mode: bit-identical outputs on every ISA, on millions of random vertices,
// extremes included. NaN payloads are compared as "both NaN": the contract fixes values, and
// the IEEE standard leaves payloads to the hardware.

bool sameBits(float a, float b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  return std::memcmp(&a, &b, sizeof a) == 0;
}

struct Mismatch {
  size_t vertex = SIZE_MAX;
  float got = 0.0f, expected = 0.0f;
  const char* stream = "";
};

Mismatch firstMismatch(const GuardedOutputs& a, const GuardedOutputs& b) {
  auto scan = [&](const std::vector<float>* x, const std::vector<float>* y, int n, const char* name,
                  Mismatch* m) {
    for (int c = 0; c < n; ++c)
      for (size_t i = 0; i < a.count && i < x[c].size(); ++i)
        if (!sameBits(x[c][i], y[c][i]) && i < m->vertex) *m = {i, x[c][i], y[c][i], name};
  };
  Mismatch m;
  scan(a.position, b.position, 3, "position", &m);
  scan(a.clip, b.clip, 4, "clip", &m);
  scan(a.normal, b.normal, 3, "normal", &m);
  scan(a.texcoord, b.texcoord, 4, "texcoord", &m);
  return m;
}

// The benchmark's skinned mesh with every 61st vertex made extreme.
meshdata::Workload deterministicWorkload(size_t vertices) {
  meshdata::Workload w = meshdata::skinnedScene(vertices, 64, 4, 0xde7e);
  const float scales[] = {0.0f, 1e-30f, 1e-20f, 1e20f, 1e30f, 1e-39f};
  size_t k = 0;
  for (size_t i = 0; i < vertices; i += 61, ++k)
    for (int c = 0; c < 3; ++c) w.mesh.normal[c][i] *= scales[k % std::size(scales)];
  for (size_t i = 30; i < vertices; i += 61) w.mesh.weight[0][i] += 0.3f;  // sums of 1.3
  w.scene.precision = Precision::kDeterministic;
  w.scene.outputs = kOutputPosition | kOutputClip | kOutputNormal | kOutputTexcoord;
  return w;
}

TEST(Deterministic, BitIdenticalAcrossIsas) {
  // Two texgens of a million vertices each: two million vertices per ISA.
  const size_t n = 1000000 / kScale;
  meshdata::Workload w = deterministicWorkload(n);
  const TexGen texgens[] = {TexGen::kSphereMap, TexGen::kReflection};
  size_t compared = 0;
  for (const TexGen texgen : texgens) {
    SceneDesc scene = w.scene;
    scene.texgen = texgen;
    scene.texcoord_count = texgen == TexGen::kSphereMap ? 2 : 4;
    scene.projected = texgen == TexGen::kReflection;
    scene.divide_per_vertex = scene.projected;
    GuardedOutputs scalar;
    ASSERT_TRUE(runPlan(scene, w.frame(), w.mesh, Isa::kScalar, &scalar));
    for (const Isa isa : {Isa::kSse41, Isa::kAvx2, Isa::kAvx512}) {
      if (!isaSupported(isa)) {
        std::fprintf(stderr, "SKIPPED %s: not supported by this CPU (or not built)\n",
                     isaName(isa));
        continue;
      }
      GuardedOutputs out;
      ASSERT_TRUE(runPlan(scene, w.frame(), w.mesh, isa, &out));
      const Mismatch m = firstMismatch(out, scalar);
      EXPECT_EQ(m.vertex, SIZE_MAX) << isaName(isa) << " differs from scalar at vertex " << m.vertex
                                    << " (" << m.stream << "): " << m.got << " vs " << m.expected;
      compared += n;
    }
  }
  std::printf("[ property ] deterministic bit-identical: %zu vertices compared with scalar\n",
              compared);
}

}  // namespace
}  // namespace vertexpipe::accuracy_test
