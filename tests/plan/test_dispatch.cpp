// SPDX-License-Identifier: MIT
// ISA selection (options, VERTEXPIPE_ISA, unsupported ISAs), names, describe(), and the promise
// that every scene create() accepts has a kernel on every ISA this machine runs.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <set>
#include <string>

#include "plan_test_util.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

constexpr Isa kAllIsas[] = {Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512};

// Sets VERTEXPIPE_ISA for one scope and restores the caller's value (a test leg may set it).
class ScopedIsaEnv {
 public:
  explicit ScopedIsaEnv(const char* value) {
    if (const char* old = std::getenv("VERTEXPIPE_ISA")) saved_ = old;
    if (value == nullptr) {
      unsetenv("VERTEXPIPE_ISA");
    } else {
      setenv("VERTEXPIPE_ISA", value, 1);
    }
  }
  ~ScopedIsaEnv() {
    if (saved_) {
      setenv("VERTEXPIPE_ISA", saved_->c_str(), 1);
    } else {
      unsetenv("VERTEXPIPE_ISA");
    }
  }
  ScopedIsaEnv(const ScopedIsaEnv&) = delete;
  ScopedIsaEnv& operator=(const ScopedIsaEnv&) = delete;

 private:
  std::optional<std::string> saved_;
};

TEST(Names, IsaRoundTrip) {
  for (Isa isa : kAllIsas) {
    Isa parsed = Isa::kAuto;
    ASSERT_TRUE(parseIsa(isaName(isa), &parsed)) << isaName(isa);
    EXPECT_EQ(parsed, isa);
  }
  Isa parsed = Isa::kScalar;
  EXPECT_TRUE(parseIsa("sse41", &parsed));
  EXPECT_EQ(parsed, Isa::kSse41);
  EXPECT_TRUE(parseIsa("AVX2", &parsed));
  EXPECT_EQ(parsed, Isa::kAvx2);
  EXPECT_TRUE(parseIsa("auto", &parsed));
  EXPECT_EQ(parsed, Isa::kAuto);
  for (const char* bad : {"", "avx", "avx5120", "sse4", "scalar "}) {
    parsed = Isa::kAvx2;
    EXPECT_FALSE(parseIsa(bad, &parsed)) << bad;
    EXPECT_EQ(parsed, Isa::kAvx2) << "a failed parse must not write";
  }
  EXPECT_FALSE(parseIsa(nullptr, &parsed));
}

TEST(Names, PrecisionRoundTrip) {
  for (Precision p :
       {Precision::kFast, Precision::kRefined, Precision::kExact, Precision::kDeterministic}) {
    Precision parsed = Precision::kFast;
    ASSERT_TRUE(parsePrecision(precisionName(p), &parsed)) << precisionName(p);
    EXPECT_EQ(parsed, p);
  }
  Precision parsed = Precision::kExact;
  EXPECT_TRUE(parsePrecision("Refined", &parsed));
  EXPECT_EQ(parsed, Precision::kRefined);
  EXPECT_FALSE(parsePrecision("exac", &parsed));
  EXPECT_FALSE(parsePrecision("exactly", &parsed));
  EXPECT_FALSE(parsePrecision(nullptr, &parsed));
}

TEST(Names, ErrorCodesAreDistinct) {
  std::set<std::string> seen;
  for (int c = 0; c <= static_cast<int>(ErrorCode::kInvalidStride); ++c) {
    const std::string name = errorCodeName(static_cast<ErrorCode>(c));
    EXPECT_NE(name, "unknown");
    EXPECT_TRUE(seen.insert(name).second) << name;
  }
  EXPECT_STREQ(errorCodeName(ErrorCode::kOk), "ok");
}

TEST(Dispatch, BestIsaIsSupported) {
  EXPECT_TRUE(isaSupported(Isa::kScalar));
  EXPECT_TRUE(isaSupported(bestIsa()));
  EXPECT_NE(bestIsa(), Isa::kAuto);
  // Nothing better than the best is supported.
  for (Isa isa : kAllIsas) {
    if (static_cast<int>(isa) > static_cast<int>(bestIsa())) {
      EXPECT_FALSE(isaSupported(isa));
    }
  }
  std::printf("vertexpipe: best ISA here: %s\n", isaName(bestIsa()));
}

class ForcedIsa : public ::testing::TestWithParam<Isa> {};

TEST_P(ForcedIsa, PlanRunsTheForcedIsaOrRefusesIt) {
  const Isa isa = GetParam();
  PlanOptions options;
  options.isa = isa;
  Plan plan;
  const Status s = Plan::create(plantest::fullScene(), options, &plan);
  if (!isaSupported(isa)) {
    EXPECT_EQ(s.code, ErrorCode::kIsaUnavailable);
    EXPECT_STREQ(s.field, "options.isa");
    EXPECT_FALSE(plan.valid());
    GTEST_SKIP() << "SKIPPED " << isaName(isa)
                 << " (not built or not supported by this CPU): " << s.message;
  }
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(plan.isa(), isa);
  EXPECT_EQ(std::string(plan.describe()).rfind(std::string(isaName(isa)) + " ", 0), 0u)
      << plan.describe();
  // The environment does not override an explicit choice.
  ScopedIsaEnv env("scalar");
  Plan again;
  ASSERT_TRUE(Plan::create(plantest::fullScene(), options, &again));
  EXPECT_EQ(again.isa(), isa);
}

// The environment is an opt-in for harnesses: a program that does not opt in keeps its choice.
PlanOptions honouringEnvironment() {
  PlanOptions options;
  options.honour_environment = true;
  return options;
}

TEST_P(ForcedIsa, ThroughTheEnvironment) {
  const Isa isa = GetParam();
  ScopedIsaEnv env(isaName(isa));
  Plan plan;
  const Status s = Plan::create(plantest::fullScene(), honouringEnvironment(), &plan);
  if (!isaSupported(isa)) {
    EXPECT_EQ(s.code, ErrorCode::kIsaUnavailable);
    EXPECT_STREQ(s.field, "VERTEXPIPE_ISA");
    GTEST_SKIP() << "SKIPPED " << isaName(isa) << " (not built or not supported by this CPU)";
  }
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(plan.isa(), isa);
  // By default (honour_environment = false) kAuto picks the best ISA whatever the variable says.
  ASSERT_TRUE(Plan::create(plantest::fullScene(), PlanOptions{}, &plan));
  EXPECT_EQ(plan.isa(), bestIsa());
}

INSTANTIATE_TEST_SUITE_P(AllIsas, ForcedIsa, ::testing::ValuesIn(kAllIsas),
                         [](const ::testing::TestParamInfo<Isa>& param_info) {
                           std::string n = isaName(param_info.param);
                           return n == "sse4.1" ? std::string("sse41") : n;
                         });

TEST(Dispatch, EnvironmentValues) {
  {
    ScopedIsaEnv env("avx9000");
    Plan plan;
    const Status s = Plan::create(SceneDesc{}, honouringEnvironment(), &plan);
    EXPECT_EQ(s.code, ErrorCode::kIsaUnavailable);
    EXPECT_STREQ(s.field, "VERTEXPIPE_ISA");
    EXPECT_FALSE(plan.valid());
  }
  {
    ScopedIsaEnv env("");  // set but empty: as if unset
    Plan plan;
    ASSERT_TRUE(Plan::create(SceneDesc{}, honouringEnvironment(), &plan));
    EXPECT_EQ(plan.isa(), bestIsa());
  }
  {
    ScopedIsaEnv env("auto");
    Plan plan;
    ASSERT_TRUE(Plan::create(SceneDesc{}, honouringEnvironment(), &plan));
    EXPECT_EQ(plan.isa(), bestIsa());
  }
  {
    ScopedIsaEnv env(nullptr);
    Plan plan;
    ASSERT_TRUE(Plan::create(SceneDesc{}, honouringEnvironment(), &plan));
    EXPECT_EQ(plan.isa(), bestIsa());
  }
}

// Every scene the validator accepts must find a kernel on every ISA here: a missing table
// entry would otherwise surface only in the field. Enumerates the fields that select kernels.
TEST(Dispatch, EveryValidSceneHasAKernel) {
  int plans = 0;
  for (Isa isa : kAllIsas) {
    if (!isaSupported(isa)) {
      std::printf("SKIPPED %s (not built or not supported by this CPU)\n", isaName(isa));
      continue;
    }
    PlanOptions options;
    options.isa = isa;
    for (uint32_t k = 0; k <= 4; ++k) {
      for (int texgen = 0; texgen <= static_cast<int>(TexGen::kSphereMap); ++texgen) {
        for (int viewer = 0; viewer < 2; ++viewer) {
          for (uint32_t outs = 1; outs < 16; ++outs) {
            for (int normalize = 0; normalize < 2; ++normalize) {
              for (int p = 0; p < 4; ++p) {
                SceneDesc s;
                s.influences = k;
                s.bone_count = k > 0 ? 4 : 0;
                s.texgen = static_cast<TexGen>(texgen);
                s.viewer = static_cast<Viewer>(viewer);
                s.outputs = outs;
                s.normalize = normalize != 0;
                s.precision = static_cast<Precision>(p);
                const bool texcoord_out = (outs & kOutputTexcoord) != 0;
                if (texcoord_out != (s.texgen != TexGen::kNone)) continue;
                Plan plan;
                const Status st = Plan::create(s, options, &plan);
                ASSERT_TRUE(st.ok()) << isaName(isa) << " k=" << k << " texgen=" << texgen
                                     << " outputs=" << outs << " p=" << p << ": " << st.message;
                ++plans;
              }
            }
          }
        }
      }
    }
  }
  std::printf("vertexpipe: %d plans created\n", plans);
  EXPECT_GT(plans, 0);
}

std::string describe(const SceneDesc& scene) {
  PlanOptions options;
  options.isa = Isa::kScalar;
  Plan plan;
  const Status s = Plan::create(scene, options, &plan);
  EXPECT_TRUE(s.ok()) << s.message;
  return plan.describe();
}

TEST(Describe, FullPipeline) {
  SceneDesc s = plantest::fullScene();
  s.texgen = TexGen::kSphereMap;
  EXPECT_EQ(describe(s),
            "scalar refined: skin4(u8,explicit,64 bones) normal(inverse-transpose)+normalize "
            "texgen(reflect,local,left)+sphere-map texmatrix(2) out:position,texcoord");
}

TEST(Describe, NoSkinningNoReflection) {
  SceneDesc s;
  s.texgen = TexGen::kCameraSpaceNormal;
  s.normalize = false;
  s.outputs = kOutputClip | kOutputTexcoord;
  s.precision = Precision::kExact;
  const std::string d = describe(s);
  EXPECT_EQ(d,
            "scalar exact: no-skin(world) normal(inverse-transpose) texgen(camera-normal) "
            "texmatrix(2) clip out:clip,texcoord");
  EXPECT_EQ(d.find("reflect"), std::string::npos);
  EXPECT_EQ(d.find("skin4"), std::string::npos);
}

TEST(Describe, PrecisionWithoutARootRunsAsExact) {
  SceneDesc s;  // positions only: nothing to normalize, no square root anywhere
  s.precision = Precision::kFast;
  EXPECT_EQ(describe(s),
            "scalar exact (fast requested; no stage needs a root): no-skin(world) no-normal "
            "no-texgen out:position");
  s.precision = Precision::kDeterministic;  // deterministic keeps its own (no-FMA) kernel
  EXPECT_EQ(describe(s), "scalar deterministic: no-skin(world) no-normal no-texgen out:position");
}

TEST(Describe, StageDetails) {
  SceneDesc s;
  s.influences = 3;
  s.index_type = IndexType::kU16;
  s.weight_mode = WeightMode::kImplicitLast;
  s.bone_count = 1000;
  s.normal_matrix = NormalMatrixMode::kBoneMatrix;
  s.texgen = TexGen::kReflection;
  s.viewer = Viewer::kOrthogonal;
  s.handedness = Handedness::kRight;
  s.texcoord_count = 3;
  s.projected = true;
  s.divide_per_vertex = true;
  s.outputs = kOutputPosition | kOutputNormal | kOutputTexcoord;
  s.precision = Precision::kDeterministic;
  EXPECT_EQ(describe(s),
            "scalar deterministic: skin3(u16,implicit-last,1000 bones) normal(bone-matrix)"
            "+normalize texgen(reflect,orthogonal,right) texmatrix(3,projected,divide-per-vertex) "
            "out:position,normal,texcoord");
}

TEST(Describe, EmptyBeforeCreate) {
  Plan plan;
  EXPECT_STREQ(plan.describe(), "");
  EXPECT_FALSE(plan.valid());
  EXPECT_EQ(plan.isa(), Isa::kAuto);
  EXPECT_EQ(plan.scene().influences, 0u);
}

}  // namespace
}  // namespace vertexpipe
