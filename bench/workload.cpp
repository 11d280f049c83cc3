// SPDX-License-Identifier: MIT
#include "workload.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>
#include <type_traits>

#include <glm/geometric.hpp>

namespace vertexpipe::bench {
namespace {

template <class T>
double streamBytes(const Stream<T>* streams, int count) {
  double bytes = 0;
  for (int c = 0; c < count; ++c)
    if (streams[c].data != nullptr) bytes += sizeof(T);
  return bytes;
}

// Calls f(from, to) for every input stream of `from`, `to` being the same stream of `to`.
template <class F>
void forEachInput(const InputStreams& from, WritableInputStreams& to, F&& f) {
  auto group = [&f](const auto* a, auto* b, int count) {
    for (int c = 0; c < count; ++c) f(a[c], b[c]);
  };
  group(from.position, to.position, 3);
  group(from.normal, to.normal, 3);
  group(from.texcoord, to.texcoord, 2);
  group(from.bone_index_u8, to.bone_index_u8, kMaxInfluences);
  group(from.bone_index_u16, to.bone_index_u16, kMaxInfluences);
  group(from.weight, to.weight, kMaxInfluences);
  group(from.tangent, to.tangent, 4);
}

// sum_j |w_j x_j| / |sum_j w_j x_j|; 1 where every term is zero.
template <class Vec>
double conditionOf(const Vec& sum, double sum_of_lengths) {
  if (sum_of_lengths == 0) return 1.0;
  const double length = glm::length(sum);
  return length > 0 ? sum_of_lengths / length : std::numeric_limits<double>::infinity();
}

void require(Accuracy* a, const char* what, double value, double limit) {
  if (value <= limit) return;  // NaN fails too
  a->passed = false;
  std::ostringstream s;
  s << (a->failure.empty() ? "" : "; ") << what << " " << value << " > " << limit;
  a->failure += s.str();
}

}  // namespace

BenchMesh::BenchMesh(meshdata::Workload workload) : workload_(std::move(workload)) {}

InputStreams BenchMesh::streams(const SceneDesc& scene) const {
  return workload_.mesh.streams(scene);
}

FrameConstants BenchMesh::frame(const SceneDesc& scene, const glm::mat4& texture) const {
  FrameConstants f = workload_.frame();
  if (scene.influences == 0) {
    f.bones = nullptr;
    f.bone_count = 0;
  }
  f.texture = texture;
  return f;
}

const reference::OutputBuffers<double>& BenchMesh::referenceOutputs(const SceneDesc& scene,
                                                                    const glm::mat4& texture) {
  std::unique_ptr<reference::OutputBuffers<double>>& slot = references_[sceneKey(scene, texture)];
  if (!slot) {
    slot = std::make_unique<reference::OutputBuffers<double>>();
    const size_t n = vertexCount();
    slot->allocate(scene, n);
    const reference::Frame<double> f =
        reference::prepareFrame<double>(scene, frame(scene, texture));
    reference::run<double>(scene, f, streams(scene), 0, n, slot->arrays());
  }
  return *slot;
}

BlendCondition BenchMesh::blendCondition(const SceneDesc& scene) {
  const std::string key = sceneKey(scene, glm::mat4(1.0f));
  const auto known = conditions_.find(key);
  if (known != conditions_.end()) return known->second;
  BlendCondition c;
  if (scene.influences > 0) {
    const reference::Frame<double> f =
        reference::prepareFrame<double>(scene, frame(scene, glm::mat4(1.0f)));
    const InputStreams in = streams(scene);
    const bool normals = reference::sceneNeedsNormal(scene);
    for (size_t v = 0; v < vertexCount(); ++v) {
      const reference::Influences<double> k =
          reference::readInfluences<double>(scene, in, v, f.skin.size());
      const glm::dvec4 p(in.position[0].data[v], in.position[1].data[v], in.position[2].data[v],
                         1.0);
      glm::dvec3 position(0.0), normal(0.0), n(0.0);
      if (normals) n = glm::dvec3(in.normal[0].data[v], in.normal[1].data[v], in.normal[2].data[v]);
      double position_terms = 0, normal_terms = 0;
      for (uint32_t j = 0; j < k.count; ++j) {
        const glm::dvec3 tp = k.weight[j] * glm::dvec3(f.skin[k.bone[j]] * p);
        position += tp;
        position_terms += glm::length(tp);
        if (normals) {
          const glm::dvec3 tn = k.weight[j] * (f.normal[k.bone[j]] * n);
          normal += tn;
          normal_terms += glm::length(tn);
        }
      }
      c.position = std::max(c.position, conditionOf(position, position_terms));
      if (normals) c.normal = std::max(c.normal, conditionOf(normal, normal_terms));
    }
  }
  conditions_[key] = c;
  return c;
}

const char* placementName(Placement placement) {
  return placement == Placement::kSeparate ? "separate" : "staggered";
}

std::string CaseStreams::create(const BenchMesh& mesh, const SceneDesc& scene,
                                Placement placement) {
  const size_t n = mesh.vertexCount();
  const InputStreams source = mesh.streams(scene);
  if (placement == Placement::kStaggered) {
    Status s = MeshBuffers::create(scene, n, &block_);
    if (s) s = block_.copyInputs(source);
    if (!s) return std::string("MeshBuffers: ") + s.field + ": " + s.message;
    in_ = block_.inputs();
    out_ = block_.outputs();
    return {};
  }
  // The same streams as the block holds, each in its own zeroed, page-aligned allocation.
  MeshBuffers shape;
  if (Status s = MeshBuffers::create(scene, 0, &shape); !s) {
    return std::string("MeshBuffers: ") + s.field + ": " + s.message;
  }
  auto allocate = [this, n](auto& stream) -> bool {
    if (stream.data == nullptr) return true;
    using Element = std::remove_reference_t<decltype(*stream.data)>;
    const size_t bytes = (std::max<size_t>(n * sizeof(Element), 1) + kStreamPageBytes - 1) /
                         kStreamPageBytes * kStreamPageBytes;
    void* p = std::aligned_alloc(kStreamPageBytes, bytes);
    if (p == nullptr) return false;
    std::memset(p, 0, bytes);
    separate_.emplace_back(p);
    stream = {static_cast<Element*>(p), n};
    return true;
  };
  WritableInputStreams to = shape.writableInputs();
  OutputStreams out = shape.outputs();
  std::string error;
  forEachInput(source, to, [&](const auto& from, auto& stream) {
    if (!error.empty() || stream.data == nullptr) return;
    if (from.data == nullptr || from.size < n) {
      error = "the mesh lacks a stream the scene reads";
    } else if (!allocate(stream)) {
      error = "out of memory for the separate streams";
    } else {
      std::memcpy(stream.data, from.data, n * sizeof(*from.data));
    }
  });
  bool ok = error.empty();
  for (auto* group : {out.position, out.normal})
    for (int c = 0; c < 3 && ok; ++c) ok = allocate(group[c]);
  for (auto* group : {out.clip, out.texcoord, out.tangent})
    for (int c = 0; c < 4 && ok; ++c) ok = allocate(group[c]);
  for (int c = 0; c < 3 && ok; ++c) ok = allocate(out.bitangent[c]);
  if (!error.empty()) return error;
  if (!ok) return "out of memory for the separate streams";
  in_ = readOnly(to);
  out_ = out;
  return {};
}

size_t CaseStreams::distinctPageOffsets() const {
  std::set<uintptr_t> offsets;
  auto add = [&offsets](const auto* streams, int count) {
    for (int c = 0; c < count; ++c)
      if (streams[c].data != nullptr)
        offsets.insert(reinterpret_cast<uintptr_t>(streams[c].data) % kStreamPageBytes);
  };
  add(in_.position, 3);
  add(in_.normal, 3);
  add(in_.texcoord, 2);
  add(in_.bone_index_u8, kMaxInfluences);
  add(in_.bone_index_u16, kMaxInfluences);
  add(in_.weight, kMaxInfluences);
  add(out_.position, 3);
  add(out_.clip, 4);
  add(out_.normal, 3);
  add(out_.texcoord, 4);
  add(in_.tangent, 4);
  add(out_.tangent, 4);
  add(out_.bitangent, 3);
  return offsets.size();
}

Tolerance kernelTolerance(Precision p) {
  switch (p) {
    case Precision::kFast:  // 12-bit (rsqrtps) or 14-bit (rsqrt14) estimates
      return {1e-5, 4e-3, 4e-3, 4e-3};
    case Precision::kRefined:
      return {1e-5, 2e-5, 2e-5, 2e-5};
    case Precision::kExact:
    case Precision::kDeterministic:
      return {1e-5, 1e-5, 1e-5, 1e-5};
  }
  return {1e-5, 1e-5, 1e-5, 1e-5};
}

Tolerance baselineTolerance(const BlendCondition& condition) {
  const Tolerance exact = kernelTolerance(Precision::kExact);
  // Directions and texcoords depend on the normal and, for a local viewer, on the position.
  const double direction = std::max(condition.position, condition.normal);
  auto bound = [](double floor, double amplification) {
    return std::min(kBaselineCeiling, std::max(floor, kRoundoffUnits * 0x1p-24 * amplification));
  };
  return {bound(exact.position_rel, condition.position), bound(exact.angle, direction),
          bound(exact.length, direction), bound(exact.uv, direction)};
}

std::string sceneKey(const SceneDesc& s, const glm::mat4& texture) {
  std::ostringstream k;
  k << s.influences << ',' << int(s.weight_mode) << ',' << int(s.index_type) << ',' << s.bone_count
    << ',' << int(s.normal_matrix) << ',' << s.normalize << ',' << int(s.texgen) << ','
    << int(s.viewer) << ',' << int(s.handedness) << ',' << s.texcoord_count << ',' << s.projected
    << ',' << s.divide_per_vertex << ',' << s.outputs;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) k << ',' << texture[c][r];
  return k.str();
}

double bytesPerVertex(const InputStreams& in, const OutputStreams& out) {
  return streamBytes(in.position, 3) + streamBytes(in.normal, 3) + streamBytes(in.texcoord, 2) +
         streamBytes(in.bone_index_u8, kMaxInfluences) +
         streamBytes(in.bone_index_u16, kMaxInfluences) + streamBytes(in.weight, kMaxInfluences) +
         streamBytes(out.position, 3) + streamBytes(out.clip, 4) + streamBytes(out.normal, 3) +
         streamBytes(out.texcoord, 4) + streamBytes(in.tangent, 4) + streamBytes(out.tangent, 4) +
         streamBytes(out.bitangent, 3);
}

double opsPerVertex(const SceneDesc& scene) {
  const double k = scene.influences;
  const bool normals = reference::sceneNeedsNormal(scene);
  const bool roots_refined = scene.precision == Precision::kRefined;
  // A unit-length scaling: dot product (3), root estimate or sqrt+divide (1), Newton step
  // for refined (4), the scale (3).
  const double normalize_ops = 7 + (roots_refined ? 4 : 0);
  double ops = 0;
  // Blending k 3x4 matrices is 12 operations per influence; the 3x4 transform is 9.
  ops += (k > 0 ? 12 * k : 0) + 9;
  if (scene.weight_mode == WeightMode::kImplicitLast && k > 0) ops += k - 1;
  if (normals) {
    ops += (k > 0 ? 9 * k : 0) + 9;  // blend k 3x3 normal matrices, then transform
    if (scene.normalize) ops += normalize_ops;
  }
  if ((scene.outputs & (kOutputTangent | kOutputBitangent)) != 0) {
    ops += 9;  // the tangent by the blended 3x3 (blended with the position's rows)
    if (scene.tangent_sign == TangentSign::kFlipWhenMirrored) ops += 9;  // det of that 3x3
    if (scene.orthogonalize_tangent) ops += 3 + 3 + 1 + 6;  // N.N, N.T, the divide, T - sN
    if (scene.normalize_tangent) ops += normalize_ops;
    if ((scene.outputs & kOutputBitangent) != 0) ops += 6 + 3;  // cross(N, T) * w
  }
  const bool local = scene.viewer == Viewer::kLocal;
  switch (scene.texgen) {
    case TexGen::kNone:
    case TexGen::kPassThrough:
    case TexGen::kCameraSpaceNormal:
    case TexGen::kCameraSpacePosition:
      break;
    case TexGen::kReflection:
      // Local: nrm(P_c), N.I (3), I - 2 (N.I) N (4). Orthogonal: -2 Nz (N) and 1 - 2 Nz^2 (5).
      ops += local ? normalize_ops + 7 : 5;
      break;
    case TexGen::kSphereMap:
      // The reflection, then m = 2 |(Rx, Ry, 1 -+ Rz)| (1 + 3 + 1), 1/m (1), s and t (2 each).
      ops += (local ? normalize_ops + 7 : 5) + 9;
      break;
  }
  if ((scene.outputs & kOutputTexcoord) != 0 && scene.texgen != TexGen::kNone) {
    ops += 3.0 * scene.texcoord_count;  // one row of the texture matrix per component
    if (scene.projected && scene.divide_per_vertex) ops += scene.texcoord_count - 1;
  }
  if ((scene.outputs & kOutputClip) != 0) ops += 12;
  return ops;
}

Accuracy checkAccuracy(const SceneDesc& scene, const Tolerance& tol, const OutputStreams& got,
                       const reference::OutputBuffers<double>& ref, size_t count) {
  Accuracy a;
  const bool direction = scene.texcoord_count >= 3 && (scene.texgen == TexGen::kReflection ||
                                                       scene.texgen == TexGen::kCameraSpaceNormal);
  a.errors = metrics::compareOutputs(scene, got, ref, count, direction);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  a.position_rel = a.normal_angle = a.direction_angle = a.uv = a.texels_1024 = nan;
  const metrics::OutputErrors& e = a.errors;
  if (e.has_position) {
    a.position_rel = e.position.relative.max;
    require(&a, "position rel", a.position_rel, tol.position_rel);
  }
  if (e.has_clip) require(&a, "clip rel", e.clip.relative.max, tol.position_rel);
  if (e.has_normal) {
    a.normal_angle = e.normal.angle.max;
    require(&a, "normal angle", a.normal_angle, tol.angle);
    if (scene.normalize) require(&a, "normal |len-1|", e.normal.length.max, tol.length);
  }
  if (e.has_texcoord) {
    a.uv = e.texcoord.uv.max;
    a.texels_1024 = e.texcoord.texels(metrics::kSmallMapTexels).max;
    const bool sphere = scene.texgen == TexGen::kSphereMap;
    require(&a, sphere ? "uv p99.9" : "uv", sphere ? e.texcoord.uv.p999 : a.uv, tol.uv);
  }
  if (e.has_texcoord_direction) {
    a.direction_angle = e.texcoord_direction.angle.max;
    require(&a, "reflection angle", a.direction_angle, tol.angle);
  }
  return a;
}

uint64_t checksum(const OutputStreams& out, size_t count) {
  uint64_t h = 0xcbf29ce484222325ull;
  auto mix = [&](const Stream<float>* s, int streams) {
    for (int c = 0; c < streams; ++c) {
      if (s[c].data == nullptr) continue;
      for (size_t i = 0; i < count; ++i) {
        uint32_t bits;
        std::memcpy(&bits, &s[c][i], sizeof bits);
        h = (h ^ bits) * 0x100000001b3ull;
      }
    }
  };
  mix(out.position, 3);
  mix(out.clip, 4);
  mix(out.normal, 3);
  mix(out.texcoord, 4);
  return h;
}

}  // namespace vertexpipe::bench
