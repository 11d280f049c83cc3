// SPDX-License-Identifier: MIT
#include "kernel_test_util.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>

#include "meshdata.h"
#include "vertexpipe/reference.h"

namespace vertexpipe::kernel_test {

bool texGenReadsNormal(TexGenKind t) {
  return t == TexGenKind::kCameraNormal || t == TexGenKind::kReflectLocal ||
         t == TexGenKind::kReflectOrthogonal || t == TexGenKind::kSphereLocal ||
         t == TexGenKind::kSphereOrthogonal;
}

bool validStages(NormalKind n, TexGenKind t) {
  return n != NormalKind::kNone || !texGenReadsNormal(t);
}

const char* texGenKindName(TexGenKind t) {
  switch (t) {
    case TexGenKind::kNone:
      return "none";
    case TexGenKind::kPassThrough:
      return "pass-through";
    case TexGenKind::kCameraNormal:
      return "camera-normal";
    case TexGenKind::kCameraPosition:
      return "camera-position";
    case TexGenKind::kReflectLocal:
      return "reflect-local";
    case TexGenKind::kReflectOrthogonal:
      return "reflect-orthogonal";
    case TexGenKind::kSphereLocal:
      return "sphere-local";
    case TexGenKind::kSphereOrthogonal:
      return "sphere-orthogonal";
  }
  return "?";
}

RuntimeSwitches sampleSwitches(uint64_t* rng_state) {
  meshdata::Rng rng(*rng_state);
  RuntimeSwitches s;
  s.index_u16 = rng.below(2) != 0;
  s.implicit_last = rng.below(2) != 0;
  s.right_handed = rng.below(2) != 0;
  s.texcoord_count = 2 + rng.below(3);
  s.divide_per_vertex = rng.below(2) != 0;
  s.out_position = rng.below(2) != 0;
  s.out_clip = rng.below(2) != 0;
  *rng_state = rng.next();
  return s;
}

SceneDesc makeScene(uint32_t influences, NormalKind n, TexGenKind t, Precision p,
                    const RuntimeSwitches& s, uint32_t bone_count) {
  SceneDesc scene;
  scene.influences = influences;
  scene.weight_mode = s.implicit_last ? WeightMode::kImplicitLast : WeightMode::kExplicit;
  scene.index_type = s.index_u16 ? IndexType::kU16 : IndexType::kU8;
  scene.bone_count = influences > 0 ? bone_count : 0;
  scene.normalize = n == NormalKind::kTransformNormalize;
  scene.normal_matrix =
      s.bone_matrix ? NormalMatrixMode::kBoneMatrix : NormalMatrixMode::kInverseTranspose;
  switch (t) {
    case TexGenKind::kNone:
      scene.texgen = TexGen::kNone;
      break;
    case TexGenKind::kPassThrough:
      scene.texgen = TexGen::kPassThrough;
      break;
    case TexGenKind::kCameraNormal:
      scene.texgen = TexGen::kCameraSpaceNormal;
      break;
    case TexGenKind::kCameraPosition:
      scene.texgen = TexGen::kCameraSpacePosition;
      break;
    case TexGenKind::kReflectLocal:
    case TexGenKind::kReflectOrthogonal:
      scene.texgen = TexGen::kReflection;
      break;
    case TexGenKind::kSphereLocal:
    case TexGenKind::kSphereOrthogonal:
      scene.texgen = TexGen::kSphereMap;
      break;
  }
  scene.viewer = t == TexGenKind::kReflectOrthogonal || t == TexGenKind::kSphereOrthogonal
                     ? Viewer::kOrthogonal
                     : Viewer::kLocal;
  scene.handedness = s.right_handed ? Handedness::kRight : Handedness::kLeft;
  scene.texcoord_count = s.texcoord_count;
  // Projection needs a generated coordinate.
  scene.projected = s.divide_per_vertex && t != TexGenKind::kNone;
  scene.divide_per_vertex = scene.projected;
  uint32_t outputs = 0;
  if (s.out_position) outputs |= kOutputPosition;
  if (s.out_clip) outputs |= kOutputClip;
  // A normal stage the texgen does not read runs only for the normal output.
  if (n != NormalKind::kNone && !texGenReadsNormal(t)) outputs |= kOutputNormal;
  if (t != TexGenKind::kNone) outputs |= kOutputTexcoord;
  if (outputs == 0) outputs = kOutputPosition;
  scene.outputs = outputs;
  scene.precision = p;
  return scene;
}

namespace {

glm::mat4 smallRigidScaled(meshdata::Rng& rng, float max_angle, float max_translation,
                           bool non_uniform) {
  const glm::vec3 axis = glm::normalize(
      glm::vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) + glm::vec3(0.01f));
  glm::mat4 m =
      glm::translate(glm::mat4(1.0f), glm::vec3(rng.uniform(-max_translation, max_translation),
                                                rng.uniform(-max_translation, max_translation),
                                                rng.uniform(-max_translation, max_translation)));
  m = glm::rotate(m, rng.uniform(-max_angle, max_angle), axis);
  if (non_uniform) {
    m = glm::scale(
        m, glm::vec3(rng.uniform(0.8f, 1.2f), rng.uniform(0.8f, 1.2f), rng.uniform(0.8f, 1.2f)));
  }
  return m;
}

}  // namespace

TestMesh makeMesh(size_t count, uint32_t bone_count, bool right_handed, uint64_t seed) {
  meshdata::Rng rng(seed);
  // Influences 4..7 come from a sequence of their own, so the first four (and every test of up
  // to four influences) see the data they always did.
  meshdata::Rng more_rng(seed ^ 0x6d6f7265u);
  TestMesh mesh;
  mesh.count = count;
  const float facing = right_handed ? 1.0f : -1.0f;  // the sign of Nz of a camera-facing normal
  // At least one vertex stored, so that an empty mesh still has non-null streams.
  for (size_t i = 0; i < (count > 0 ? count : 1); ++i) {
    for (int c = 0; c < 3; ++c) mesh.position[c].push_back(rng.uniform(-1.0f, 1.0f));
    glm::vec3 n(rng.uniform(-0.6f, 0.6f), rng.uniform(-0.6f, 0.6f), facing);
    n = glm::normalize(n);
    for (int c = 0; c < 3; ++c) mesh.normal[c].push_back(n[c]);
    for (int c = 0; c < 2; ++c) mesh.texcoord[c].push_back(rng.uniform(0.0f, 1.0f));
    float w[4], sum = 0.0f;
    for (float& x : w) sum += (x = rng.uniform(0.05f, 1.0f));
    for (int j = 0; j < 4; ++j) {
      mesh.weight[j].push_back(w[j] / sum);
      const uint32_t bone = rng.below(bone_count);
      mesh.index_u16[j].push_back(static_cast<uint16_t>(bone));
      mesh.index_u8[j].push_back(static_cast<uint8_t>(std::min(bone, 255u)));
    }
    // The four after them add up to 1/4: eight weights sum to 1.25 (never renormalised), and
    // an implied eighth weight is negative.
    float more[4], more_sum = 0.0f;
    for (float& x : more) more_sum += (x = more_rng.uniform(0.05f, 1.0f));
    for (int j = 4; j < 8; ++j) {
      mesh.weight[j].push_back(0.25f * more[j - 4] / more_sum);
      const uint32_t bone = more_rng.below(bone_count);
      mesh.index_u16[j].push_back(static_cast<uint16_t>(bone));
      mesh.index_u8[j].push_back(static_cast<uint8_t>(std::min(bone, 255u)));
    }
  }
  // Tangents from a generator of their own, so that the other arrays are what they were before
  // tangents: unit, perpendicular to the normal, in a random direction around it.
  meshdata::Rng tangent_rng(seed ^ 0x7a9e9700u);
  for (size_t i = 0; i < mesh.normal[0].size(); ++i) {
    const glm::vec3 n(mesh.normal[0][i], mesh.normal[1][i], mesh.normal[2][i]);
    glm::vec3 t;
    do {
      const glm::vec3 r(tangent_rng.uniform(-1.0f, 1.0f), tangent_rng.uniform(-1.0f, 1.0f),
                        tangent_rng.uniform(-1.0f, 1.0f));
      t = glm::cross(n, r);
    } while (glm::dot(t, t) < 1e-2f);
    t = glm::normalize(t);
    for (int c = 0; c < 3; ++c) mesh.tangent[c].push_back(t[c]);
    mesh.tangent[3].push_back(tangent_rng.below(2) != 0 ? 1.0f : -1.0f);
  }
  for (uint32_t b = 0; b < bone_count; ++b)
    mesh.bones.push_back(smallRigidScaled(rng, 0.2f, 0.5f, true));
  mesh.world = smallRigidScaled(rng, 0.2f, 0.5f, true);
  mesh.view = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, right_handed ? -5.0f : 5.0f)) *
              smallRigidScaled(rng, 0.1f, 0.0f, false);
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r)
      mesh.projection[c][r] = rng.uniform(-1.0f, 1.0f) + (c == r ? 2.0f : 0.0f);
  }
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r)
      mesh.texture[c][r] = rng.uniform(-0.2f, 0.2f) + (c == r ? 1.0f : 0.0f);
  }
  return mesh;
}

MorphData makeMorph(size_t count, uint32_t targets, MorphForm form, uint64_t seed) {
  meshdata::Rng rng(seed);
  // The tangent deltas from a generator of their own, so that the position and normal deltas
  // stay those of the seed whatever else is drawn.
  meshdata::Rng tangent_rng(seed ^ 0x74616e67656e74);  // "tangent"
  MorphData morph;
  morph.targets.resize(targets);
  constexpr float kWeights[] = {0.5f, 0.0f, -0.25f, 1.5f, 0.75f, 0.0f, 1.0f, 0.3f};
  for (uint32_t k = 0; k < targets; ++k) {
    MorphData::Target& t = morph.targets[k];
    // Dense: at least one element stored, so that an empty mesh still has non-null streams.
    const size_t stored = form == MorphForm::kDense && count == 0 ? 1 : count;
    for (size_t i = 0; i < stored; ++i) {
      if (form == MorphForm::kSparse && rng.below(3) != 0) continue;
      if (form == MorphForm::kSparse) t.index.push_back(static_cast<uint32_t>(i));
      for (int c = 0; c < 3; ++c) {
        t.position[c].push_back(rng.uniform(-0.3f, 0.3f));
        t.normal[c].push_back(rng.uniform(-0.2f, 0.2f));
        t.tangent[c].push_back(tangent_rng.uniform(-0.1f, 0.1f));
      }
    }
    morph.weights.push_back(kWeights[k % 8]);
  }
  return morph;
}

void MorphData::attach(const SceneDesc& scene, InputStreams* in, FrameConstants* frame) {
  const StreamSet::Inputs need = requiredStreams(scene).in;
  streams.assign(targets.size(), MorphTarget{});
  for (size_t k = 0; k < targets.size(); ++k) {
    const Target& t = targets[k];
    MorphTarget& s = streams[k];
    if (need.morph_index) s.index = {t.index.data(), t.index.size()};
    for (int c = 0; c < 3; ++c) {
      if (need.morph_position[c]) s.position[c] = {t.position[c].data(), t.position[c].size()};
      if (need.morph_normal[c]) s.normal[c] = {t.normal[c].data(), t.normal[c].size()};
      if (need.morph_tangent[c]) s.tangent[c] = {t.tangent[c].data(), t.tangent[c].size()};
    }
  }
  in->morph_targets = streams.data();
  in->morph_target_count = streams.size();
  frame->morph_weights = weights.data();
  frame->morph_weight_count = weights.size();
}

InputStreams TestMesh::streams(const SceneDesc& scene) const {
  return meshdata::inputStreamsOf(*this, scene, count);
}

FrameConstants TestMesh::frame(const SceneDesc& scene) const {
  FrameConstants f;
  if (scene.influences > 0) {
    f.bones = bones.data();
    f.bone_count = bones.size();
  }
  f.world = world;
  f.view = view;
  f.projection = projection;
  f.texture = texture;
  return f;
}

void Outputs::allocate(const SceneDesc& scene, size_t vertex_count) {
  count = vertex_count;
  // At least one element, so that even an empty run gets real (non-null) pointers.
  auto fill = [vertex_count](std::vector<float>* v, int n) {
    for (int c = 0; c < n; ++c) v[c].assign(vertex_count > 0 ? vertex_count : 1, -12345.0f);
  };
  if (scene.outputs & kOutputPosition) fill(position, 3);
  if (scene.outputs & kOutputClip) fill(clip, 4);
  if (scene.outputs & kOutputNormal) fill(normal, 3);
  if (scene.outputs & kOutputTexcoord) fill(texcoord, static_cast<int>(scene.texcoord_count));
  if (scene.outputs & kOutputTangent) fill(tangent, 4);
  if (scene.outputs & kOutputBitangent) fill(bitangent, 3);
}

OutputStreams Outputs::streams() {
  OutputStreams out;
  auto bind = [this](std::vector<float>* v, Stream<float>* s, int n) {
    for (int c = 0; c < n; ++c) {
      if (!v[c].empty()) s[c] = {v[c].data(), count};
    }
  };
  bind(position, out.position, 3);
  bind(clip, out.clip, 4);
  bind(normal, out.normal, 3);
  bind(texcoord, out.texcoord, 4);
  bind(tangent, out.tangent, 4);
  bind(bitangent, out.bitangent, 3);
  return out;
}

void runPlanStreams(const SceneDesc& scene, Isa isa, const FrameConstants& frame,
                    const InputStreams& in, const OutputStreams& out, size_t count) {
  PlanOptions options;
  options.isa = isa;
  options.honour_environment = false;
  Plan plan;
  Status s = Plan::create(scene, options, &plan);
  ASSERT_TRUE(s.ok()) << "create: " << s.field << ": " << s.message;
  s = plan.setFrame(frame);
  ASSERT_TRUE(s.ok()) << "setFrame: " << s.field << ": " << s.message;
  s = plan.run(in, out, count);
  ASSERT_TRUE(s.ok()) << "run: " << s.field << ": " << s.message << " (" << plan.describe() << ")";
}

void runPlan(const SceneDesc& scene, Isa isa, const TestMesh& mesh, Outputs* out) {
  out->allocate(scene, mesh.count);
  runPlanStreams(scene, isa, mesh.frame(scene), mesh.streams(scene), out->streams(), mesh.count);
}

OutputTolerance measureErrors(const SceneDesc& scene, const TestMesh& mesh, const Outputs& out) {
  return measureErrors(scene, mesh.streams(scene), mesh.frame(scene), mesh.count, out);
}

OutputTolerance measureErrors(const SceneDesc& scene, const InputStreams& in,
                              const FrameConstants& frame_constants, size_t count,
                              const Outputs& out) {
  const reference::Frame<double> frame = reference::prepareFrame<double>(scene, frame_constants);
  reference::OutputBuffers<double> expected;
  expected.allocate(scene, count);
  reference::run<double>(scene, frame, in, 0, count, expected.arrays());

  auto worst = [&](const std::vector<double>* want, const std::vector<float>* got, int n) {
    double error = 0.0;
    if (got[0].empty()) return error;
    for (size_t i = 0; i < count; ++i) {
      double length2 = 0.0;
      for (int c = 0; c < n; ++c) length2 += want[c][i] * want[c][i];
      const double scale = std::max(1.0, std::sqrt(length2));
      for (int c = 0; c < n; ++c) {
        const double e = std::fabs(static_cast<double>(got[c][i]) - want[c][i]) / scale;
        // NaN compares false: count it as an infinite error.
        error = e <= error ? error : (std::isnan(e) ? INFINITY : e);
      }
    }
    return error;
  };
  OutputTolerance e{};
  e.position = worst(expected.position, out.position, 3);
  e.clip = worst(expected.clip, out.clip, 4);
  e.normal = worst(expected.normal, out.normal, 3);
  e.texcoord = worst(expected.texcoord, out.texcoord, static_cast<int>(scene.texcoord_count));
  e.tangent = worst(expected.tangent, out.tangent, 4);
  e.bitangent = worst(expected.bitangent, out.bitangent, 3);
  return e;
}

void expectWithinTolerance(const SceneDesc& scene, const TestMesh& mesh, const Outputs& out,
                           const std::string& what) {
  const OutputTolerance tolerance = kernelTolerance(scene.precision);
  const OutputTolerance e = measureErrors(scene, mesh, out);
  EXPECT_LE(e.position, tolerance.position) << what;
  EXPECT_LE(e.clip, tolerance.clip) << what;
  EXPECT_LE(e.normal, tolerance.normal) << what;
  EXPECT_LE(e.texcoord, tolerance.texcoord) << what;
  EXPECT_LE(e.tangent, tolerance.tangent) << what;
  EXPECT_LE(e.bitangent, tolerance.bitangent) << what;
}

const char* isaUnavailableReason(Isa isa) {
  if (isaSupported(isa)) return nullptr;
  SceneDesc scene;
  PlanOptions options;
  options.isa = isa;
  options.honour_environment = false;
  Plan plan;
  const Status s = Plan::create(scene, options, &plan);
  return s.ok() ? "not supported" : s.message;
}

void PerIsa::SetUp() {
  if (const char* reason = isaUnavailableReason(isa())) {
    std::fprintf(stderr, "SKIPPED %s: %s\n", isaName(isa()), reason);
    GTEST_SKIP() << "SKIPPED " << isaName(isa()) << ": " << reason;
  }
}

std::string isaParamName(const ::testing::TestParamInfo<Isa>& info) {
  std::string name = isaName(info.param);
  for (char& c : name) {
    if (c == '.') c = '_';
  }
  return name;
}

}  // namespace vertexpipe::kernel_test
