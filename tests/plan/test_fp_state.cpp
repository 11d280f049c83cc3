// SPDX-License-Identifier: MIT
// run() sets the floating-point state each precision mode documents (FTZ/DAZ on for fast and
// refined, off for exact and deterministic; round to nearest) and restores the caller's MXCSR
// exactly, whatever the caller had set.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "plan_test_util.h"
#include "vertexpipe/vertexpipe.h"

#if defined(__SSE__) || defined(_M_X64)
#include <xmmintrin.h>

namespace vertexpipe {
namespace {

constexpr unsigned kDefaultCsr = 0x1F80;  // exceptions masked, round to nearest
constexpr unsigned kFtzDaz = 0x8040;
constexpr unsigned kRoundTowardZero = 0x6000;
constexpr unsigned kRoundDown = 0x2000;

constexpr Precision kPrecisions[] = {Precision::kFast, Precision::kRefined, Precision::kExact,
                                     Precision::kDeterministic};

bool flushes(Precision p) { return p == Precision::kFast || p == Precision::kRefined; }

// Runs `plan` under the caller state `csr` and returns the state seen right after run().
unsigned runUnder(unsigned csr, const Plan& plan, const Binding& binding, Status* status) {
  const unsigned own = _mm_getcsr();
  _mm_setcsr(csr);
  *status = plan.run(binding, 0, binding.vertex_count);
  const unsigned after = _mm_getcsr();
  _mm_setcsr(own);
  return after;
}

TEST(FpState, CallerMxcsrRestoredForEveryPrecision) {
  const std::vector<glm::mat4> bones = plantest::makeBones(64);
  for (Precision p : kPrecisions) {
    SceneDesc scene = plantest::fullScene();
    scene.texgen = TexGen::kSphereMap;
    scene.precision = p;
    Plan plan;
    ASSERT_TRUE(Plan::create(scene, {}, &plan));
    ASSERT_TRUE(plan.setFrame(plantest::makeFrame(scene, bones)));
    plantest::MeshBuffers mesh(scene, 77);
    Binding binding;
    ASSERT_TRUE(plan.bind(mesh.in(), mesh.out(), mesh.n, &binding));
    std::vector<float> reference;
    for (unsigned caller : {kDefaultCsr, kDefaultCsr | kFtzDaz, kDefaultCsr | kRoundTowardZero,
                            kDefaultCsr | kFtzDaz | kRoundDown}) {
      SCOPED_TRACE(std::string(precisionName(p)) + " caller MXCSR " + std::to_string(caller));
      mesh.fillOutputs(plantest::kSentinel);
      Status s;
      EXPECT_EQ(runUnder(caller, plan, binding, &s), caller);
      ASSERT_TRUE(s.ok()) << s.message;
      // The caller's rounding mode and FTZ/DAZ do not leak into the results.
      const std::vector<float> out = mesh.outputBytes();
      if (reference.empty()) {
        reference = out;
      } else {
        EXPECT_EQ(0, std::memcmp(reference.data(), out.data(), out.size() * sizeof(float)));
      }
    }
  }
}

TEST(FpState, DenormalsFollowThePrecisionMode) {
  // A denormal input coordinate through identity matrices: DAZ reads it as 0 in fast and
  // refined; exact and deterministic keep it. The caller's state is the opposite each time.
  const float denormal = 1e-40f;
  ASSERT_GT(denormal, 0.0f);
  for (Precision p : kPrecisions) {
    SceneDesc scene;
    scene.precision = p;
    Plan plan;
    ASSERT_TRUE(Plan::create(scene, {}, &plan));
    ASSERT_TRUE(plan.setFrame(FrameConstants{}));
    plantest::MeshBuffers mesh(scene, 5);
    for (auto& c : mesh.position) std::fill(c.begin(), c.end(), denormal);
    Binding binding;
    ASSERT_TRUE(plan.bind(mesh.in(), mesh.out(), mesh.n, &binding));
    Status s;
    runUnder(flushes(p) ? kDefaultCsr : kDefaultCsr | kFtzDaz, plan, binding, &s);
    ASSERT_TRUE(s.ok());
    for (int c = 0; c < 3; ++c) {
      for (float v : mesh.out_position[c]) {
        EXPECT_EQ(v, flushes(p) ? 0.0f : denormal) << precisionName(p);
      }
    }
  }
}

}  // namespace
}  // namespace vertexpipe
#endif  // MXCSR is x86 only
