// SPDX-License-Identifier: MIT
// A mesh prepared for timing: 64-byte aligned copies of its streams (what an engine's vertex
// buffers look like), output buffers, the double-precision reference per scene, the accuracy
// check, and the cost model (bytes moved and arithmetic per vertex) behind the roofline columns.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "aligned.h"
#include "meshdata.h"
#include "metrics.h"
#include "vertexpipe/reference.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::bench {

class BenchMesh {
 public:
  explicit BenchMesh(meshdata::Workload workload);

  const meshdata::Workload& workload() const { return workload_; }
  const std::string& name() const { return workload_.name; }
  size_t vertexCount() const { return workload_.mesh.vertexCount(); }

  // The streams `scene` reads (as meshdata's MeshData::streams picks them), pointing into the
  // aligned copies.
  InputStreams streams(const SceneDesc& scene) const;
  // The workload's frame for `scene` (no palette without skinning) with `texture` as the
  // texture matrix (the stage-cost table varies both).
  FrameConstants frame(const SceneDesc& scene, const glm::mat4& texture) const;

  // The double reference of `scene` (precision ignored) with frame(texture); computed once per
  // distinct scene and texture matrix, and kept.
  const reference::OutputBuffers<double>& referenceOutputs(const SceneDesc& scene,
                                                           const glm::mat4& texture);

 private:
  meshdata::Workload workload_;
  mutable std::map<const void*, AlignedVector<unsigned char>> copies_;  // keyed by source
  std::map<std::string, std::unique_ptr<reference::OutputBuffers<double>>> references_;
};

// Aligned output storage for every output `scene` writes.
using BenchOutputs = meshdata::OutputBuffersOf<AlignedVector<float>>;

// A stable text key of everything in `scene` and `texture` that changes the reference's result.
std::string sceneKey(const SceneDesc& scene, const glm::mat4& texture);

// Bytes read and written per vertex by a run over these streams (every non-empty stream,
// element size times one).
double bytesPerVertex(const InputStreams& in, const OutputStreams& out);

// The cost model of the compute roofline: the floating-point operations per vertex that the
// scene needs at least (a multiply, an add, a fused multiply-add, a square root or a divide
// each count one), counted the same way for every implementation. See docs/benchmark.md.
double opsPerVertex(const SceneDesc& scene);

// Accuracy of one run against the double reference, and whether it is within tolerance.
struct Accuracy {
  metrics::OutputErrors errors;
  bool passed = true;
  std::string failure;  // which output exceeded its tolerance, by how much
  // Summary figures (NaN where the scene has no such output).
  double position_rel = 0, normal_angle = 0, direction_angle = 0, uv = 0, texels_1024 = 0;
};

// Tolerances per precision mode (docs/benchmark.md): maxima, except the exact sphere map's
// texcoords, which are checked at the 99.9th percentile because s = Rx / m amplifies any
// rounding without bound where the reflection approaches the forward axis (m -> 0).
Accuracy checkAccuracy(const SceneDesc& scene, Precision precision, const OutputStreams& got,
                       const reference::OutputBuffers<double>& ref, size_t count);

// An order-dependent checksum of every output value's bits: consumes the outputs and lets two
// runs be compared at a glance.
uint64_t checksum(const OutputStreams& out, size_t count);

}  // namespace vertexpipe::bench
