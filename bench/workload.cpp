// SPDX-License-Identifier: MIT
#include "workload.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

namespace vertexpipe::bench {
namespace {

template <class T>
Stream<const T> alignedView(std::map<const void*, AlignedVector<unsigned char>>& copies,
                            Stream<const T> s) {
  if (s.data == nullptr) return s;
  auto it = copies.find(s.data);
  if (it == copies.end()) {
    AlignedVector<unsigned char> bytes(s.size * sizeof(T));
    std::memcpy(bytes.data(), s.data, bytes.size());
    it = copies.emplace(s.data, std::move(bytes)).first;
  }
  return {reinterpret_cast<const T*>(it->second.data()), s.size};
}

template <class T>
double streamBytes(const Stream<T>* streams, int count) {
  double bytes = 0;
  for (int c = 0; c < count; ++c)
    if (streams[c].data != nullptr) bytes += sizeof(T);
  return bytes;
}

struct Tolerance {
  double position_rel, angle, length, uv;
};

// Float rounding through a dozen operations is about 1e-6; a kernel bug (a wrong lane, a
// swapped row, a missed tail) is orders of magnitude above these.
Tolerance toleranceFor(Precision p) {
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
  InputStreams in = workload_.mesh.streams(scene);
  for (auto& s : in.position) s = alignedView(copies_, s);
  for (auto& s : in.normal) s = alignedView(copies_, s);
  for (auto& s : in.texcoord) s = alignedView(copies_, s);
  for (auto& s : in.bone_index_u8) s = alignedView(copies_, s);
  for (auto& s : in.bone_index_u16) s = alignedView(copies_, s);
  for (auto& s : in.weight) s = alignedView(copies_, s);
  return in;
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
         streamBytes(in.bone_index_u8, 4) + streamBytes(in.bone_index_u16, 4) +
         streamBytes(in.weight, 4) + streamBytes(out.position, 3) + streamBytes(out.clip, 4) +
         streamBytes(out.normal, 3) + streamBytes(out.texcoord, 4);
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

Accuracy checkAccuracy(const SceneDesc& scene, Precision precision, const OutputStreams& got,
                       const reference::OutputBuffers<double>& ref, size_t count) {
  Accuracy a;
  const bool direction = scene.texcoord_count >= 3 && (scene.texgen == TexGen::kReflection ||
                                                       scene.texgen == TexGen::kCameraSpaceNormal);
  a.errors = metrics::compareOutputs(scene, got, ref, count, direction);
  const Tolerance tol = toleranceFor(precision);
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
        std::memcpy(&bits, &s[c].data[i], sizeof bits);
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
