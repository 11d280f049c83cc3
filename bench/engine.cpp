// SPDX-License-Identifier: MIT
#include "engine.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>

#include <glm/ext/matrix_transform.hpp>

#include "aligned.h"
#include "meshdata.h"
#include "pool.h"
#include "rounds.h"
#include "workload.h"

namespace vertexpipe::bench {
namespace {

constexpr size_t kThreads = 2;             // case 3: two threads against one
constexpr uint32_t kPoison = 0x7fc0deadu;  // a NaN no run writes: shows outputs left unwritten

// Calls f(from, to) for every input stream of `from`, `to` being the same stream of `to`: the
// floats first, in InputStreams order, then the bone indices, so that a vertex laid out in this
// order has every member at a multiple of its own size.
template <class F>
void forEachInput(const InputStreams& from, InputStreams& to, F&& f) {
  auto group = [&f](const auto* a, auto* b, int count) {
    for (int c = 0; c < count; ++c) f(a[c], b[c]);
  };
  group(from.position, to.position, 3);
  group(from.normal, to.normal, 3);
  group(from.texcoord, to.texcoord, 2);
  group(from.weight, to.weight, kMaxInfluences);
  group(from.bone_index_u16, to.bone_index_u16, kMaxInfluences);
  group(from.bone_index_u8, to.bone_index_u8, kMaxInfluences);
}

// Calls f(name, component, a_stream, b_stream) for every output stream, in OutputStreams order.
template <class A, class B, class F>
void forEachOutput(A& a, B& b, F&& f) {
  auto group = [&f](const char* name, auto* x, auto* y, int count) {
    for (int c = 0; c < count; ++c) f(name, c, x[c], y[c]);
  };
  group("position", a.position, b.position, 3);
  group("clip", a.clip, b.clip, 4);
  group("normal", a.normal, b.normal, 3);
  group("texcoord", a.texcoord, b.texcoord, 4);
}

// The vertices of a mesh as an engine's vertex buffer holds them: the same values as `packed`,
// every stream a member of one interleaved vertex (forEachInput's order), the stride padded to
// a multiple of 4 bytes (a stride must be a multiple of every element's size).
class InterleavedInputs {
 public:
  InterleavedInputs(const InputStreams& packed, size_t n) {
    std::vector<size_t> offsets;
    forEachInput(packed, streams_, [&](const auto& from, auto&) {
      if (from.data == nullptr) return;
      offsets.push_back(stride_);
      stride_ += sizeof(*from.data);
    });
    stride_ = (stride_ + 3) / 4 * 4;
    bytes_.assign(stride_ * n, 0);
    size_t member = 0;
    forEachInput(packed, streams_, [&](const auto& from, auto& to) {
      if (from.data == nullptr) return;
      using Element = std::remove_reference_t<decltype(*from.data)>;
      unsigned char* first = bytes_.data() + offsets[member++];
      for (size_t i = 0; i < n; ++i) std::memcpy(first + i * stride_, &from[i], sizeof(Element));
      to = {reinterpret_cast<Element*>(first), n, stride_};
    });
  }

  const InputStreams& streams() const { return streams_; }
  size_t stride() const { return stride_; }

 private:
  size_t stride_ = 0;
  AlignedVector<unsigned char> bytes_;
  InputStreams streams_;
};

// Interleaved output vertices with exactly the outputs `scene` writes, one float each in
// OutputStreams order: the outputs tile the vertex, as kWriteOnce's whole lines need.
class InterleavedOutputs {
 public:
  InterleavedOutputs(const SceneDesc& scene, size_t n) {
    const StreamSet::Outputs wanted = requiredStreams(scene).out;
    std::vector<Stream<float>*> members;
    auto group = [&members](const bool* flags, Stream<float>* streams, int count) {
      for (int c = 0; c < count; ++c)
        if (flags[c]) members.push_back(&streams[c]);
    };
    group(wanted.position, streams_.position, 3);
    group(wanted.clip, streams_.clip, 4);
    group(wanted.normal, streams_.normal, 3);
    group(wanted.texcoord, streams_.texcoord, 4);
    stride_ = members.size() * sizeof(float);
    floats_.assign(members.size() * n, 0.0f);
    for (size_t m = 0; m < members.size(); ++m) *members[m] = {floats_.data() + m, n, stride_};
  }
  InterleavedOutputs(const InterleavedOutputs&) = delete;
  InterleavedOutputs& operator=(const InterleavedOutputs&) = delete;

  OutputStreams streams(OutputStreams::Memory memory) const {
    OutputStreams out = streams_;
    out.memory = memory;
    return out;
  }
  size_t stride() const { return stride_; }

 private:
  size_t stride_ = 0;
  AlignedVector<float> floats_;
  OutputStreams streams_;
};

void poison(const OutputStreams& out, size_t n) {
  forEachOutput(out, out, [n](const char*, int, const Stream<float>& s, const Stream<float>&) {
    if (s.data == nullptr) return;
    for (size_t i = 0; i < n; ++i) std::memcpy(&s[i], &kPoison, sizeof kPoison);
  });
}

// Where `got` differs in any bit from `want` (a run of the same plan and pose checked before),
// or an empty string. The plan runs the same stage functions whatever the layout, so any
// difference is a bug of the strided or the whole-line path.
std::string bitDifference(const OutputStreams& got, const OutputStreams& want, size_t n) {
  std::string first;
  size_t differing = 0;
  auto compare = [&](const char* name, int c, const Stream<float>& g, const Stream<float>& w) {
    if (w.data == nullptr) return;
    for (size_t i = 0; i < n; ++i) {
      uint32_t a = ~kPoison, b = kPoison;
      if (g.data != nullptr) std::memcpy(&a, &g[i], sizeof a);
      std::memcpy(&b, &w[i], sizeof b);
      if (a == b || differing++ > 0) continue;
      char text[160];
      std::snprintf(text, sizeof text, "out.%s[%d] of vertex %zu is 0x%08x, expected 0x%08x", name,
                    c, i, a, b);
      first = text;
    }
  };
  forEachOutput(got, want, compare);
  if (differing == 0) return {};
  return first + " (" + std::to_string(differing) + " values differ)";
}

// Case 3's work: every pose over the whole mesh, pose k into its own output buffer. Share t of
// `shares` runs poses t, t + shares, ...: two threads split the poses evenly, and one thread
// runs both shares in turn, the same calls.
struct PoseJobs {
  const Plan* plan = nullptr;
  const std::vector<Pose>* poses = nullptr;
  const std::vector<Binding>* bindings = nullptr;
  std::vector<Status>* status = nullptr;  // per pose: each written by one share only
  size_t shares = kThreads;

  static void share(void* context, size_t t) {
    const PoseJobs& j = *static_cast<const PoseJobs*>(context);
    for (size_t k = t; k < j.poses->size(); k += j.shares) {
      const Binding& b = (*j.bindings)[k];
      const Status s = j.plan->run((*j.poses)[k], b, 0, b.vertex_count);
      if (!s) (*j.status)[k] = s;
    }
  }
};

struct Contender {
  std::string label;
  std::string short_name;  // in the ratio column of the contenders compared with it
  Timed timed;
  size_t threads = 1;
  size_t poses = 1;  // skinned per call, each over the whole mesh
  double bytes_per_vertex = 0;
  const char* passed = "";  // the check column when its output is right: against what
  std::string not_run;      // why it was not timed (then it has failed)
  std::string check;        // why its output is wrong, or empty
  uint64_t checksum = 0;
};

// The contenders of cases 1 and 2, and those of case 3, named; their work is set where they run.
// Contenders 3 and 4 take one side of the layout each, so that the table shows what the
// interleaved inputs and what the interleaved outputs cost.
std::vector<Contender> layoutContenders() {
  std::vector<Contender> cs(5);
  cs[0].label = "SoA in, SoA out (packed streams)";
  cs[0].short_name = "SoA";
  cs[0].passed = "ok (vs double reference)";
  cs[1].label = "interleaved in+out, cached";
  cs[1].short_name = "interleaved cached";
  cs[2].label = "interleaved, write-once";
  cs[3].label = "interleaved in, SoA out";
  cs[4].label = "SoA in, interleaved out, cached";
  for (size_t c = 1; c < cs.size(); ++c) cs[c].passed = "ok (bit-identical to SoA)";
  return cs;
}

std::vector<Contender> poseContenders(size_t poses) {
  std::vector<Contender> cs(2);
  cs[0].label = std::to_string(poses) + " poses, 1 thread";
  cs[0].short_name = "1 thread";
  cs[1].label = std::to_string(poses) + " poses, " + std::to_string(kThreads) + " threads";
  cs[1].threads = kThreads;
  for (Contender& c : cs) {
    c.poses = poses;
    c.passed = "ok (bit-identical to SoA)";
  }
  return cs;
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char s[32];
  std::snprintf(s, sizeof s, "%.*f", decimals, v);
  return s;
}

std::string ratioText(const RatioStats& r) {
  if (!std::isfinite(r.median)) return "-";
  return fixed(r.median, 2) + " [" + fixed(r.q1, 2) + ", " + fixed(r.q3, 2) + "]";
}

std::string statusText(const Status& s) {
  return std::string(errorCodeName(s.code)) + " " + s.field + ": " + s.message;
}

// One size's mesh and what all its cases share: the one plan, the poses, the packed streams
// and the interleaved vertices, and every case's binding.
struct EngineMesh {
  EngineMesh(const EngineOptions& options, size_t vertex_count);

  std::string error;  // why the cases cannot run, or empty
  size_t n;
  BenchMesh mesh;
  SceneDesc scene;
  Plan plan;  // one for every case, as one mesh type has one in an engine
  std::vector<std::vector<glm::mat4>> palettes;
  std::vector<Pose> poses;
  CaseStreams soa;
  std::optional<InterleavedInputs> in;
  std::optional<InterleavedOutputs> out;    // cases 1 and 2
  std::deque<InterleavedOutputs> pose_out;  // case 3, one per pose
  Binding soa_binding, cached, once, in_only, out_only;
  std::vector<Binding> pose_bindings;
};

EngineMesh::EngineMesh(const EngineOptions& options, size_t vertex_count)
    : n(vertex_count),
      mesh(meshdata::skinnedScene(vertex_count, options.bones, options.influences)),
      scene(mesh.workload().scene),
      palettes(options.poses, mesh.workload().mesh.palette),
      poses(options.poses),
      pose_bindings(options.poses) {
  PlanOptions plan_options;
  plan_options.isa = options.isa;
  plan_options.honour_environment = false;
  Status s = Plan::create(scene, plan_options, &plan);
  // Pose 0 is the workload's frame; pose k turns every bone a little further, like another
  // moment of an animation, so that no two poses give the same output.
  for (size_t k = 0; k < poses.size() && s; ++k) {
    const float angle = 0.05f * static_cast<float>(k);
    if (k > 0)
      for (glm::mat4& bone : palettes[k])
        bone = bone * glm::rotate(glm::mat4(1.0f), angle, glm::vec3(0.3f, 1.0f, 0.2f));
    FrameConstants frame = mesh.frame(scene, mesh.workload().texture);
    if (scene.influences > 0) frame.bones = palettes[k].data();
    s = plan.prepare(frame, &poses[k]);
  }
  if (!s) {
    error = statusText(s);
    return;
  }
  error = soa.create(mesh, scene, Placement::kStaggered);
  if (!error.empty()) return;
  in.emplace(soa.in(), n);
  out.emplace(scene, n);
  s = plan.bind(soa.in(), soa.out(), n, &soa_binding);
  if (s) s = plan.bind(in->streams(), out->streams(OutputStreams::Memory::kCached), n, &cached);
  if (s) s = plan.bind(in->streams(), out->streams(OutputStreams::Memory::kWriteOnce), n, &once);
  if (s) s = plan.bind(in->streams(), soa.out(), n, &in_only);
  if (s) s = plan.bind(soa.in(), out->streams(OutputStreams::Memory::kCached), n, &out_only);
  for (size_t k = 0; k < poses.size() && s; ++k) {
    pose_out.emplace_back(scene, n);
    const OutputStreams streams = pose_out.back().streams(OutputStreams::Memory::kWriteOnce);
    s = plan.bind(in->streams(), streams, n, &pose_bindings[k]);
  }
  if (!s) error = statusText(s);
}

// The ratios the summary lists, one per size.
struct SummaryRow {
  const char* ratio;
  const char* goal;  // issue 14's
  std::vector<std::string> cells;
};

class EngineRun {
 public:
  EngineRun(const Context& context, const EngineOptions& options)
      : context_(context),
        options_(options),
        summary_{{"interleaved in+out, cached / SoA", "0.90 at 100k, 1.00 at 4M", {}},
                 {"interleaved write-once / cached", "1.2 at 4M", {}},
                 {"poses: 2 threads / 1 thread", "1.8", {}}} {}

  std::vector<CaseResult> run() {
    options_.poses = std::max<size_t>(options_.poses, 1);
    for (size_t n : options_.sizes) runSize(n);
    printSummary();
    return std::move(results_);
  }

 private:
  void runSize(size_t n);
  std::vector<Contender> layoutCases(EngineMesh& m);
  std::vector<Contender> poseCases(EngineMesh& m);
  // Where a contender's buffers fit in half the last-level cache, each timed sample follows
  // one untimed call (its own data in the cache), else samples are timed cold.
  bool prewarm(double bytes) const {
    const size_t l3 = context_.machine.l3_bytes != 0 ? context_.machine.l3_bytes : (32u << 20);
    return bytes <= static_cast<double>(l3) / 2;
  }
  void printTable(const std::string& title, const std::vector<Contender>& cs,
                  const std::vector<std::pair<int, int>>& ratios, size_t rounds, bool warm,
                  size_t n) const;
  void addResults(const std::vector<Contender>& cs, const std::string& group, size_t n,
                  const SceneDesc& scene, const std::string& stages);
  void failAll(size_t n, const SceneDesc& scene, const std::string& error);
  void printSummary() const;

  const Context& context_;
  EngineOptions options_;
  std::vector<SummaryRow> summary_;
  std::vector<CaseResult> results_;
};

void EngineRun::runSize(size_t n) {
  EngineMesh m(options_, n);
  if (!m.error.empty()) return failAll(n, m.scene, m.error);
  const std::string stages = m.plan.describe();
  std::printf(
      "\n== engine: %s, %zu vertices, %u bones; %s\n   in: packed streams (SoA) or one %zu-byte "
      "interleaved vertex; out: packed streams or one %zu-byte interleaved vertex (tiled "
      "exactly)\n",
      m.mesh.name().c_str(), n, options_.bones, stages.c_str(), m.in->stride(), m.out->stride());
  const std::vector<Contender> layouts = layoutCases(m);
  const std::vector<Contender> threads = poseCases(m);
  auto cell = [](const Contender& a, const Contender& b) {
    if (!a.not_run.empty() || !b.not_run.empty()) return std::string("FAIL");
    return fixed(roundRatio(a.timed, b.timed).median, 2);
  };
  summary_[0].cells.push_back(cell(layouts[1], layouts[0]));
  summary_[1].cells.push_back(cell(layouts[2], layouts[1]));
  summary_[2].cells.push_back(cell(threads[1], threads[0]));
  addResults(layouts, "engine:" + std::to_string(n) + ":layouts", n, m.scene, stages);
  addResults(threads, "engine:" + std::to_string(n) + ":poses", n, m.scene, stages);
}

// Cases 1 and 2: one pose, one thread, the three layouts in the same rounds.
std::vector<Contender> EngineRun::layoutCases(EngineMesh& m) {
  const size_t n = m.n;
  const OutputStreams soa_out = m.soa.out();
  const OutputStreams cached_out = m.out->streams(OutputStreams::Memory::kCached);
  const OutputStreams once_out = m.out->streams(OutputStreams::Memory::kWriteOnce);
  Status run_status;
  auto runner = [&m, &run_status](const Binding& b, const OutputStreams& written) {
    return [&m, &run_status, &b, written] {
      const Status rs = m.plan.run(m.poses[0], b, 0, b.vertex_count);
      if (!rs && run_status) run_status = rs;
      clobberMemory(written.position[0].data);
    };
  };
  std::vector<Contender> cs = layoutContenders();
  cs[0].timed.run = runner(m.soa_binding, soa_out);
  cs[0].bytes_per_vertex = bytesPerVertex(m.soa.in(), soa_out);
  cs[1].timed.run = runner(m.cached, cached_out);
  cs[2].timed.run = runner(m.once, once_out);
  if (!m.once.whole_lines)
    cs[2].not_run =
        "binding.whole_lines is false: the write-once outputs do not take the whole-line path";
  for (size_t c = 1; c < 3; ++c)
    cs[c].bytes_per_vertex = bytesPerVertex(m.in->streams(), cached_out);
  cs[3].timed.run = runner(m.in_only, soa_out);
  cs[3].bytes_per_vertex = bytesPerVertex(m.in->streams(), soa_out);
  cs[4].timed.run = runner(m.out_only, cached_out);
  cs[4].bytes_per_vertex = bytesPerVertex(m.soa.in(), cached_out);

  std::vector<Timed*> timed;
  for (Contender& c : cs)
    if (c.not_run.empty()) timed.push_back(&c.timed);
  const bool warm = prewarm(cs[0].bytes_per_vertex * static_cast<double>(n));
  const size_t rounds = runRounds(timed, context_.clock, options_.budget, warm);

  // Each contender once more over poisoned outputs: the packed streams against the double
  // reference, as every other table checks the plan, and the interleaved runs against the
  // packed one, bit for bit.
  poison(soa_out, n);
  cs[0].timed.run();
  const Accuracy a = checkAccuracy(m.scene, kernelTolerance(m.scene.precision), soa_out,
                                   m.mesh.referenceOutputs(m.scene, m.mesh.workload().texture), n);
  if (!a.passed) cs[0].check = "against the double reference: " + a.failure;
  cs[0].checksum = checksum(soa_out, n);
  // The interleaved outputs against the packed streams; then contender 3, which writes the
  // packed streams, against contender 1's interleaved outputs, checked just before it.
  const OutputStreams* written[] = {nullptr, &cached_out, &once_out, &soa_out, &cached_out};
  const OutputStreams* want[] = {nullptr, &soa_out, &soa_out, &cached_out, &soa_out};
  for (size_t c : {2, 4, 1, 3}) {
    if (!cs[c].not_run.empty()) continue;
    poison(*written[c], n);
    cs[c].timed.run();
    cs[c].check = bitDifference(*written[c], *want[c], n);
    cs[c].checksum = checksum(*written[c], n);
  }
  if (!run_status)
    for (Contender& c : cs) c.check = "run: " + statusText(run_status);
  printTable("layouts, one pose, one thread", cs, {{1, 0}, {2, 1}, {3, 0}, {4, 0}}, rounds, warm,
             n);
  return cs;
}

// Case 3: every pose over the whole mesh into its own write-once buffer, on one thread, then
// split between two.
std::vector<Contender> EngineRun::poseCases(EngineMesh& m) {
  const size_t n = m.n;
  const size_t pose_count = m.poses.size();
  std::vector<Status> status(pose_count);
  PoseJobs jobs{&m.plan, &m.poses, &m.pose_bindings, &status, kThreads};
  // Its worker waits by spinning on the other CPU during the one-thread contender too, as an
  // engine's job system would.
  WorkerPool pool(kThreads, context_.worker_cpus, context_.pin);
  const void* written = m.pose_bindings[0].out.position[0].data;
  std::vector<Contender> cs = poseContenders(pose_count);
  cs[0].timed.run = [&jobs, written] {
    for (size_t t = 0; t < jobs.shares; ++t) PoseJobs::share(&jobs, t);
    clobberMemory(written);
  };
  cs[1].timed.run = [&jobs, &pool, written] {
    WorkerPool::submit(&pool, jobs.shares, &PoseJobs::share, &jobs);
    clobberMemory(written);
  };
  for (Contender& c : cs)
    c.bytes_per_vertex = bytesPerVertex(m.in->streams(), m.pose_bindings[0].out);
  const double bytes =
      bytesPerVertex(m.in->streams(), {}) + static_cast<double>(pose_count * m.out->stride());
  const bool warm = prewarm(bytes * static_cast<double>(n));
  const size_t rounds =
      runRounds({&cs[0].timed, &cs[1].timed}, context_.clock, options_.budget, warm);

  // Each contender once more over poisoned outputs, then every pose against the packed-stream
  // run of the same pose.
  for (Contender& c : cs) {
    for (const Binding& b : m.pose_bindings) poison(b.out, n);
    c.timed.run();
    for (size_t k = 0; k < pose_count && c.check.empty(); ++k) {
      const Status soa = m.plan.run(m.poses[k], m.soa_binding, 0, n);
      std::string problem;
      if (!status[k])
        problem = "run: " + statusText(status[k]);
      else if (!soa)
        problem = "the packed-stream run: " + statusText(soa);
      else
        problem = bitDifference(m.pose_bindings[k].out, m.soa.out(), n);
      if (!problem.empty()) c.check = "pose " + std::to_string(k) + ": " + problem;
      c.checksum = c.checksum * 0x100000001b3ull ^ checksum(m.pose_bindings[k].out, n);
    }
  }
  printTable(std::to_string(pose_count) +
                 " poses of one plan, each over the whole mesh into its own write-once buffer, "
                 "1 thread vs " +
                 std::to_string(kThreads) + " (the bench's pinned pool)",
             cs, {{1, 0}}, rounds, warm, n);
  return cs;
}

void EngineRun::printTable(const std::string& title, const std::vector<Contender>& cs,
                           const std::vector<std::pair<int, int>>& ratios, size_t rounds, bool warm,
                           size_t n) const {
  std::printf("   %s: %zu interleaved rounds%s\n", title.c_str(), rounds,
              warm ? ", each timed sample after one untimed call (cache-resident)"
                   : ", timed cold (larger than half the L3)");
  std::printf("  %-36s %9s %9s %7s   %-44s  %s\n", "case", "best", "median", "GB/s",
              "ratio: median [q1, q3] over rounds", "check");
  std::printf("  %-36s %9s %9s\n", "", "Mvtx/s", "Mvtx/s");
  for (size_t i = 0; i < cs.size(); ++i) {
    const Contender& c = cs[i];
    if (!c.not_run.empty()) {
      std::printf("  %-36s FAIL: %s\n", c.label.c_str(), c.not_run.c_str());
      continue;
    }
    std::vector<double> t = c.timed.seconds;
    const double vertices = static_cast<double>(n * c.poses);
    const double best = *std::min_element(t.begin(), t.end());
    const double med = median(t);
    std::string ratio;
    for (auto [a, b] : ratios)
      if (a == static_cast<int>(i) && cs[b].not_run.empty())
        ratio = "/ " + cs[b].short_name + " " + ratioText(roundRatio(c.timed, cs[b].timed));
    const std::string check = c.check.empty() ? c.passed : "FAIL " + c.check;
    std::printf("  %-36s %9s %9s %7s   %-44s  %s\n", c.label.c_str(),
                fixed(vertices / best * 1e-6, 1).c_str(), fixed(vertices / med * 1e-6, 1).c_str(),
                fixed(c.bytes_per_vertex * vertices / med * 1e-9, 1).c_str(), ratio.c_str(),
                check.c_str());
  }
  std::fflush(stdout);
}

void EngineRun::addResults(const std::vector<Contender>& cs, const std::string& group, size_t n,
                           const SceneDesc& scene, const std::string& stages) {
  for (const Contender& c : cs) {
    CaseResult r;
    r.spec.section = "engine";
    r.spec.group = group;
    r.spec.label = c.label;
    r.spec.scene = scene;
    r.spec.kernel = Kernel::kPlan;
    r.spec.isa = options_.isa;
    r.spec.threads = c.threads;
    r.workload = "skinned synthetic";
    r.isa = isaName(options_.isa);
    r.precision = precisionName(scene.precision);
    r.stages = stages;
    r.vertices = n;
    r.bytes_per_vertex = c.bytes_per_vertex;
    if (!c.not_run.empty()) {
      r.error = c.not_run;
      results_.push_back(std::move(r));
      continue;
    }
    r.ran = true;
    std::vector<double> t = c.timed.seconds;
    r.timing.samples = t.size();
    r.timing.runs_per_sample = c.timed.calls;
    r.timing.min = *std::min_element(t.begin(), t.end());
    r.timing.max = *std::max_element(t.begin(), t.end());
    for (double s : t) r.timing.total_seconds += s * static_cast<double>(c.timed.calls);
    r.timing.median = median(t);
    for (double& s : t) s = std::fabs(s - r.timing.median);
    r.timing.mad = median(t);
    const double vertices = static_cast<double>(n * c.poses);
    r.ns_per_vertex = r.timing.median * 1e9 / vertices;
    r.mvps = vertices / r.timing.median * 1e-6;
    r.gbps = c.bytes_per_vertex * vertices / r.timing.median * 1e-9;
    r.ops_per_vertex = opsPerVertex(scene);
    r.accuracy.passed = c.check.empty();
    r.accuracy.failure = c.check;
    r.checksum = c.checksum;
    results_.push_back(std::move(r));
  }
}

void EngineRun::failAll(size_t n, const SceneDesc& scene, const std::string& error) {
  std::printf("\n== engine: %zu vertices: FAIL: %s\n", n, error.c_str());
  std::vector<Contender> layouts = layoutContenders();
  std::vector<Contender> threads = poseContenders(options_.poses);
  for (std::vector<Contender>* cs : {&layouts, &threads})
    for (Contender& c : *cs) c.not_run = error;
  for (SummaryRow& row : summary_) row.cells.push_back("FAIL");
  addResults(layouts, "engine:" + std::to_string(n) + ":layouts", n, scene, "");
  addResults(threads, "engine:" + std::to_string(n) + ":poses", n, scene, "");
}

void EngineRun::printSummary() const {
  std::printf(
      "\n== engine summary, %s: median over rounds of the per-round speed ratio (> 1: the first "
      "faster)\n",
      isaName(options_.isa));
  std::printf("  %-36s %-26s", "ratio", "goal (issue 14), at least");
  for (size_t n : options_.sizes) std::printf(" %9zu", n);
  std::printf("\n");
  for (const SummaryRow& row : summary_) {
    std::printf("  %-36s %-26s", row.ratio, row.goal);
    for (const std::string& cell : row.cells) std::printf(" %9s", cell.c_str());
    std::printf("\n");
  }
  std::fflush(stdout);
}

}  // namespace

std::vector<CaseResult> runEngineSection(const Context& context, const EngineOptions& options) {
  return EngineRun(context, options).run();
}

}  // namespace vertexpipe::bench
