// SPDX-License-Identifier: MIT
#include "measure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>

#include "vertexpipe/mesh_buffers.h"

namespace vertexpipe::accuracy_tool {
namespace {

bool createPlan(const SceneDesc& scene, const FrameConstants& frame, Isa isa, Plan* plan,
                std::string* error) {
  PlanOptions options;
  options.isa = isa;
  options.honour_environment = false;
  Status s = Plan::create(scene, options, plan);
  if (s) s = plan->setFrame(frame);
  if (!s) {
    *error = std::string(isaName(isa)) + " " + precisionName(scene.precision) + ": " + s.field +
             ": " + s.message;
    return false;
  }
  return true;
}

// The calling thread's CPU time: the time other processes take the core away does not count,
// so a loaded machine (a shared build box) still gives usable relative speeds.
double threadSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The mesh's input streams for `scene`, with its (dense) morph targets where the scene has them:
// MeshData::streams() leaves the targets out, so they are pointed at here, per requiredStreams.
struct MeshInputs {
  std::vector<MorphTarget> targets;
  InputStreams in;

  MeshInputs(const SceneDesc& scene, const meshdata::MeshData& mesh) : in(mesh.streams(scene)) {
    if (scene.morph.targets == 0) return;
    const StreamSet::Inputs need = requiredStreams(scene).in;
    targets.resize(mesh.morph_targets.size());
    for (size_t k = 0; k < targets.size(); ++k) {
      const meshdata::MeshData::MorphTarget& from = mesh.morph_targets[k];
      for (int c = 0; c < 3; ++c) {
        if (need.morph_position[c])
          targets[k].position[c] = {from.position[c].data(), from.position[c].size()};
        if (need.morph_normal[c])
          targets[k].normal[c] = {from.normal[c].data(), from.normal[c].size()};
        if (need.morph_tangent[c])
          targets[k].tangent[c] = {from.tangent[c].data(), from.tangent[c].size()};
      }
    }
    in.morph_targets = targets.data();
    in.morph_target_count = targets.size();
  }
  MeshInputs(const MeshInputs&) = delete;
  MeshInputs& operator=(const MeshInputs&) = delete;
};

}  // namespace

std::vector<Isa> supportedIsas() {
  std::vector<Isa> isas;
  for (Isa isa : {Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512})
    if (isaSupported(isa)) isas.push_back(isa);
  return isas;
}

const std::vector<Precision>& allPrecisions() {
  static const std::vector<Precision> kAll = {Precision::kFast, Precision::kRefined,
                                              Precision::kExact, Precision::kDeterministic};
  return kAll;
}

bool runPlan(const SceneDesc& scene, const FrameConstants& frame, const meshdata::MeshData& mesh,
             Isa isa, meshdata::OutputData* out, std::string* error) {
  Plan plan;
  if (!createPlan(scene, frame, isa, &plan, error)) return false;
  out->allocate(scene, mesh.vertexCount());
  const MeshInputs inputs(scene, mesh);
  const Status s = plan.run(inputs.in, out->streams(), mesh.vertexCount());
  if (!s) {
    *error = std::string(isaName(isa)) + ": run: " + s.field + ": " + s.message;
    return false;
  }
  return true;
}

reference::OutputBuffers<double> runReference(const SceneDesc& scene, const FrameConstants& frame,
                                              const meshdata::MeshData& mesh) {
  reference::OutputBuffers<double> ref;
  ref.allocate(scene, mesh.vertexCount());
  const reference::Frame<double> prepared = reference::prepareFrame<double>(scene, frame);
  const MeshInputs inputs(scene, mesh);
  reference::run<double>(scene, prepared, inputs.in, 0, mesh.vertexCount(), ref.arrays());
  return ref;
}

double medianNsPerVertex(const SceneDesc& scene, const FrameConstants& frame,
                         const meshdata::MeshData& mesh, Isa isa, int samples,
                         double min_sample_seconds, std::string* error) {
  Plan plan;
  if (!createPlan(scene, frame, isa, &plan, error)) return -1.0;
  // Timed on streams placed as the library advises (one staggered block), not on the mesh's
  // separately allocated vectors, whose equal page offsets would slow large meshes down.
  // MeshBuffers holds no morph targets: they stay in the mesh's arrays.
  const MeshInputs mesh_inputs(scene, mesh);
  MeshBuffers buffers;
  Status s = MeshBuffers::create(scene, mesh.vertexCount(), &buffers);
  if (s) s = buffers.copyInputs(mesh_inputs.in);
  InputStreams in = buffers.inputs();
  in.morph_targets = mesh_inputs.in.morph_targets;
  in.morph_target_count = mesh_inputs.in.morph_target_count;
  Binding binding;
  if (s) s = plan.bind(in, buffers.outputs(), mesh.vertexCount(), &binding);
  if (!s) {
    *error = std::string("streams: ") + s.field + ": " + s.message;
    return -1.0;
  }
  const size_t n = mesh.vertexCount();
  // Warm-up: caches, page faults of the outputs, frequency ramp.
  for (int i = 0; i < 3; ++i) s = plan.run(binding, 0, n);
  if (!s) {
    *error = std::string("run: ") + s.field + ": " + s.message;
    return -1.0;
  }
  std::vector<double> ns_per_vertex;
  for (int sample = 0; sample < samples; ++sample) {
    size_t runs = 0;
    const double start = threadSeconds();
    double elapsed = 0.0;
    do {
      (void)plan.run(binding, 0, n);
      ++runs;
      elapsed = threadSeconds() - start;
    } while (elapsed < min_sample_seconds);
    ns_per_vertex.push_back(elapsed * 1e9 / static_cast<double>(runs * n));
  }
  std::nth_element(ns_per_vertex.begin(), ns_per_vertex.begin() + samples / 2, ns_per_vertex.end());
  return ns_per_vertex[static_cast<size_t>(samples / 2)];
}

std::string formatError(double value, size_t non_finite) {
  if (non_finite > 0) return "inf (" + std::to_string(non_finite) + ")";
  if (value == 0.0) return "0";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2g", value);
  return buffer;
}

std::string formatMax(const metrics::ErrorStats& s) { return formatError(s.max, s.non_finite); }

std::string formatP999(const metrics::ErrorStats& s) {
  return std::isinf(s.p999) ? "inf" : formatError(s.p999);
}

std::string formatFixed(double value, int decimals) {
  if (value < 0.0) return "n/a";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string MarkdownTable::str() const {
  std::string s;
  auto line = [&s](const std::vector<std::string>& cells) {
    s += "|";
    for (const std::string& c : cells) s += " " + c + " |";
    s += "\n";
  };
  line(header_);
  s += "|";
  for (size_t i = 0; i < header_.size(); ++i) s += "---|";
  s += "\n";
  for (const auto& row : rows_) line(row);
  return s;
}

std::string machineLine() {
  std::string cpu = "unknown CPU";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string l; std::getline(cpuinfo, l);) {
    if (l.rfind("model name", 0) == 0) {
      const size_t colon = l.find(':');
      if (colon != std::string::npos) cpu = l.substr(colon + 2);
      break;
    }
  }
  std::string isas;
  for (Isa isa : supportedIsas()) isas += std::string(isas.empty() ? "" : ", ") + isaName(isa);
#if defined(__clang__)
  const std::string compiler = std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  const std::string compiler = std::string("GCC ") + __VERSION__;
#else
  const std::string compiler = "unknown compiler";
#endif
  return cpu + "; ISAs: " + isas + "; " + compiler;
}

}  // namespace vertexpipe::accuracy_tool
