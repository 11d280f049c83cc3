// SPDX-License-Identifier: MIT
// A mesh prepared for timing: the streams a timed case runs on (staggered in one block, as
// vertexpipe::MeshBuffers places them, or each allocated on its own), output buffers, the
// double-precision reference per scene, the accuracy check, and the cost model (bytes moved and
// arithmetic per vertex) behind the roofline columns.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "aligned.h"
#include "meshdata.h"
#include "metrics.h"
#include "vertexpipe/mesh_buffers.h"
#include "vertexpipe/reference.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::bench {

// How much the skinning blend can amplify float round-off on a mesh: the largest, over the
// vertices, of sum_j |w_j M_j x| / |sum_j w_j M_j x| for the skinned position (x = [p, 1], M_j
// the bone's view * bone matrix) and for the normal (x = n, M_j its normal matrix). 1 without
// skinning; large where the weighted bone transforms nearly cancel, whose sum then keeps only
// the low digits of its terms.
struct BlendCondition {
  double position = 1.0;
  double normal = 1.0;
};

class BenchMesh {
 public:
  explicit BenchMesh(meshdata::Workload workload);

  const meshdata::Workload& workload() const { return workload_; }
  const std::string& name() const { return workload_.name; }
  size_t vertexCount() const { return workload_.mesh.vertexCount(); }

  // The streams `scene` reads (as meshdata's MeshData::streams picks them), in the workload's
  // own vectors: for the untimed double reference. Timed cases copy them (CaseStreams).
  InputStreams streams(const SceneDesc& scene) const;
  // The workload's frame for `scene` (no palette without skinning) with `texture` as the
  // texture matrix (the stage-cost table varies both).
  FrameConstants frame(const SceneDesc& scene, const glm::mat4& texture) const;

  // The double reference of `scene` (precision ignored) with frame(texture); computed once per
  // distinct scene and texture matrix, and kept.
  const reference::OutputBuffers<double>& referenceOutputs(const SceneDesc& scene,
                                                           const glm::mat4& texture);
  // The blend condition of `scene`'s streams under its frame; computed once per scene, kept.
  BlendCondition blendCondition(const SceneDesc& scene);

 private:
  meshdata::Workload workload_;
  std::map<std::string, std::unique_ptr<reference::OutputBuffers<double>>> references_;
  std::map<std::string, BlendCondition> conditions_;
};

// Where a timed case's streams live.
enum class Placement {
  // One block per case, vertexpipe::MeshBuffers: 64-byte aligned, stream k at k * 320 bytes
  // into its page. What the library tells users to do, and the default of every table.
  kStaggered,
  // Each stream its own page-aligned allocation, so every stream starts at the same offset in
  // its page: how glibc places separately allocated streams of 128 KiB or more (each its own
  // mmap, at offset 16 there), made exact and independent of malloc's heuristics.
  kSeparate,
};
const char* placementName(Placement placement);  // "staggered", "separate"

// The streams one timed case runs on: the inputs `scene` reads, copied from the mesh, and zeroed
// outputs for every output it writes, placed as `placement` says.
class CaseStreams {
 public:
  // An empty string, or what failed.
  std::string create(const BenchMesh& mesh, const SceneDesc& scene, Placement placement);

  const InputStreams& in() const { return in_; }
  const OutputStreams& out() const { return out_; }
  // How many different offsets within a 4 KiB page the streams start at.
  size_t distinctPageOffsets() const;

 private:
  struct FreeDeleter {
    void operator()(void* p) const { std::free(p); }
  };
  MeshBuffers block_;                                         // kStaggered
  std::vector<std::unique_ptr<void, FreeDeleter>> separate_;  // kSeparate
  InputStreams in_;
  OutputStreams out_;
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

// The largest error a case may show, per measure (docs/benchmark.md).
struct Tolerance {
  double position_rel, angle, length, uv;
};

// A Plan kernel in precision mode `p`: float rounding through a dozen operations is about 1e-6,
// the root estimates of the fast mode about 1e-3; a kernel bug (a wrong lane, a swapped row, a
// missed tail) is orders of magnitude above these.
Tolerance kernelTolerance(Precision p);

// A plain float baseline (the float reference, the naive loop): IEEE float with no
// approximation, so its error is round-off alone, which the blend amplifies by the mesh's
// condition. It is held to kernelTolerance(kExact) or kRoundoffUnits float ulps (2^-24) times
// that condition, whichever is larger, at most kBaselineCeiling: a wrong row, lane or stage is
// off by far more than either.
inline constexpr double kRoundoffUnits = 32;
inline constexpr double kBaselineCeiling = 1e-3;
Tolerance baselineTolerance(const BlendCondition& condition);

// Accuracy of one run against the double reference, and whether it is within tolerance.
struct Accuracy {
  metrics::OutputErrors errors;
  bool passed = true;
  std::string failure;  // which output exceeded its tolerance, by how much
  // Summary figures (NaN where the scene has no such output).
  double position_rel = 0, normal_angle = 0, direction_angle = 0, uv = 0, texels_1024 = 0;
};

// Compares `count` vertices of `got` with the double reference and holds the maximum errors to
// `tol`, except the exact sphere map's texcoords, held at the 99.9th percentile: s = Rx / m
// amplifies any rounding without bound where the reflection approaches the forward axis
// (m -> 0).
Accuracy checkAccuracy(const SceneDesc& scene, const Tolerance& tol, const OutputStreams& got,
                       const reference::OutputBuffers<double>& ref, size_t count);

// An order-dependent checksum of every output value's bits: consumes the outputs and lets two
// runs be compared at a glance. Strided streams give the checksum of the same values packed.
uint64_t checksum(const OutputStreams& out, size_t count);

}  // namespace vertexpipe::bench
