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
  const Status s = plan.run(mesh.streams(scene), out->streams(), mesh.vertexCount());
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
  reference::run<double>(scene, prepared, mesh.streams(scene), 0, mesh.vertexCount(), ref.arrays());
  return ref;
}

double medianNsPerVertex(const SceneDesc& scene, const FrameConstants& frame,
                         const meshdata::MeshData& mesh, Isa isa, int samples,
                         double min_sample_seconds, std::string* error) {
  Plan plan;
  if (!createPlan(scene, frame, isa, &plan, error)) return -1.0;
  // Timed on streams placed as the library advises (one staggered block), not on the mesh's
  // separately allocated vectors, whose equal page offsets would slow large meshes down.
  MeshBuffers buffers;
  Status s = MeshBuffers::create(scene, mesh.vertexCount(), &buffers);
  if (s) s = buffers.copyInputs(mesh.streams(scene));
  Binding binding;
  if (s) s = plan.bind(buffers.inputs(), buffers.outputs(), mesh.vertexCount(), &binding);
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
