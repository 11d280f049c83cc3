// SPDX-License-Identifier: MIT
// The morph stage on every ISA this CPU runs: dense and sparse targets, position, normal and
// tangent deltas, the renormalization, with and without skinning, in every precision mode, against
// the double reference; deterministic mode bit for bit against the scalar lane and the float
// reference; sparse and dense storage of the same target giving the same bits; zero weights
// costing nothing (their deltas are never read); ranges, strided inputs and guard pages.
#include <sys/mman.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "kernel_test_util.h"
#include "vertexpipe/reference.h"

namespace vertexpipe::kernel_test {
namespace {

// Two blocks of 512 and more, nine strided blocks of 128, and a tail on every lane width.
constexpr size_t kVertices = 1100 + 3;
constexpr uint32_t kBones = 24;
constexpr uint32_t kTargets = 6;
constexpr uint64_t kSeed = 0x6d6f727068;  // "morph"

// The delta sets the targets carry: kBoth is P and N, kAll P, N and T; kTangents T alone.
enum class Sets { kPositions, kNormals, kBoth, kTangents, kAll };

bool hasNormals(Sets s) { return s == Sets::kNormals || s == Sets::kBoth || s == Sets::kAll; }
bool hasTangents(Sets s) { return s == Sets::kTangents || s == Sets::kAll; }

struct MorphCase {
  uint32_t influences;
  MorphForm form;
  Sets sets;
  bool renormalize;
  bool normalize;  // SceneDesc::normalize and normalize_tangent (after the transform)
  Precision precision;
};

SceneDesc morphScene(const MorphCase& c) {
  SceneDesc scene;
  scene.influences = c.influences;
  scene.bone_count = c.influences > 0 ? kBones : 0;
  scene.outputs = kOutputPosition | kOutputNormal | kOutputClip;
  if (hasTangents(c.sets)) scene.outputs |= kOutputTangent | kOutputBitangent;
  scene.normalize = c.normalize;
  scene.normalize_tangent = c.normalize;
  scene.precision = c.precision;
  scene.morph.targets = kTargets;
  scene.morph.form = c.form;
  scene.morph.positions = c.sets != Sets::kNormals && c.sets != Sets::kTangents;
  scene.morph.normals = hasNormals(c.sets);
  scene.morph.tangents = hasTangents(c.sets);
  scene.morph.renormalize = c.renormalize;
  return scene;
}

std::vector<MorphCase> allCases() {
  std::vector<MorphCase> cases;
  for (uint32_t k : {0u, 4u}) {
    for (MorphForm form : {MorphForm::kDense, MorphForm::kSparse}) {
      for (Sets sets :
           {Sets::kPositions, Sets::kNormals, Sets::kBoth, Sets::kTangents, Sets::kAll}) {
        for (int renormalize = 0; renormalize < (sets == Sets::kPositions ? 1 : 2); ++renormalize) {
          for (int normalize = 0; normalize < 2; ++normalize) {
            for (Precision p : kAllPrecisions) {
              cases.push_back({k, form, sets, renormalize != 0, normalize != 0, p});
            }
          }
        }
      }
    }
  }
  return cases;
}

std::string caseName(const MorphCase& c) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "k=%u %s sets=%d renormalize=%d normalize=%d %s",
                c.influences, c.form == MorphForm::kSparse ? "sparse" : "dense",
                static_cast<int>(c.sets), c.renormalize, c.normalize, precisionName(c.precision));
  return buffer;
}

// A mesh, its morph targets and the streams and frame of one scene over them.
struct MorphSetup {
  TestMesh mesh;
  MorphData morph;
  InputStreams in;
  FrameConstants frame;

  MorphSetup(const SceneDesc& scene, size_t count, uint64_t seed)
      : mesh(makeMesh(count, kBones, false, seed)),
        morph(makeMorph(count, scene.morph.targets, scene.morph.form, seed + 1)) {
    bind(scene);
  }
  void bind(const SceneDesc& scene) {
    in = mesh.streams(scene);
    frame = mesh.frame(scene);
    morph.attach(scene, &in, &frame);
  }
};

void runMorph(const SceneDesc& scene, Isa isa, const MorphSetup& setup, Outputs* out) {
  out->allocate(scene, setup.mesh.count);
  runPlanStreams(scene, isa, setup.frame, setup.in, out->streams(), setup.mesh.count);
}

bool sameBits(const Outputs& a, const Outputs& b) {
  auto same = [](const std::vector<float>& x, const std::vector<float>& y) {
    return x.size() == y.size() &&
           (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0);
  };
  bool identical = true;
  for (int i = 0; i < 3; ++i) identical &= same(a.position[i], b.position[i]);
  for (int i = 0; i < 4; ++i) identical &= same(a.clip[i], b.clip[i]);
  for (int i = 0; i < 3; ++i) identical &= same(a.normal[i], b.normal[i]);
  for (int i = 0; i < 4; ++i) identical &= same(a.tangent[i], b.tangent[i]);
  for (int i = 0; i < 3; ++i) identical &= same(a.bitangent[i], b.bitangent[i]);
  return identical;
}

using Morph = PerIsa;

TEST_P(Morph, EveryCaseMatchesTheReference) {
  const std::vector<MorphCase> cases = allCases();
  std::printf("[ kernels ] %s: %zu morph cases of %u targets over %zu vertices\n", isaName(isa()),
              cases.size(), kTargets, kVertices);
  for (const MorphCase& c : cases) {
    const SceneDesc scene = morphScene(c);
    const MorphSetup setup(scene, kVertices, kSeed);
    Outputs out;
    runMorph(scene, isa(), setup, &out);
    if (HasFatalFailure()) return;
    const OutputTolerance tolerance = kernelTolerance(scene.precision);
    const OutputTolerance e = measureErrors(scene, setup.in, setup.frame, kVertices, out);
    const std::string what = std::string(isaName(isa())) + " " + caseName(c);
    EXPECT_LE(e.position, tolerance.position) << what;
    EXPECT_LE(e.clip, tolerance.clip) << what;
    EXPECT_LE(e.normal, tolerance.normal) << what;
    EXPECT_LE(e.tangent, tolerance.tangent) << what;
    EXPECT_LE(e.bitangent, tolerance.bitangent) << what;
  }
}

// The morph moves the outputs (so the comparison above is not blind to a skipped stage).
TEST_P(Morph, TargetsMoveTheOutputs) {
  MorphCase c{4, MorphForm::kSparse, Sets::kAll, false, false, Precision::kExact};
  for (MorphForm form : {MorphForm::kDense, MorphForm::kSparse}) {
    c.form = form;
    const SceneDesc scene = morphScene(c);
    SceneDesc plain = scene;
    plain.morph = MorphDesc{};
    const MorphSetup setup(scene, kVertices, kSeed);
    Outputs morphed, unmorphed;
    runMorph(scene, isa(), setup, &morphed);
    MorphSetup without(plain, kVertices, kSeed);
    runMorph(plain, isa(), without, &unmorphed);
    if (HasFatalFailure()) return;
    size_t moved = 0;
    for (size_t i = 0; i < kVertices; ++i) {
      moved += morphed.position[0][i] != unmorphed.position[0][i] &&
               morphed.normal[0][i] != unmorphed.normal[0][i] &&
               morphed.tangent[0][i] != unmorphed.tangent[0][i];
      // glTF morphs the tangent's xyz only: w (the sign rule on the input's w, which looks at
      // the bones and not at T) is the same with and without the morph.
      EXPECT_EQ(morphed.tangent[3][i], unmorphed.tangent[3][i]) << isaName(isa()) << " " << i;
    }
    // Dense targets move every vertex; sparse ones (a third of the vertices each, six
    // targets, four of non-zero weight) most.
    EXPECT_GT(moved, form == MorphForm::kDense ? kVertices - 1 : kVertices / 2)
        << isaName(isa()) << (form == MorphForm::kDense ? " dense" : " sparse");
  }
}

TEST_P(Morph, DeterministicIsBitIdenticalToTheScalarLaneAndTheFloatReference) {
  int compared = 0;
  for (const MorphCase& c : allCases()) {
    if (c.precision != Precision::kDeterministic) continue;
    const SceneDesc scene = morphScene(c);
    const MorphSetup setup(scene, kVertices, kSeed);
    Outputs scalar, simd;
    runMorph(scene, Isa::kScalar, setup, &scalar);
    runMorph(scene, isa(), setup, &simd);
    if (HasFatalFailure()) return;
    EXPECT_TRUE(sameBits(scalar, simd)) << isaName(isa()) << " " << caseName(c);
    ++compared;
  }
  // The morphed position alone (unskinned, identity view): the float reference's sum, in its
  // order and rounding, is the kernel's.
  SceneDesc scene;
  scene.outputs = kOutputPosition;
  scene.precision = Precision::kDeterministic;
  scene.morph.targets = kTargets;
  for (MorphForm form : {MorphForm::kDense, MorphForm::kSparse}) {
    scene.morph.form = form;
    MorphSetup setup(scene, kVertices, kSeed);
    setup.mesh.world = glm::mat4(1.0f);
    setup.mesh.view = glm::mat4(1.0f);
    setup.bind(scene);
    Outputs out;
    runMorph(scene, isa(), setup, &out);
    if (HasFatalFailure()) return;
    const reference::Frame<float> frame = reference::prepareFrame<float>(scene, setup.frame);
    size_t differing = 0;
    for (size_t v = 0; v < kVertices; ++v) {
      const reference::Vec3<float> base(setup.in.position[0][v], setup.in.position[1][v],
                                        setup.in.position[2][v]);
      const reference::Vec3<float> want = reference::morphAttribute<float>(
          scene, frame, setup.in, reference::MorphAttribute::kPosition, v, base);
      for (int c = 0; c < 3; ++c) differing += std::memcmp(&want[c], &out.position[c][v], 4) != 0;
    }
    EXPECT_EQ(differing, 0u) << isaName(isa()) << " form " << static_cast<int>(form);
  }
  std::printf("[ kernels ] %s: %d deterministic morph cases compared bit for bit with scalar\n",
              isaName(isa()), compared);
}

// A target stored sparse (its non-zero deltas) gives the bits of the same target stored dense
// (zeros elsewhere), in every precision mode: same products, same order, same fusing.
TEST_P(Morph, SparseAndDenseStorageGiveTheSameBits) {
  for (Precision p : kAllPrecisions) {
    for (uint32_t influences : {0u, 4u}) {
      MorphCase c{influences, MorphForm::kSparse, Sets::kAll, false, true, p};
      const SceneDesc sparse_scene = morphScene(c);
      c.form = MorphForm::kDense;
      const SceneDesc dense_scene = morphScene(c);
      MorphSetup sparse(sparse_scene, kVertices, kSeed);
      MorphSetup dense(dense_scene, kVertices, kSeed);
      for (uint32_t k = 0; k < kTargets; ++k) {
        const MorphData::Target& from = sparse.morph.targets[k];
        MorphData::Target& to = dense.morph.targets[k];
        for (int c3 = 0; c3 < 3; ++c3) {
          to.position[c3].assign(kVertices, 0.0f);
          to.normal[c3].assign(kVertices, 0.0f);
          to.tangent[c3].assign(kVertices, 0.0f);
          for (size_t e = 0; e < from.index.size(); ++e) {
            to.position[c3][from.index[e]] = from.position[c3][e];
            to.normal[c3][from.index[e]] = from.normal[c3][e];
            to.tangent[c3][from.index[e]] = from.tangent[c3][e];
          }
        }
      }
      dense.bind(dense_scene);
      Outputs a, b;
      runMorph(sparse_scene, isa(), sparse, &a);
      runMorph(dense_scene, isa(), dense, &b);
      if (HasFatalFailure()) return;
      EXPECT_TRUE(sameBits(a, b)) << isaName(isa()) << " " << precisionName(p)
                                  << " k=" << influences;
    }
  }
}

// All weights zero: the outputs of the scene without targets, bit for bit, and no delta is
// read (the delta streams are unreadable pages).
TEST_P(Morph, ZeroWeightsCostNothingAndAreNeverRead) {
  const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
  const size_t bytes = (kVertices * sizeof(float) + page - 1) / page * page;
  void* unreadable = mmap(nullptr, bytes, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(unreadable, MAP_FAILED);
  for (MorphForm form : {MorphForm::kDense, MorphForm::kSparse}) {
    MorphCase c{4, form, Sets::kAll, false, true, Precision::kRefined};
    const SceneDesc scene = morphScene(c);
    SceneDesc plain = scene;
    plain.morph = MorphDesc{};
    MorphSetup setup(scene, kVertices, kSeed);
    setup.morph.weights.assign(kTargets, 0.0f);
    setup.morph.weights[1] = -0.0f;
    setup.bind(scene);
    const auto* nothing = static_cast<const float*>(unreadable);
    for (MorphTarget& t : setup.morph.streams) {
      const size_t size = form == MorphForm::kDense ? kVertices : t.index.size;
      for (int c3 = 0; c3 < 3; ++c3)
        t.position[c3] = t.normal[c3] = t.tangent[c3] = {nothing, size};
    }
    Outputs morphed, unmorphed;
    runMorph(scene, isa(), setup, &morphed);
    MorphSetup without(plain, kVertices, kSeed);
    runMorph(plain, isa(), without, &unmorphed);
    if (HasFatalFailure()) break;
    EXPECT_TRUE(sameBits(morphed, unmorphed))
        << isaName(isa()) << " form " << static_cast<int>(form);
  }
  munmap(unreadable, bytes);
}

// Any split of the mesh into ranges (sparse entries found from any first vertex) gives the
// bits of one run; so do strided position, normal and tangent inputs.
TEST_P(Morph, RangesAndStridedInputsGiveTheBitsOfOneRun) {
  for (MorphForm form : {MorphForm::kDense, MorphForm::kSparse}) {
    MorphCase c{4, form, Sets::kAll, true, true, Precision::kExact};
    const SceneDesc scene = morphScene(c);
    const MorphSetup setup(scene, kVertices, kSeed);
    Outputs whole;
    runMorph(scene, isa(), setup, &whole);
    if (HasFatalFailure()) return;

    Plan plan;
    PlanOptions options;
    options.isa = isa();
    ASSERT_TRUE(Plan::create(scene, options, &plan).ok());
    ASSERT_TRUE(plan.setFrame(setup.frame).ok());
    Outputs pieces;
    pieces.allocate(scene, kVertices);
    Binding binding;
    ASSERT_TRUE(plan.bind(setup.in, pieces.streams(), kVertices, &binding).ok());
    const size_t cuts[] = {0, 1, 5, 130, 517, 518, 1030, kVertices};
    for (size_t i = 0; i + 1 < sizeof cuts / sizeof cuts[0]; ++i) {
      ASSERT_TRUE(plan.run(binding, cuts[i], cuts[i + 1] - cuts[i]).ok());
    }
    EXPECT_TRUE(sameBits(whole, pieces))
        << isaName(isa()) << " ranges, form " << static_cast<int>(form);

    // Position, normal and tangent interleaved in one vertex of 12 floats.
    constexpr size_t kFloats = 12;
    std::vector<float> vertices(kVertices * kFloats);
    InputStreams in = setup.in;
    for (int c4 = 0; c4 < 4; ++c4) {
      for (size_t v = 0; v < kVertices; ++v) {
        if (c4 < 3) vertices[v * kFloats + c4] = setup.mesh.position[c4][v];
        if (c4 < 3) vertices[v * kFloats + 4 + c4] = setup.mesh.normal[c4][v];
        vertices[v * kFloats + 8 + c4] = setup.mesh.tangent[c4][v];
      }
      if (c4 < 3) {
        in.position[c4] = {vertices.data() + c4, kVertices, kFloats * sizeof(float)};
        in.normal[c4] = {vertices.data() + 4 + c4, kVertices, kFloats * sizeof(float)};
      }
      in.tangent[c4] = {vertices.data() + 8 + c4, kVertices, kFloats * sizeof(float)};
    }
    Outputs strided;
    strided.allocate(scene, kVertices);
    runPlanStreams(scene, isa(), setup.frame, in, strided.streams(), kVertices);
    if (HasFatalFailure()) return;
    EXPECT_TRUE(sameBits(whole, strided))
        << isaName(isa()) << " strided, form " << static_cast<int>(form);
  }
}

// Every stream a target has ends at a PROT_NONE page, for counts 0..3W+1 at every misaligned
// start: the stage reads nothing outside them (dense deltas, sparse indices and deltas) and
// the results still match the reference.
TEST_P(Morph, GuardPagesAroundEveryMorphStream) {
  const size_t width = isa() == Isa::kAvx512  ? 16
                       : isa() == Isa::kAvx2  ? 8
                       : isa() == Isa::kSse41 ? 4
                                              : 1;
  for (MorphForm form : {MorphForm::kDense, MorphForm::kSparse}) {
    MorphCase c{2, form, Sets::kAll, true, true, Precision::kExact};
    const SceneDesc scene = morphScene(c);
    for (size_t count = 0; count <= 3 * width + 1; ++count) {
      MorphSetup setup(scene, count, kSeed + count);
      // Copy every morph stream so that it ends exactly at a guard page.
      std::vector<std::unique_ptr<GuardedRegion>> regions;
      auto guard = [&](auto& stream) {
        using T = std::remove_const_t<std::remove_reference_t<decltype(*stream.data)>>;
        if (stream.data == nullptr) return;
        regions.push_back(std::make_unique<GuardedRegion>(stream.size * sizeof(T)));
        T* copy = static_cast<T*>(regions.back()->data());
        std::memcpy(copy, stream.data, stream.size * sizeof(T));
        stream.data = copy;
      };
      for (MorphTarget& t : setup.morph.streams) {
        guard(t.index);
        for (int c3 = 0; c3 < 3; ++c3) {
          guard(t.position[c3]);
          guard(t.normal[c3]);
          guard(t.tangent[c3]);
        }
      }
      Outputs out;
      out.allocate(scene, count);
      runPlanStreams(scene, isa(), setup.frame, setup.in, out.streams(), count);
      if (HasFatalFailure()) return;
      const OutputTolerance tolerance = kernelTolerance(scene.precision);
      const OutputTolerance e = measureErrors(scene, setup.in, setup.frame, count, out);
      EXPECT_LE(e.position, tolerance.position) << isaName(isa()) << " count " << count;
      EXPECT_LE(e.normal, tolerance.normal) << isaName(isa()) << " count " << count;
      EXPECT_LE(e.tangent, tolerance.tangent) << isaName(isa()) << " count " << count;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Isa, Morph, ::testing::ValuesIn(kAllIsas), isaParamName);

}  // namespace
}  // namespace vertexpipe::kernel_test
