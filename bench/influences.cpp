// SPDX-License-Identifier: MIT
#include "influences.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "meshdata.h"
#include "rounds.h"
#include "vertexpipe/mesh_buffers.h"
#include "workload.h"

namespace vertexpipe::bench {
namespace {

// One plan (or one plan per range) over its own buffers, and its times.
struct Contender {
  std::string label;
  Timed timed;
  MeshBuffers buffers;
  std::deque<Plan> plans;
  Pose pose;
  std::vector<Binding> bindings;
  std::vector<size_t> first, count;  // the range each binding runs
  bool sorted = false;               // runs the mesh reordered by sortByInfluenceCount
  std::string check;                 // why its output is wrong, or empty
  Status status;
  uint64_t checksum = 0;
};

std::string statusText(const Status& s) {
  return std::string(errorCodeName(s.code)) + " " + s.field + ": " + s.message;
}

// The scene variants of both tables, from the workload's full pipeline.
struct Variant {
  const char* label;
  SceneDesc scene;
  glm::mat4 texture;
};
std::vector<Variant> variants(const meshdata::Workload& w, bool all) {
  std::vector<Variant> v;
  SceneDesc positions = w.scene;
  positions.outputs = kOutputPosition;
  positions.texgen = TexGen::kNone;
  positions.normalize = false;
  if (all) v.push_back({"positions only", positions, glm::mat4(1.0f)});
  SceneDesc bone = positions;
  bone.outputs = kOutputPosition | kOutputNormal;
  bone.normal_matrix = NormalMatrixMode::kBoneMatrix;
  v.push_back({"positions + bone-matrix normals", bone, glm::mat4(1.0f)});
  if (all) {
    SceneDesc inverse = bone;
    inverse.normal_matrix = NormalMatrixMode::kInverseTranspose;
    v.push_back({"positions + inverse-transpose normals", inverse, glm::mat4(1.0f)});
  }
  v.push_back({"full pipeline", w.scene, w.texture});
  return v;
}

// Sets up `c` to run `scene` over a copy of `source`'s streams: one plan over the whole mesh,
// or with `ranges` one plan per count, each over its range (the streams past its count empty).
void setUp(Contender& c, SceneDesc scene, BenchMesh& source, const glm::mat4& texture, Isa isa,
           const InfluenceRanges* ranges) {
  const size_t n = source.vertexCount();
  scene.precision = Precision::kRefined;
  if (Status s = MeshBuffers::create(scene, n, &c.buffers); !s) return void(c.status = s);
  if (Status s = c.buffers.copyInputs(source.streams(scene)); !s) return void(c.status = s);
  PlanOptions options;
  options.isa = isa;
  for (uint32_t k = 1; k <= scene.influences; ++k) {
    if (ranges != nullptr ? ranges->count[k] == 0 : k != scene.influences) continue;
    SceneDesc range_scene = scene;
    range_scene.influences = k;
    Plan& plan = c.plans.emplace_back();
    if (Status s = Plan::create(range_scene, options, &plan); !s) return void(c.status = s);
    if (!c.pose.ready()) {
      if (Status s = plan.prepare(source.frame(range_scene, texture), &c.pose); !s) {
        return void(c.status = s);
      }
    }
    InputStreams in = c.buffers.inputs();
    for (uint32_t j = k; j < kMaxInfluences; ++j) {
      in.bone_index_u8[j] = {};
      in.bone_index_u16[j] = {};
      in.weight[j] = {};
    }
    Binding& b = c.bindings.emplace_back();
    if (Status s = plan.bind(in, c.buffers.outputs(), n, &b); !s) return void(c.status = s);
    c.first.push_back(ranges != nullptr ? ranges->first[k] : 0);
    c.count.push_back(ranges != nullptr ? ranges->count[k] : n);
  }
  c.timed.run = [&c] {
    for (size_t i = 0; i < c.bindings.size(); ++i) {
      const Status s = c.plans[i].run(c.pose, c.bindings[i], c.first[i], c.count[i]);
      if (!s && c.status) c.status = s;
    }
    clobberMemory(c.buffers.outputs().position[0].data);
  };
}

// Whether vertex order[i] of `whole` and vertex i of `sorted` have the same bits in every output.
std::string bitDifference(OutputStreams whole, OutputStreams sorted,
                          const std::vector<uint32_t>* order, size_t n) {
  size_t differing = 0;
  auto compare = [&](const Stream<float>* a, const Stream<float>* b, int components) {
    for (int c = 0; c < components; ++c) {
      if (a[c].data == nullptr) continue;
      for (size_t i = 0; i < n; ++i) {
        const size_t v = order != nullptr ? (*order)[i] : i;
        differing += std::memcmp(&a[c][v], &b[c][i], sizeof(float)) != 0 ? 1 : 0;
      }
    }
  };
  compare(whole.position, sorted.position, 3);
  compare(whole.clip, sorted.clip, 4);
  compare(whole.normal, sorted.normal, 3);
  compare(whole.texcoord, sorted.texcoord, 4);
  return differing == 0 ? "" : std::to_string(differing) + " values differ";
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char s[32];
  std::snprintf(s, sizeof s, "%.*f", decimals, v);
  return s;
}

// The influence counts a vertex of the varying mesh uses, in percent of the vertices: most use
// four or fewer, as in glTF characters that store JOINTS_1 for a few regions.
constexpr int kCountPercent[kMaxInfluences + 1] = {0, 10, 20, 20, 25, 10, 7, 4, 4};

// `base` with each vertex's weights past its drawn count set to zero and the rest rescaled to
// sum to one. `run_length` 1: counts drawn per vertex; larger: one count per run of vertices.
meshdata::Workload varyingWorkload(meshdata::Workload base, size_t run_length) {
  meshdata::Rng rng(0x7661727969);
  meshdata::MeshData& m = base.mesh;
  uint32_t used = 1;
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    if (v % run_length == 0) {
      int draw = static_cast<int>(rng.below(100));
      used = 1;
      while (draw >= kCountPercent[used]) draw -= kCountPercent[used++];
    }
    float sum = 0.0f;
    for (uint32_t j = 0; j < used; ++j) sum += m.weight[j][v];
    for (uint32_t j = 0; j < kMaxInfluences; ++j)
      m.weight[j][v] = j < used ? m.weight[j][v] / sum : 0.0f;
  }
  base.name =
      run_length == 1 ? "counts per vertex" : "counts per run of " + std::to_string(run_length);
  return base;
}

meshdata::Workload reorderedWorkload(const meshdata::Workload& w,
                                     const std::vector<uint32_t>& order) {
  meshdata::Workload sorted = w;
  auto permute = [&](const auto& from, auto& to) {
    if (from.empty()) return;
    for (size_t i = 0; i < order.size(); ++i) to[i] = from[order[i]];
  };
  for (int c = 0; c < 3; ++c) permute(w.mesh.position[c], sorted.mesh.position[c]);
  for (int c = 0; c < 3; ++c) permute(w.mesh.normal[c], sorted.mesh.normal[c]);
  for (int c = 0; c < 2; ++c) permute(w.mesh.texcoord[c], sorted.mesh.texcoord[c]);
  for (uint32_t j = 0; j < kMaxInfluences; ++j) {
    permute(w.mesh.index_u8[j], sorted.mesh.index_u8[j]);
    permute(w.mesh.index_u16[j], sorted.mesh.index_u16[j]);
    permute(w.mesh.weight[j], sorted.mesh.weight[j]);
  }
  return sorted;
}

class InfluencesRun {
 public:
  InfluencesRun(const Context& context, const InfluencesOptions& options)
      : context_(context), options_(options) {}

  // Times `cs` in rounds and prints them, each contender's ratio to the first (its time over the
  // first's: > 1 is slower).
  void timeAndPrint(const std::string& title, std::deque<Contender>& cs, Isa isa, size_t n) {
    std::vector<Timed*> timed;
    for (Contender& c : cs) {
      if (!c.status) c.check = "setup: " + statusText(c.status);
      if (c.check.empty()) timed.push_back(&c.timed);
    }
    const size_t rounds = runRounds(timed, context_.clock, options_.budget, false);
    std::printf("\n%s: %s refined, %zu vertices, %u bones, %zu rounds\n", title.c_str(),
                isaName(isa), n, options_.bones, rounds);
    std::printf("  %-58s %9s %9s  %-22s %s\n", "contender", "ns/vert", "Mvert/s",
                "time / first [q1, q3]", "check");
    for (Contender& c : cs) {
      const double s = c.timed.seconds.empty() ? NAN : quantile(c.timed.seconds, 0.5);
      const RatioStats r = roundRatio(c.timed, cs.front().timed);  // first's time over c's
      const std::string ratio =
          std::isfinite(r.median)
              ? fixed(1 / r.median, 3) + " [" + fixed(1 / r.q3, 3) + ", " + fixed(1 / r.q1, 3) + "]"
              : "-";
      std::printf("  %-58s %9s %9s  %-22s %s\n", c.label.c_str(),
                  fixed(s * 1e9 / static_cast<double>(n), 3).c_str(),
                  fixed(static_cast<double>(n) / s * 1e-6, 1).c_str(), ratio.c_str(),
                  c.check.empty() ? "ok" : c.check.c_str());
      CaseResult result;
      result.spec.section = "influences";
      result.spec.group = "influences:" + title;
      result.spec.label = c.label;
      result.spec.isa = isa;
      result.workload = title;
      result.isa = isaName(isa);
      result.precision = precisionName(Precision::kRefined);
      result.vertices = n;
      result.ran = true;
      result.ns_per_vertex = s * 1e9 / static_cast<double>(n);
      result.mvps = static_cast<double>(n) / s * 1e-6;
      result.accuracy.passed = c.check.empty();
      result.accuracy.failure = c.check;
      result.checksum = c.checksum;
      results_.push_back(result);
    }
    std::fflush(stdout);
  }

  // Table 1: the same mesh with four and with eight influences.
  void fourAgainstEight(Isa isa) {
    BenchMesh mesh(meshdata::skinnedScene(options_.vertices, options_.bones, kMaxInfluences));
    const size_t n = mesh.vertexCount();
    for (const Variant& v : variants(mesh.workload(), true)) {
      std::deque<Contender> cs(2);
      for (size_t i = 0; i < 2; ++i) {
        SceneDesc scene = v.scene;
        scene.influences = i == 0 ? 4 : kMaxInfluences;
        cs[i].label = std::to_string(scene.influences) + " influences";
        setUp(cs[i], scene, mesh, v.texture, isa, nullptr);
        check(cs[i], scene, mesh, v.texture);
      }
      timeAndPrint(std::string("eight against four influences, ") + v.label, cs, isa, n);
    }
  }

  // Table 2: a mesh whose vertices use 1..8 influences, whole and by range.
  void varyingCounts(Isa isa) {
    const meshdata::Workload base =
        meshdata::skinnedScene(options_.vertices, options_.bones, kMaxInfluences);
    for (size_t run_length : {size_t{1}, size_t{64}}) {
      BenchMesh mesh(varyingWorkload(base, run_length));
      const size_t n = mesh.vertexCount();
      SceneDesc scene8 = mesh.workload().scene;
      std::vector<uint32_t> order(n);
      InfluenceRanges ranges;
      if (!sortByInfluenceCount(scene8, mesh.streams(scene8), n, order.data(), &ranges)) return;
      BenchMesh sorted(reorderedWorkload(mesh.workload(), order));
      for (const Variant& v : variants(mesh.workload(), false)) {
        std::deque<Contender> cs(2);
        cs[0].label = "one 8-influence plan over every vertex";
        setUp(cs[0], v.scene, mesh, v.texture, isa, nullptr);
        cs[1].label = "sorted into ranges of one count, a plan per count";
        setUp(cs[1], v.scene, sorted, v.texture, isa, &ranges);
        cs[1].sorted = true;
        check(cs[0], v.scene, mesh, v.texture);
        for (size_t i = 1; i < cs.size(); ++i) {
          if (!cs[0].check.empty() || !cs[i].check.empty() || !cs[i].status) continue;
          cs[i].timed.run();
          const std::string d = bitDifference(cs[0].buffers.outputs(), cs[i].buffers.outputs(),
                                              cs[i].sorted ? &order : nullptr, n);
          if (!d.empty()) cs[i].check = "against the 8-influence run: " + d;
        }
        timeAndPrint(std::string("varying counts (") + mesh.name() + "), " + v.label, cs, isa, n);
      }
    }
  }

  std::vector<CaseResult> results() && { return std::move(results_); }

 private:
  // One run of `c` against the double reference of its own scene.
  void check(Contender& c, SceneDesc scene, BenchMesh& mesh, const glm::mat4& texture) {
    if (!c.check.empty() || !c.status) return;
    scene.precision = Precision::kRefined;
    c.timed.run();
    if (!c.status) {
      c.check = "run: " + statusText(c.status);
    } else {
      const Accuracy a = checkAccuracy(scene, kernelTolerance(scene.precision), c.buffers.outputs(),
                                       mesh.referenceOutputs(scene, texture), mesh.vertexCount());
      if (!a.passed) c.check = "against the double reference: " + a.failure;
      c.checksum = checksum(c.buffers.outputs(), mesh.vertexCount());
    }
  }

  const Context& context_;
  InfluencesOptions options_;
  std::vector<CaseResult> results_;
};

}  // namespace

std::vector<CaseResult> runInfluencesSection(const Context& context,
                                             const InfluencesOptions& options) {
  InfluencesRun run(context, options);
  for (Isa isa : options.isas) {
    run.fourAgainstEight(isa);
    run.varyingCounts(isa);
  }
  return std::move(run).results();
}

}  // namespace vertexpipe::bench
