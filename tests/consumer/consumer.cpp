// SPDX-License-Identifier: MIT
// What an engine does with vertexpipe, and nothing else: a two-bone skinned strip through the
// public API, checked against values worked out by hand and against the installed reference
// pipeline (vertexpipe::reference). Built by both consumer projects
// (find_package and add_subdirectory) with no vertexpipe-specific compile flags.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <vertexpipe/mesh_buffers.h>
#include <vertexpipe/reference.h>
#include <vertexpipe/vertexpipe.h>
#include <glm/ext/matrix_transform.hpp>

namespace {

constexpr size_t kVertices = 37;  // several lane blocks and a tail on every ISA

bool near(float actual, float expected) {
  return std::fabs(actual - expected) <= 1e-5f * std::fmax(1.0f, std::fabs(expected));
}

}  // namespace

int main() {
  // Bone 0 moves +1 in x, bone 1 scales by 2; the view moves +10 in z. Vertex i sits at
  // (i, 1, 2) with normal (0, 0, 1), weights 1/4 and 3/4 on bones (i % 2, 1 - i % 2).
  vertexpipe::SceneDesc scene;
  scene.influences = 2;
  scene.bone_count = 2;
  scene.normalize = false;
  scene.outputs = vertexpipe::kOutputPosition | vertexpipe::kOutputNormal;
  scene.precision = vertexpipe::Precision::kExact;

  vertexpipe::Plan plan;
  if (vertexpipe::Status s = vertexpipe::Plan::create(scene, {}, &plan); !s) {
    std::fprintf(stderr, "create: %s: %s\n", s.field, s.message);
    return EXIT_FAILURE;
  }
  const glm::mat4 bones[2] = {glm::translate(glm::mat4(1.0f), glm::vec3(1, 0, 0)),
                              glm::scale(glm::mat4(1.0f), glm::vec3(2.0f))};
  vertexpipe::FrameConstants frame;
  frame.bones = bones;
  frame.bone_count = 2;
  frame.view = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 10));
  if (vertexpipe::Status s = plan.setFrame(frame); !s) {
    std::fprintf(stderr, "setFrame: %s: %s\n", s.field, s.message);
    return EXIT_FAILURE;
  }

  std::vector<float> px(kVertices), py(kVertices, 1.0f), pz(kVertices, 2.0f);
  std::vector<float> nx(kVertices, 0.0f), ny(kVertices, 0.0f), nz(kVertices, 1.0f);
  std::vector<uint8_t> i0(kVertices), i1(kVertices);
  std::vector<float> w0(kVertices, 0.25f), w1(kVertices, 0.75f);
  for (size_t v = 0; v < kVertices; ++v) {
    px[v] = static_cast<float>(v);
    i0[v] = static_cast<uint8_t>(v % 2);
    i1[v] = static_cast<uint8_t>(1 - v % 2);
  }
  std::vector<float> out[6];
  for (auto& o : out) o.assign(kVertices, -1.0f);

  vertexpipe::InputStreams in;
  in.position[0] = {px.data(), kVertices};
  in.position[1] = {py.data(), kVertices};
  in.position[2] = {pz.data(), kVertices};
  in.normal[0] = {nx.data(), kVertices};
  in.normal[1] = {ny.data(), kVertices};
  in.normal[2] = {nz.data(), kVertices};
  in.bone_index_u8[0] = {i0.data(), kVertices};
  in.bone_index_u8[1] = {i1.data(), kVertices};
  in.weight[0] = {w0.data(), kVertices};
  in.weight[1] = {w1.data(), kVertices};
  vertexpipe::OutputStreams streams;
  for (int c = 0; c < 3; ++c) {
    streams.position[c] = {out[c].data(), kVertices};
    streams.normal[c] = {out[3 + c].data(), kVertices};
  }
  if (vertexpipe::Status s = plan.run(in, streams, kVertices); !s) {
    std::fprintf(stderr, "run: %s: %s\n", s.field, s.message);
    return EXIT_FAILURE;
  }

  int failures = 0;
  for (size_t v = 0; v < kVertices; ++v) {
    const float x = static_cast<float>(v);
    // Bone 0 first: 1/4 (x+1, 1, 2) + 3/4 (2x, 2, 4) + (0, 0, 10); normal 1/4 + 3/4 * 1/2.
    // Bone 1 first: 1/4 (2x, 2, 4) + 3/4 (x+1, 1, 2) + (0, 0, 10); normal 1/4 * 1/2 + 3/4.
    const bool bone0_first = v % 2 == 0;
    const float expected[6] = {bone0_first ? 1.75f * x + 0.25f : 1.25f * x + 0.75f,
                               bone0_first ? 1.75f : 1.25f,
                               bone0_first ? 13.5f : 12.5f,
                               0.0f,
                               0.0f,
                               bone0_first ? 0.625f : 0.875f};
    for (int c = 0; c < 6; ++c) {
      if (!near(out[c][v], expected[c])) {
        std::fprintf(stderr, "vertex %zu output %d: %g, expected %g\n", v, c, out[c][v],
                     expected[c]);
        ++failures;
      }
    }
  }
  // The same strip in one MeshBuffers block (the installed allocation helper): the same bytes.
  vertexpipe::MeshBuffers buffers;
  if (vertexpipe::Status s = vertexpipe::MeshBuffers::create(scene, kVertices, &buffers); !s) {
    std::fprintf(stderr, "MeshBuffers::create: %s: %s\n", s.field, s.message);
    return EXIT_FAILURE;
  }
  if (vertexpipe::Status s = buffers.copyInputs(in); !s) {
    std::fprintf(stderr, "copyInputs: %s: %s\n", s.field, s.message);
    return EXIT_FAILURE;
  }
  if (vertexpipe::Status s = plan.run(buffers.inputs(), buffers.outputs(), kVertices); !s) {
    std::fprintf(stderr, "run on MeshBuffers: %s: %s\n", s.field, s.message);
    return EXIT_FAILURE;
  }
  const vertexpipe::OutputStreams placed = buffers.outputs();
  for (size_t v = 0; v < kVertices; ++v) {
    for (int c = 0; c < 3; ++c) {
      if (placed.position[c].data[v] != out[c][v] || placed.normal[c].data[v] != out[3 + c][v]) {
        std::fprintf(stderr, "MeshBuffers: vertex %zu component %d differs\n", v, c);
        ++failures;
      }
    }
  }
  // The installed reference pipeline (vertexpipe::reference) agrees, in double.
  const auto reference_frame = vertexpipe::reference::prepareFrame<double>(scene, frame);
  vertexpipe::reference::OutputBuffers<double> expected_out;
  expected_out.allocate(scene, kVertices);
  vertexpipe::reference::run(scene, reference_frame, in, 0, kVertices, expected_out.arrays());
  for (size_t v = 0; v < kVertices; ++v) {
    for (int c = 0; c < 3; ++c) {
      if (!near(out[c][v], static_cast<float>(expected_out.position[c][v])) ||
          !near(out[3 + c][v], static_cast<float>(expected_out.normal[c][v]))) {
        std::fprintf(stderr, "reference: vertex %zu component %d differs\n", v, c);
        ++failures;
      }
    }
  }
  std::printf("consumer %s: %s\n", failures == 0 ? "ok" : "FAILED", plan.describe());
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
