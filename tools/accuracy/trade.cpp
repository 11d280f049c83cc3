// SPDX-License-Identifier: MIT
#include "trade.h"

#include <algorithm>
#include <cmath>

namespace vertexpipe::accuracy_tool {
namespace {

glm::vec3 randomUnit(meshdata::Rng& rng) {
  for (;;) {
    const glm::vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const float d = v.x * v.x + v.y * v.y + v.z * v.z;
    if (d > 1e-4f && d <= 1.0f) return v / std::sqrt(d);
  }
}

constexpr uint32_t kTangentFrame = kOutputTangent | kOutputBitangent;

// The workload's scene with every output the tables measure (the tangent frame only where the
// workload has one).
SceneDesc measuredScene(const SceneDesc& scene) {
  SceneDesc s = scene;
  s.outputs = kOutputPosition | kOutputNormal | kOutputTexcoord | (scene.outputs & kTangentFrame);
  return s;
}

// The reflection vector itself: the same viewer, through an identity texture matrix (no
// tangents, so no tangent deltas either).
SceneDesc reflectionScene(const SceneDesc& scene) {
  SceneDesc s = scene;
  s.texgen = TexGen::kReflection;
  s.texcoord_count = 3;
  s.projected = false;
  s.outputs = kOutputTexcoord;
  s.morph.tangents = false;
  s.morph.renormalize = s.morph.renormalize && s.morph.normals;
  return s;
}

}  // namespace

meshdata::Workload sweepWorkload(size_t vertices, uint64_t seed) {
  meshdata::Workload w;
  w.name = "random normals and view directions";
  meshdata::Rng rng(seed);
  for (size_t i = 0; i < vertices; ++i) {
    const glm::vec3 p = randomUnit(rng) * std::pow(10.0f, rng.uniform(-1.0f, 2.0f));
    const glm::vec3 n = randomUnit(rng);
    for (int c = 0; c < 3; ++c) {
      w.mesh.position[c].push_back(p[c]);
      w.mesh.normal[c].push_back(n[c]);
    }
  }
  w.mesh.name = "sweep";
  w.scene.normalize = true;
  w.scene.texgen = TexGen::kSphereMap;
  w.scene.viewer = Viewer::kLocal;
  w.scene.handedness = Handedness::kLeft;
  w.scene.texcoord_count = 2;
  w.scene.outputs = kOutputPosition | kOutputTexcoord;
  return w;
}

meshdata::Workload morphTangentWorkload(size_t vertices, uint64_t seed) {
  meshdata::Workload w = meshdata::skinnedScene(vertices);
  w.name = "skinned synthetic, 8 morph targets with tangent deltas";
  w.mesh.name = "skinned-morph-tangent";
  meshdata::Rng rng(seed);
  constexpr float kWeights[] = {0.7f, -0.3f, 0.25f, 1.2f, 0.0f, 0.5f, -0.8f, 0.1f};
  const size_t n = w.mesh.vertexCount();
  for (float weight : kWeights) {
    meshdata::MeshData::MorphTarget t;
    for (int c = 0; c < 3; ++c) {
      for (size_t i = 0; i < n; ++i) {
        t.position[c].push_back(rng.uniform(-0.05f, 0.05f));
        t.normal[c].push_back(rng.uniform(-0.1f, 0.1f));
        t.tangent[c].push_back(rng.uniform(-0.1f, 0.1f));
      }
    }
    w.mesh.morph_targets.push_back(std::move(t));
    w.mesh.morph_weights.push_back(weight);
  }
  w.scene.outputs |= kOutputNormal | kTangentFrame;
  w.scene.morph.targets = static_cast<uint32_t>(std::size(kWeights));
  w.scene.morph.normals = true;
  w.scene.morph.tangents = true;
  return w;
}

FrameConstants workloadFrame(const meshdata::Workload& w) {
  FrameConstants frame = w.frame();
  if (!w.mesh.morph_weights.empty()) {
    frame.morph_weights = w.mesh.morph_weights.data();
    frame.morph_weight_count = w.mesh.morph_weights.size();
  }
  return frame;
}

bool measureTrade(const meshdata::Workload& w, const TimingOptions& timing,
                  std::vector<TradeRow>* rows, std::string* error) {
  const FrameConstants frame = workloadFrame(w);
  const SceneDesc measured = measuredScene(w.scene);
  FrameConstants reflection_frame = frame;
  reflection_frame.texture = glm::mat4(1.0f);
  const SceneDesc reflection = reflectionScene(w.scene);
  // The reference ignores the precision mode: one run serves every row.
  const reference::OutputBuffers<double> ref = runReference(measured, frame, w.mesh);
  const reference::OutputBuffers<double> ref_r = runReference(reflection, reflection_frame, w.mesh);
  const size_t n = w.mesh.vertexCount();
  for (Isa isa : supportedIsas()) {
    for (Precision p : allPrecisions()) {
      TradeRow row{isa, p, -1.0, {}, {}};
      SceneDesc s = measured;
      s.precision = p;
      meshdata::OutputData out;
      if (!runPlan(s, frame, w.mesh, isa, &out, error)) return false;
      row.outputs = metrics::compareOutputs(s, out.streams(), ref, n);
      SceneDesc sr = reflection;
      sr.precision = p;
      if (!runPlan(sr, reflection_frame, w.mesh, isa, &out, error)) return false;
      row.reflection =
          metrics::compareOutputs(sr, out.streams(), ref_r, n, true).texcoord_direction;
      SceneDesc timed = w.scene;
      timed.precision = p;
      row.ns_per_vertex = medianNsPerVertex(timed, frame, w.mesh, isa, timing.samples,
                                            timing.min_sample_seconds, error);
      if (row.ns_per_vertex < 0.0) return false;
      rows->push_back(row);
    }
  }
  return true;
}

std::string tradeTable(const std::vector<TradeRow>& rows) {
  MarkdownTable t({"ISA", "mode", "ns/vertex", "position rel. max", "p99.9", "position ulps max",
                   "normal angle max (rad)", "p99.9", "normal \\|len-1\\| max", "p99.9",
                   "R angle max (rad)", "\\|R\\|-1 max", "texels@1024 max", "p99.9",
                   "texels@2048 max", "uv ulps max"});
  for (const TradeRow& r : rows) {
    const metrics::OutputErrors& o = r.outputs;
    const metrics::ErrorStats t1024 = o.texcoord.texels(metrics::kSmallMapTexels);
    const metrics::ErrorStats t2048 = o.texcoord.texels(metrics::kLargeMapTexels);
    t.addRow({isaName(r.isa), precisionName(r.precision), formatFixed(r.ns_per_vertex, 2),
              formatMax(o.position.relative), formatP999(o.position.relative),
              formatMax(o.position.ulps), formatMax(o.normal.angle), formatP999(o.normal.angle),
              formatMax(o.normal.length), formatP999(o.normal.length),
              formatMax(r.reflection.angle), formatMax(r.reflection.length), formatMax(t1024),
              formatP999(t1024), formatMax(t2048), formatMax(o.texcoord.ulps)});
  }
  return t.str();
}

std::string tangentTable(const std::vector<TradeRow>& rows) {
  MarkdownTable t({"ISA", "mode", "ns/vertex", "position rel. max", "normal angle max (rad)",
                   "tangent angle max (rad)", "p99.9", "tangent \\|len-1\\| max", "p99.9",
                   "w mismatches", "bitangent angle max (rad)", "bitangent \\|len-1\\| max"});
  for (const TradeRow& r : rows) {
    const metrics::OutputErrors& o = r.outputs;
    t.addRow({isaName(r.isa), precisionName(r.precision), formatFixed(r.ns_per_vertex, 2),
              formatMax(o.position.relative), formatMax(o.normal.angle), formatMax(o.tangent.angle),
              formatP999(o.tangent.angle), formatMax(o.tangent.length),
              formatP999(o.tangent.length), std::to_string(o.tangent_w_mismatches),
              formatMax(o.bitangent.angle), formatMax(o.bitangent.length)});
  }
  return t.str();
}

std::string tradeSummaryTable(const std::vector<std::vector<TradeRow>>& workloads,
                              const std::vector<TradeRow>& speed_workload_rows) {
  const std::vector<Isa> isas = supportedIsas();
  MarkdownTable t({"mode", "worst texels@1024", "worst p99.9 texels@1024", "worst texels@2048",
                   "worst normal \\|len-1\\|", "worst R angle (rad)",
                   "ns/vertex skinned (" + std::string(isaName(isas.back())) + ")",
                   "ns/vertex skinned (scalar)"});
  for (Precision p : allPrecisions()) {
    metrics::ErrorStats texels, normal_length, reflection_angle;
    for (const auto& rows : workloads)
      for (const TradeRow& r : rows) {
        if (r.precision != p) continue;
        texels = metrics::ErrorStats::merge(texels, r.outputs.texcoord.uv);
        normal_length = metrics::ErrorStats::merge(normal_length, r.outputs.normal.length);
        reflection_angle = metrics::ErrorStats::merge(reflection_angle, r.reflection.angle);
      }
    double best_ns = -1.0, scalar_ns = -1.0;
    for (const TradeRow& r : speed_workload_rows) {
      if (r.precision != p) continue;
      if (r.isa == isas.back()) best_ns = r.ns_per_vertex;
      if (r.isa == Isa::kScalar) scalar_ns = r.ns_per_vertex;
    }
    const metrics::ErrorStats t1024 = texels.scaled(metrics::kSmallMapTexels);
    t.addRow({precisionName(p), formatMax(t1024), formatP999(t1024),
              formatMax(texels.scaled(metrics::kLargeMapTexels)), formatMax(normal_length),
              formatMax(reflection_angle), formatFixed(best_ns, 2), formatFixed(scalar_ns, 2)});
  }
  return t.str();
}

}  // namespace vertexpipe::accuracy_tool
