// SPDX-License-Identifier: MIT
//
// Instanced skinning, the way an engine uses vertexpipe: one skinned mesh, held as the
// interleaved vertices a glTF loader produces, drawn as eight characters, each in its own
// animation state, skinned every frame on a small job system into one interleaved upload
// buffer that the GPU then draws from.
//
//   per mesh      one SceneDesc and one Plan, made at load time
//   per instance  one Binding (the shared vertices, the instance's slice of the upload buffer),
//                 checked once; one Pose, prepared every frame from the instance's bone palette
//
// The program checks every vertex it skinned against the plain formulas of docs/semantics.md
// and exits with status 1 on a mismatch (ctest runs it, label `example`).
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <vertexpipe/vertexpipe.h>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

namespace {

// A skinned glTF vertex: POSITION, NORMAL, TEXCOORD_0, JOINTS_0 (unsigned bytes) and WEIGHTS_0
// (floats), interleaved in one buffer view.
struct SkinnedVertex {
  float position[3];
  float normal[3];
  float uv[2];
  uint8_t joints[4];
  float weights[4];
};

// What the GPU draws from: camera-space position and normal, and the texture coordinate. The
// plan writes every byte of it (no padding, no member it leaves alone), which is what lets
// OutputStreams::Memory::kWriteOnce write whole cache lines (32 bytes: two vertices a line).
struct UploadVertex {
  float position[3];
  float normal[3];
  float uv[2];
};
static_assert(sizeof(UploadVertex) == 8 * sizeof(float), "the outputs tile the vertex exactly");

constexpr int kBones = 4;
constexpr float kBoneLength = 0.5f;
constexpr int kRings = 41, kSides = 24;  // 42 x 25 = 1050 vertices: SIMD groups and a tail
constexpr int kInstances = 8;
constexpr int kFrames = 3;
constexpr unsigned kWorkers = 3;

// A tube along +y, one bone per kBoneLength, a stand-in for what a loader would give. Each
// ring is weighted to the bones whose middle is within a bone length of it, linearly.
std::vector<SkinnedVertex> makeTube() {
  std::vector<SkinnedVertex> mesh;
  for (int r = 0; r <= kRings; ++r) {
    const float v = static_cast<float>(r) / kRings;
    const float y = v * kBones * kBoneLength;
    float weights[kBones], sum = 0.0f;
    for (int b = 0; b < kBones; ++b) {
      const float from_middle = std::fabs(y - (static_cast<float>(b) + 0.5f) * kBoneLength);
      weights[b] = std::max(0.0f, 1.0f - from_middle / kBoneLength);
      sum += weights[b];
    }
    for (int s = 0; s <= kSides; ++s) {  // the seam's vertices twice, so that u runs 0..1
      const float u = static_cast<float>(s) / kSides;
      const float angle = 6.2831853f * u;
      SkinnedVertex vertex = {{0.3f * std::cos(angle), y, 0.3f * std::sin(angle)},
                              {std::cos(angle), 0.0f, std::sin(angle)},
                              {u, v},
                              {0, 1, 2, 3},
                              {}};
      for (int b = 0; b < kBones; ++b) vertex.weights[b] = weights[b] / sum;
      mesh.push_back(vertex);
    }
  }
  return mesh;
}

// One character's palette at time t: a chain of bones, each bent about z at its joint, placed
// in the world. Entry b takes a bind-pose vertex to the world: world * (joint b now) *
// inverse(joint b in the bind pose), as a glTF skin's joint matrices do.
std::vector<glm::mat4> animate(float t, const glm::mat4& world) {
  std::vector<glm::mat4> palette(kBones);
  glm::mat4 joint = world;
  for (int b = 0; b < kBones; ++b) {
    if (b > 0) joint = glm::translate(joint, glm::vec3(0.0f, kBoneLength, 0.0f));
    joint = glm::rotate(joint, 0.5f * std::sin(t + static_cast<float>(b)), glm::vec3(0, 0, 1));
    const glm::vec3 bind_offset(0.0f, -static_cast<float>(b) * kBoneLength, 0.0f);
    palette[b] = joint * glm::translate(glm::mat4(1.0f), bind_offset);
  }
  return palette;
}

// Each character wears its own cell of a 4 x 2 texture atlas: per-instance state, so it is
// part of the instance's frame, like its bones. TexGen::kPassThrough feeds the matrix
// (u, v, 1, 0), so the cell's offset goes in the third column.
glm::mat4 atlasCell(int instance) {
  glm::mat4 texture(1.0f);
  texture[0][0] = 0.25f;
  texture[1][1] = 0.5f;
  texture[2] = glm::vec4(0.25f * static_cast<float>(instance % 4),
                         0.5f * static_cast<float>(instance / 4), 1.0f, 0.0f);
  return texture;
}

// A minimal job system: worker threads taking job indices from a shared counter. An engine has
// its own; vertexpipe asks nothing of it but "run these jobs, return when they are done" (the
// same contract as vertexpipe::JobSubmitter, for runParallel() on one large mesh).
class JobPool {
 public:
  explicit JobPool(unsigned workers) {
    for (unsigned w = 0; w < workers; ++w) threads_.emplace_back([this] { work(); });
  }
  ~JobPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

  // Runs job(i) for every i in [0, count) on the workers and returns when all have run.
  void run(size_t count, const std::function<void(size_t)>& job) {
    std::unique_lock<std::mutex> lock(mutex_);
    job_ = &job;
    next_ = 0;
    count_ = count;
    finished_ = 0;
    wake_.notify_all();
    done_.wait(lock, [this] { return finished_ == count_; });
  }

 private:
  void work() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return stop_ || next_ < count_; });
      if (stop_) return;
      const size_t i = next_++;
      lock.unlock();
      (*job_)(i);
      lock.lock();
      if (++finished_ == count_) done_.notify_one();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(size_t)>* job_ = nullptr;
  size_t next_ = 0, count_ = 0, finished_ = 0;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

// The plan's result for one vertex worked out the plain way (docs/semantics.md): the view times
// each bone, blended by the weights; with NormalMatrixMode::kBoneMatrix the blend's own 3x3
// turns the normal; then (u, v, 1, 0) through the texture matrix.
UploadVertex expected(const SkinnedVertex& v, const std::vector<glm::mat4>& palette,
                      const glm::mat4& view, const glm::mat4& texture) {
  glm::mat4 blend(0.0f);
  for (int j = 0; j < 4; ++j) blend += v.weights[j] * (view * palette[v.joints[j]]);
  const glm::vec3 p(blend * glm::vec4(v.position[0], v.position[1], v.position[2], 1.0f));
  const glm::vec3 n =
      glm::normalize(glm::mat3(blend) * glm::vec3(v.normal[0], v.normal[1], v.normal[2]));
  const glm::vec4 t = texture * glm::vec4(v.uv[0], v.uv[1], 1.0f, 0.0f);
  return {{p.x, p.y, p.z}, {n.x, n.y, n.z}, {t.x, t.y}};
}

// The first of the 8 floats (position, normal, uv) that differs beyond rounding, or -1.
int firstMismatch(const UploadVertex& got, const UploadVertex& want, float* got_value,
                  float* want_value) {
  float g[8], w[8];
  std::memcpy(g, &got, sizeof g);
  std::memcpy(w, &want, sizeof w);
  for (int c = 0; c < 8; ++c) {
    *got_value = g[c];
    *want_value = w[c];
    if (!(std::fabs(g[c] - w[c]) <= 1e-4f * (1.0f + std::fabs(w[c])))) return c;
  }
  return -1;
}

int fail(const char* call, const vertexpipe::Status& s) {
  std::fprintf(stderr, "%s: %s: %s\n", call, s.field, s.message);
  return EXIT_FAILURE;
}

}  // namespace

int main() {
  const std::vector<SkinnedVertex> mesh = makeTube();
  const size_t n = mesh.size();

  // What this mesh needs, fixed when it is loaded. Its bones only rotate and move, so their own
  // 3x3 turns normals correctly (kBoneMatrix): the blend then reads 12 floats per bone, not 24.
  vertexpipe::SceneDesc scene;
  scene.influences = 4;  // JOINTS_0 / WEIGHTS_0: four u8 indices and four stored weights
  scene.bone_count = kBones;
  scene.normal_matrix = vertexpipe::NormalMatrixMode::kBoneMatrix;
  scene.normalize = true;
  scene.texgen = vertexpipe::TexGen::kPassThrough;  // the mesh's uv, through the atlas cell
  scene.texcoord_count = 2;
  scene.outputs =
      vertexpipe::kOutputPosition | vertexpipe::kOutputNormal | vertexpipe::kOutputTexcoord;

  // One plan for the mesh, not one per character: create() validates the scene and picks the
  // ISA and the specialised stages once, and the plan never changes afterwards, so every
  // instance and every thread shares it. What differs per character lives in its Pose.
  vertexpipe::Plan plan;
  if (vertexpipe::Status s = vertexpipe::Plan::create(scene, {}, &plan); !s)
    return fail("Plan::create", s);
  std::printf("plan: %s\n", plan.describe());

  // The vertices stay as the loader gave them: no copy into one array per component. Each
  // stream points at one member of the first vertex and steps by the vertex's size; the plan
  // reads whole vertices with wide loads and transposes them in registers.
  const size_t in_stride = sizeof(SkinnedVertex);
  const SkinnedVertex* first = mesh.data();
  vertexpipe::InputStreams in;
  for (int c = 0; c < 3; ++c) {
    in.position[c] = {&first->position[c], n, in_stride};
    in.normal[c] = {&first->normal[c], n, in_stride};
  }
  for (int c = 0; c < 2; ++c) in.texcoord[c] = {&first->uv[c], n, in_stride};
  for (int j = 0; j < 4; ++j) {
    in.bone_index_u8[j] = {&first->joints[j], n, in_stride};
    in.weight[j] = {&first->weights[j], n, in_stride};
  }

  // One upload buffer for every character, instance k in vertices [k n, (k + 1) n). In an
  // engine it is mapped GPU memory, often write-combined: the CPU must not read it, and partial
  // writes to a line cost a bus transaction each. kWriteOnce writes each line once, whole, with
  // non-temporal stores, which needs the outputs to tile the vertex (whole_lines says they do).
  // Bindings are checked once here, not per frame.
  std::vector<UploadVertex> upload(kInstances * n);
  std::vector<vertexpipe::Binding> bindings(kInstances);
  const size_t out_stride = sizeof(UploadVertex);
  for (int k = 0; k < kInstances; ++k) {
    UploadVertex* slice = &upload[k * n];
    vertexpipe::OutputStreams out;
    for (int c = 0; c < 3; ++c) {
      out.position[c] = {&slice->position[c], n, out_stride};
      out.normal[c] = {&slice->normal[c], n, out_stride};
    }
    for (int c = 0; c < 2; ++c) out.texcoord[c] = {&slice->uv[c], n, out_stride};
    out.memory = vertexpipe::OutputStreams::Memory::kWriteOnce;
    if (vertexpipe::Status s = plan.bind(in, out, n, &bindings[k]); !s)
      return fail("Plan::bind", s);
  }
  std::printf("%zu vertices, %d instances, binding.whole_lines = %s\n", n, kInstances,
              bindings[0].whole_lines ? "true" : "false");
  if (!bindings[0].whole_lines) {
    std::fprintf(stderr, "the upload vertex should take the whole-line path\n");
    return EXIT_FAILURE;
  }

  // A Pose per character: the palette with the view folded in, prepared each frame in
  // O(bones). prepare() writes only its pose and run() only its binding's outputs, so the
  // characters are independent jobs: prepare and skin each on whichever worker takes it.
  std::vector<vertexpipe::Pose> poses(kInstances);
  std::vector<std::vector<glm::mat4>> palettes(kInstances);
  std::vector<vertexpipe::Status> results(kInstances);
  const glm::mat4 view = glm::lookAt(glm::vec3(0, 1, 12), glm::vec3(0, 1, 0), glm::vec3(0, 1, 0));
  JobPool pool(kWorkers);
  size_t mismatches = 0;
  for (int frame = 0; frame < kFrames; ++frame) {
    // The game's side: each character at its own point of its animation, in its own place.
    for (int k = 0; k < kInstances; ++k) {
      const float time = static_cast<float>(frame) / 30.0f + 0.7f * static_cast<float>(k);
      const glm::vec3 place(1.2f * (static_cast<float>(k) - 3.5f), 0.0f, 0.0f);
      palettes[k] = animate(time, glm::translate(glm::mat4(1.0f), place));
    }
    pool.run(kInstances, [&](size_t k) {
      vertexpipe::FrameConstants constants;
      constants.bones = palettes[k].data();
      constants.bone_count = kBones;
      constants.view = view;
      constants.texture = atlasCell(static_cast<int>(k));
      results[k] = plan.prepare(constants, &poses[k]);
      if (results[k]) results[k] = plan.run(poses[k], bindings[k], 0, n);
    });

    // Checking reads the upload buffer back: fine here, where it is ordinary memory.
    for (int k = 0; k < kInstances; ++k) {
      if (!results[k]) return fail("Plan::prepare / Plan::run", results[k]);
      for (size_t i = 0; i < n; ++i) {
        const UploadVertex want = expected(mesh[i], palettes[k], view, atlasCell(k));
        float got_value, want_value;
        const int c = firstMismatch(upload[k * n + i], want, &got_value, &want_value);
        if (c < 0) continue;
        if (++mismatches <= 5)
          std::fprintf(stderr, "frame %d, instance %d, vertex %zu, float %d: %g, expected %g\n",
                       frame, k, i, c, got_value, want_value);
      }
    }
  }
  std::printf("%d frames x %d instances x %zu vertices checked: %zu mismatches\n", kFrames,
              kInstances, n, mismatches);
  return mismatches == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
