// SPDX-License-Identifier: MIT
// Shared helpers of the accuracy tests: the ISA x precision parameter space with loud skips,
// hand-built vertex sets, outputs fenced by guard values (nothing past a stream's size may be
// written), a Plan run with the ISA forced, and the per-mode error bounds docs/accuracy.md
// documents.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <glm/glm.hpp>

#include "meshdata.h"
#include "vertexpipe/reference.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::accuracy_test {

inline constexpr Isa kIsas[] = {Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512};
inline constexpr Precision kPrecisions[] = {Precision::kFast, Precision::kRefined,
                                            Precision::kExact, Precision::kDeterministic};

// The bounds of docs/accuracy.md ("Bounds each mode guarantees"), for lengths inside the mode's
// valid range. Fast: rsqrtps is specified to 1.5 * 2^-12 relative error (rsqrt14 to 2^-14),
// plus the rounding of the products. Refined: one Newton-Raphson step squares that (1.5 e^2,
// about 2e-7) plus about three roundings. Exact: a correctly rounded sqrt and divide and the
// products, a few ulps of 1.
inline double unitLengthBound(Precision p) {
  switch (p) {
    case Precision::kFast:
      return 4e-4;
    case Precision::kRefined:
      return 1e-6;
    case Precision::kExact:
    case Precision::kDeterministic:
      break;
  }
  return 4.0 * 0x1p-24;  // 2.4e-7
}
// R = I - 2 (N.I) N with both I and N normalized in the mode: N's length error e enters twice
// (N appears squared) and I's once, so |R| is off by up to about 5e and R turns by up to about
// 4e towards N. The exact modes' e is a few ulps, so their bounds stay tight.
inline double reflectionLengthBound(Precision p) { return 6.0 * unitLengthBound(p); }
inline double reflectionDirectionBound(Precision p) { return 1e-6 + 4.0 * unitLengthBound(p); }
// Normalization scales all three components by one factor, so it barely turns a vector; the
// direction error is the transform's and the rounding's, the same in every mode.
inline constexpr double kDirectionBound = 1e-6;  // radians
// Positions involve no root: every mode runs the same products (FMA allowed except in
// deterministic), a few ulps of the largest term.
inline constexpr double kPositionRelativeBound = 1e-6;

inline bool fastRange(Precision p) { return p == Precision::kFast || p == Precision::kRefined; }

// Lengths inside which fast and refined promise unitLengthBound (decision 4).
inline constexpr double kFastRangeMin = 1e-18;
inline constexpr double kFastRangeMax = 1e18;

// gtest parameter: one ISA and one precision mode. Unsupported ISAs skip loudly: the message
// goes to stderr as well, so a run that skipped AVX-512 says so even with --gtest_brief.
class IsaPrecisionTest : public ::testing::TestWithParam<std::tuple<Isa, Precision>> {
 protected:
  Isa isa() const { return std::get<0>(GetParam()); }
  Precision precision() const { return std::get<1>(GetParam()); }
  void SetUp() override {
    if (!isaSupported(isa())) {
      std::fprintf(stderr, "SKIPPED %s: not supported by this CPU (or not built)\n",
                   isaName(isa()));
      GTEST_SKIP() << "SKIPPED " << isaName(isa()) << ": not supported by this CPU";
    }
  }
};

inline std::string isaPrecisionName(
    const ::testing::TestParamInfo<std::tuple<Isa, Precision>>& info) {
  std::string name =
      std::string(isaName(std::get<0>(info.param))) + "_" + precisionName(std::get<1>(info.param));
  for (char& c : name)
    if (c == '.') c = '_';
  return name;
}

#define VERTEXPIPE_INSTANTIATE_ISA_PRECISION(suite)                                     \
  INSTANTIATE_TEST_SUITE_P(                                                             \
      AllIsas, suite,                                                                   \
      ::testing::Combine(::testing::ValuesIn(kIsas), ::testing::ValuesIn(kPrecisions)), \
      isaPrecisionName)

// Output storage in which every stream is followed by guard elements holding a sentinel; the
// stream's size excludes them, so a kernel that writes one element too many changes a guard.
struct GuardedOutputs {
  static constexpr size_t kGuards = 32;
  static constexpr float kSentinel = -12345.678f;
  std::vector<float> position[3], clip[4], normal[3], texcoord[4], tangent[4], bitangent[3];
  size_t count = 0;

  void allocate(const SceneDesc& scene, size_t n) {
    count = n;
    auto fill = [n](auto& v, int components, bool wanted) {
      for (std::vector<float>& c : v) c.clear();
      if (!wanted) return;
      for (int c = 0; c < components; ++c) v[c].assign(n + kGuards, kSentinel);
    };
    fill(position, 3, (scene.outputs & kOutputPosition) != 0);
    fill(clip, 4, (scene.outputs & kOutputClip) != 0);
    fill(normal, 3, (scene.outputs & kOutputNormal) != 0);
    fill(texcoord, static_cast<int>(scene.texcoord_count),
         (scene.outputs & kOutputTexcoord) != 0 && scene.texgen != TexGen::kNone);
    fill(tangent, 4, (scene.outputs & kOutputTangent) != 0);
    fill(bitangent, 3, (scene.outputs & kOutputBitangent) != 0);
  }

  OutputStreams streams() {
    OutputStreams out;
    auto bind = [this](std::vector<float>* v, Stream<float>* s, int components) {
      for (int c = 0; c < components; ++c)
        if (!v[c].empty()) s[c] = {v[c].data(), count};
    };
    bind(position, out.position, 3);
    bind(clip, out.clip, 4);
    bind(normal, out.normal, 3);
    bind(texcoord, out.texcoord, 4);
    bind(tangent, out.tangent, 4);
    bind(bitangent, out.bitangent, 3);
    return out;
  }

  bool guardsIntact() const {
    auto intact = [this](const std::vector<float>* v, int components) {
      for (int c = 0; c < components; ++c)
        for (size_t i = count; i < v[c].size(); ++i)
          if (std::memcmp(&v[c][i], &kSentinel, sizeof(float)) != 0) return false;
      return true;
    };
    return intact(position, 3) && intact(clip, 4) && intact(normal, 3) && intact(texcoord, 4) &&
           intact(tangent, 4) && intact(bitangent, 3);
  }

  glm::vec3 normalAt(size_t i) const { return {normal[0][i], normal[1][i], normal[2][i]}; }
  glm::vec4 tangentAt(size_t i) const {
    return {tangent[0][i], tangent[1][i], tangent[2][i], tangent[3][i]};
  }
  glm::vec3 bitangentAt(size_t i) const {
    return {bitangent[0][i], bitangent[1][i], bitangent[2][i]};
  }
  glm::vec3 positionAt(size_t i) const { return {position[0][i], position[1][i], position[2][i]}; }
  glm::vec4 texcoordAt(size_t i) const {
    glm::vec4 t(0.0f);
    for (int c = 0; c < 4; ++c)
      if (!texcoord[c].empty()) t[c] = texcoord[c][i];
    return t;
  }
};

// Creates a plan for `scene` on `isa` (the environment ignored), sets the frame and runs all
// of `mesh`. Fails the current test (and returns false) on any error status.
inline bool runPlan(const SceneDesc& scene, const FrameConstants& frame,
                    const meshdata::MeshData& mesh, Isa isa, GuardedOutputs* out) {
  PlanOptions options;
  options.isa = isa;
  options.honour_environment = false;
  Plan plan;
  Status s = Plan::create(scene, options, &plan);
  EXPECT_TRUE(s.ok()) << "create: " << s.field << ": " << s.message;
  if (!s) return false;
  s = plan.setFrame(frame);
  EXPECT_TRUE(s.ok()) << "setFrame: " << s.field << ": " << s.message;
  if (!s) return false;
  out->allocate(scene, mesh.vertexCount());
  s = plan.run(mesh.streams(scene), out->streams(), mesh.vertexCount());
  EXPECT_TRUE(s.ok()) << "run: " << s.field << ": " << s.message;
  EXPECT_TRUE(out->guardsIntact()) << "a kernel wrote past the end of an output stream";
  return s.ok();
}

// The double reference for the same inputs.
inline reference::OutputBuffers<double> runReference(const SceneDesc& scene,
                                                     const FrameConstants& frame,
                                                     const meshdata::MeshData& mesh) {
  reference::OutputBuffers<double> ref;
  ref.allocate(scene, mesh.vertexCount());
  const reference::Frame<double> prepared = reference::prepareFrame<double>(scene, frame);
  reference::run<double>(scene, prepared, mesh.streams(scene), 0, mesh.vertexCount(), ref.arrays());
  return ref;
}

// A hand-built vertex: position, normal, tangent and up to eight (bone, weight) influences.
struct Vertex {
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f, 0.0f, -1.0f};
  glm::vec4 tangent{1.0f, 0.0f, 0.0f, 1.0f};
  uint16_t bones[kMaxInfluences] = {};
  float weights[kMaxInfluences] = {1.0f};
};

inline meshdata::MeshData meshOf(const std::vector<Vertex>& vertices, uint32_t influences = 0,
                                 std::vector<glm::mat4> palette = {}) {
  meshdata::MeshData m;
  m.name = "hand-built";
  m.influences = influences;
  m.bone_count = static_cast<uint32_t>(palette.size());
  m.palette = std::move(palette);
  for (const Vertex& v : vertices) {
    for (int c = 0; c < 3; ++c) {
      m.position[c].push_back(v.position[c]);
      m.normal[c].push_back(v.normal[c]);
    }
    for (int c = 0; c < 4; ++c) m.tangent[c].push_back(v.tangent[c]);
    m.texcoord[0].push_back(0.0f);
    m.texcoord[1].push_back(0.0f);
    for (uint32_t j = 0; j < influences; ++j) {
      m.index_u16[j].push_back(v.bones[j]);
      m.index_u8[j].push_back(static_cast<uint8_t>(v.bones[j]));
      m.weight[j].push_back(v.weights[j]);
    }
  }
  return m;
}

inline bool allNan(glm::vec3 v) { return std::isnan(v.x) && std::isnan(v.y) && std::isnan(v.z); }

inline double angleBetween(glm::dvec3 a, glm::dvec3 b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

}  // namespace vertexpipe::accuracy_test
