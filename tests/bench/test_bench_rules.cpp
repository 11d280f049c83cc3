// SPDX-License-Identifier: MIT
// vertexpipe-bench's rules, checked without timing: the float baselines are judged by float
// round-off on the mesh at hand (where the skinning blend nearly cancels, plain float loses more
// digits than the kernels' 1e-5 allows, and large meshes have such vertices), failures are named
// for what failed, the thread table does not repeat the synthetic mesh, both stream placements
// run alike, ratios come from rounds, and the engine section's cases agree with the packed
// streams on tiny meshes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <glm/ext/matrix_transform.hpp>

#include "aligned.h"
#include "cases.h"
#include "engine.h"
#include "meshdata.h"
#include "roofline.h"
#include "rounds.h"
#include "sections.h"
#include "vertexpipe/reference.h"
#include "workload.h"

namespace vertexpipe::bench {
namespace {

// Two bones 179.9 degrees apart about z, every normal in the xy plane, weights 1/2 each: the
// blended normal is about 1e-3 of its two terms, so float keeps about three digits fewer of it.
meshdata::Workload cancellingWorkload(size_t n) {
  meshdata::Workload w = meshdata::skinnedScene(n, 2, 2);
  meshdata::MeshData& m = w.mesh;
  m.palette = {glm::mat4(1.0f),
               glm::rotate(glm::mat4(1.0f), glm::radians(179.9f), glm::vec3(0, 0, 1))};
  for (size_t v = 0; v < n; ++v) {
    const float a = 0.37f * static_cast<float>(v);
    m.normal[0][v] = std::cos(a);
    m.normal[1][v] = std::sin(a);
    m.normal[2][v] = 0.0f;
    m.index_u8[0][v] = 0;
    m.index_u8[1][v] = 1;
    m.index_u16[0][v] = 0;
    m.index_u16[1][v] = 1;
    m.weight[0][v] = 0.5f;
    m.weight[1][v] = 0.5f;
  }
  // The stage-cost row that failed: orthogonal reflection, R out.
  w.scene.viewer = Viewer::kOrthogonal;
  w.scene.texcoord_count = 3;
  return w;
}

// The float reference's outputs for `scene` on `mesh`.
reference::OutputBuffers<float> floatReference(BenchMesh& mesh, const SceneDesc& scene) {
  reference::OutputBuffers<float> out;
  out.allocate(scene, mesh.vertexCount());
  const reference::Frame<float> f =
      reference::prepareFrame<float>(scene, mesh.frame(scene, glm::mat4(1.0f)));
  reference::run<float>(scene, f, mesh.streams(scene), 0, mesh.vertexCount(), out.arrays());
  return out;
}

TEST(BaselineTolerance, GrowsWithTheBlendConditionUpToTheCeiling) {
  const Tolerance exact = kernelTolerance(Precision::kExact);
  const Tolerance well = baselineTolerance({1.0, 1.0});
  EXPECT_EQ(well.position_rel, exact.position_rel);
  EXPECT_EQ(well.angle, exact.angle);
  const Tolerance ill = baselineTolerance({1.0, 400.0});
  EXPECT_EQ(ill.position_rel, exact.position_rel);  // positions do not read the normal
  EXPECT_DOUBLE_EQ(ill.angle, kRoundoffUnits * 0x1p-24 * 400.0);
  EXPECT_DOUBLE_EQ(ill.uv, ill.angle);
  EXPECT_EQ(baselineTolerance({1.0, 1e12}).angle, kBaselineCeiling);
}

TEST(BaselineTolerance, FloatReferenceOnACancellingBlendPasses) {
  BenchMesh mesh(cancellingWorkload(2000));
  const SceneDesc scene = mesh.workload().scene;
  const BlendCondition condition = mesh.blendCondition(scene);
  EXPECT_GT(condition.normal, 500.0);
  EXPECT_LT(condition.position, 10.0);

  reference::OutputBuffers<float> got = floatReference(mesh, scene);
  const reference::OutputBuffers<double>& ref = mesh.referenceOutputs(scene, glm::mat4(1.0f));
  const size_t n = mesh.vertexCount();
  const OutputStreams out = meshdata::outputStreamsOf(got);
  // The kernels' exact-mode limit is beyond what float round-off allows here ...
  const Accuracy as_kernel = checkAccuracy(scene, kernelTolerance(Precision::kExact), out, ref, n);
  EXPECT_FALSE(as_kernel.passed);
  // ... and the baseline rule accepts the same outputs,
  const Tolerance tol = baselineTolerance(condition);
  const Accuracy as_baseline = checkAccuracy(scene, tol, out, ref, n);
  EXPECT_TRUE(as_baseline.passed) << as_baseline.failure;
  // but not a reflection off by a real error.
  got.texcoord[0][777] += 0.01f;
  const Accuracy broken = checkAccuracy(scene, tol, meshdata::outputStreamsOf(got), ref, n);
  EXPECT_FALSE(broken.passed);
  EXPECT_NE(broken.failure.find("reflection angle"), std::string::npos) << broken.failure;
}

TEST(BaselineTolerance, SyntheticMeshConditionIsModest) {
  // The benchmark's own workload at a small size: the rule stays near the kernels' limit.
  BenchMesh mesh(meshdata::skinnedScene(5000));
  const BlendCondition c = mesh.blendCondition(mesh.workload().scene);
  EXPECT_GE(c.normal, 1.0);
  EXPECT_LT(c.position, 2.0);
  EXPECT_LE(baselineTolerance(c).position_rel, 1e-5);
}

CaseResult result(Kernel kernel, const std::string& section, const std::string& label, bool ran,
                  bool passed) {
  CaseResult r;
  r.spec.kernel = kernel;
  r.spec.section = section;
  r.spec.label = label;
  r.workload = "skinned synthetic";
  r.vertices = 4'000'000;
  r.isa = kernel == Kernel::kPlan ? "avx2" : kernelName(kernel);
  r.precision = kernel == Kernel::kPlan ? "refined" : "float";
  r.ran = ran;
  r.accuracy.passed = passed;
  if (!passed) r.accuracy.failure = "reflection angle 1.8e-05 > 1e-05";
  if (!ran) r.error = "the naive loop does not cover this scene";
  return r;
}

TEST(FailureSummary, NamesWhatFailed) {
  std::vector<CaseResult> results = {
      result(Kernel::kReference, "stages", "+ orthogonal reflection (R out)", true, false),
      result(Kernel::kPlan, "stages", "+ orthogonal reflection (R out)", true, true),
      result(Kernel::kNaive, "stages", "+ local reflection (R out)", false, false)};
  EXPECT_TRUE(results[0].failed());
  EXPECT_FALSE(results[1].failed());
  EXPECT_FALSE(results[2].failed());  // not applicable is not a failure
  const std::string summary = failureSummary(results);
  EXPECT_EQ(summary,
            "  float reference, stages '+ orthogonal reflection (R out)', skinned synthetic "
            "4000000 vertices: reflection angle 1.8e-05 > 1e-05\n");
  // A plan that could not be set up fails, and says so.
  CaseResult unbuilt = result(Kernel::kPlan, "main", "", false, false);
  unbuilt.error = "isa-unavailable options.isa: ISA not built into this library";
  EXPECT_TRUE(unbuilt.failed());
  EXPECT_NE(failureSummary({unbuilt}).find("plan avx2 refined, main, skinned synthetic"),
            std::string::npos);
}

TEST(Sections, ThreadTableDoesNotRepeatTheSyntheticMesh) {
  EXPECT_EQ(threadTableSizes(100'000, {1'000, 100'000}, true), (std::vector<size_t>{100'000}));
  EXPECT_EQ(threadTableSizes(100'000, {1'000, 4'000'000}, true),
            (std::vector<size_t>{100'000, 4'000'000}));
  EXPECT_EQ(threadTableSizes(100'000, {4'000'000}, false), (std::vector<size_t>{100'000}));
  EXPECT_EQ(threadTableSizes(100'000, {}, true), (std::vector<size_t>{100'000}));
}

TEST(Sections, SweepSizesKeepTheirOrderWithoutRepeats) {
  EXPECT_EQ(sweepSizes({5000, 100, 5000}, 0, 0, false), (std::vector<size_t>{5000, 100}));
  const std::vector<size_t> chosen = sweepSizes({}, 1u << 20, 32u << 20, true);
  EXPECT_EQ(chosen, (std::vector<size_t>{8192, 262144, 2097152, 10'000'000}));
}

// Both placements give the plan the same data: byte-identical outputs. Only the page offsets
// of the streams differ.
TEST(CaseStreams, PlacementsHoldTheSameStreams) {
  BenchMesh mesh(meshdata::skinnedScene(3000));
  SceneDesc scene = mesh.workload().scene;
  scene.outputs |= kOutputNormal | kOutputClip;
  CaseStreams staggered, separate;
  ASSERT_EQ(staggered.create(mesh, scene, Placement::kStaggered), "");
  ASSERT_EQ(separate.create(mesh, scene, Placement::kSeparate), "");
  // 3 positions, 3 normals, 4 indices, 4 weights; 3 + 4 + 3 + 2 outputs.
  EXPECT_EQ(staggered.distinctPageOffsets(), 26u);
  EXPECT_EQ(separate.distinctPageOffsets(), 1u);

  PlanOptions options;
  options.isa = Isa::kScalar;
  options.honour_environment = false;
  Plan plan;
  ASSERT_TRUE(Plan::create(scene, options, &plan));
  ASSERT_TRUE(plan.setFrame(mesh.frame(scene, mesh.workload().texture)));
  const size_t n = mesh.vertexCount();
  ASSERT_TRUE(plan.run(staggered.in(), staggered.out(), n));
  ASSERT_TRUE(plan.run(separate.in(), separate.out(), n));
  EXPECT_EQ(checksum(staggered.out(), n), checksum(separate.out(), n));
  EXPECT_EQ(0, std::memcmp(staggered.in().weight[3].data, mesh.streams(scene).weight[3].data,
                           n * sizeof(float)));
}

// A ratio is the median of per-round ratios: one slow round (another job on the machine) moves
// it less than it moves the ratio of medians.
TEST(Rounds, RatioIsTheMedianOfPerRoundRatios) {
  Timed fast, slow;
  fast.seconds = {1.0, 1.0, 4.0, 1.0, 1.0};
  slow.seconds = {2.0, 2.0, 2.0, 3.0, 2.0};
  const RatioStats r = roundRatio(fast, slow);
  EXPECT_DOUBLE_EQ(r.median, 2.0);
  EXPECT_DOUBLE_EQ(r.q1, 2.0);
  EXPECT_DOUBLE_EQ(r.q3, 2.0);
  EXPECT_DOUBLE_EQ(quantile({4.0, 1.0, 3.0, 2.0}, 0.5), 2.5);
  EXPECT_TRUE(std::isnan(roundRatio(fast, Timed{}).median));
}

// The engine section on tiny meshes, on every ISA this CPU runs: the interleaved runs (in, out
// or both), the write-once runs and both splits of the poses give the packed streams' output
// bit for bit, the
// packed streams pass the double reference, and the write-once binding takes the whole-line
// path (its case fails otherwise). The timing is a few rounds of nothing much.
TEST(EngineSection, EveryCaseMatchesThePackedStreams) {
  Context context;  // steady_clock, an unknown L3: nothing is measured here
  context.pin = false;
  EngineOptions options;
  options.sizes = {1024, 1037};  // whole lane groups, then a tail and a last partial line
  options.budget = 1e-4;
  for (Isa isa : {Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512}) {
    if (!isaSupported(isa)) continue;
    options.isa = isa;
    const std::vector<CaseResult> results = runEngineSection(context, options);
    // Per size: five layouts, then two pose splits.
    constexpr size_t kPerSize = 5 + 2;
    ASSERT_EQ(results.size(), 2 * kPerSize) << isaName(isa);
    for (const CaseResult& r : results)
      EXPECT_TRUE(r.passed()) << describeCase(r) << ": " << (r.ran ? r.accuracy.failure : r.error);
    for (size_t size = 0; size < 2; ++size) {
      const CaseResult* r = &results[kPerSize * size];
      // The same values in every layout: the checksum reads strided streams element by element.
      for (size_t layout = 1; layout < 5; ++layout)
        EXPECT_EQ(r[0].checksum, r[layout].checksum) << isaName(isa) << " layout " << layout;
      EXPECT_EQ(r[5].checksum, r[6].checksum) << isaName(isa);
      EXPECT_EQ(r[6].spec.threads, 2u);
    }
  }
}

// The peer benchmark's traffic pass reads every input it is given up to the last whole step of
// two registers of vertices and nothing after it, and writes every output there and nowhere
// else: one 1.0f planted in an input is returned (or-ed with zeros) exactly when it lies in a
// step, and the outputs' sentinels stay past the last step.
TEST(TrafficPass, ReadsAndWritesEachStreamUpToTheLastStep) {
  constexpr size_t kVertices = 1000;  // a tail for every ISA: 1000 % 32 = 8
  constexpr float kSentinel = -7.0f;
  for (Isa isa : {Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512}) {
    const TrafficFn traffic = trafficFor(isa);
    if (traffic == nullptr) continue;
    const size_t lanes = isa == Isa::kAvx512  ? 16
                         : isa == Isa::kAvx2  ? 8
                         : isa == Isa::kSse41 ? 4
                                              : 1;
    const size_t step = 2 * lanes;  // floats a register, two registers a step
    const size_t covered = kVertices - kVertices % step;
    AlignedVector<float> a(kVertices + 64), b(kVertices + 64), out0(kVertices + 64),
        out1(kVertices + 64);
    AlignedVector<uint16_t> index(kVertices + 64);
    const void* in[] = {a.data(), index.data(), b.data()};
    const int in_bytes[] = {4, 2, 4};
    float* out[] = {out0.data(), out1.data()};
    for (size_t planted : {size_t{0}, covered / 2, covered - 1, covered, kVertices - 1}) {
      std::fill(a.begin(), a.end(), 0.0f);
      std::fill(b.begin(), b.end(), 0.0f);
      std::fill(out0.begin(), out0.end(), kSentinel);
      std::fill(out1.begin(), out1.end(), kSentinel);
      b[planted] = 1.0f;
      const float read = traffic(in, in_bytes, 3, out, 2, kVertices);
      EXPECT_EQ(read, planted < covered ? 1.0f : 0.0f) << isaName(isa) << " at " << planted;
      for (size_t v = 0; v < kVertices + 64; ++v) {
        ASSERT_EQ(out0[v] != kSentinel, v < covered) << isaName(isa) << " vertex " << v;
        ASSERT_EQ(out1[v] != kSentinel, v < covered) << isaName(isa) << " vertex " << v;
      }
    }
  }
}

}  // namespace
}  // namespace vertexpipe::bench
