// SPDX-License-Identifier: MIT
// vertexpipe-bench: how fast each kernel is on this machine, how close to the machine's limit,
// what each precision mode costs and buys, and what each optional stage costs. See
// docs/benchmark.md for how to read every column.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cases.h"
#include "engine.h"
#include "influences.h"
#include "meshdata.h"
#include "morph.h"
#include "report.h"
#include "sections.h"
#include "vertexpipe/spheremap.h"
#if defined(VERTEXPIPE_BENCH_HAVE_IO)
#include "scene.h"
#endif
#if defined(VERTEXPIPE_BENCH_HAVE_OZZ)
#include "peer_ozz.h"
#endif

namespace vertexpipe::bench {
namespace {

constexpr Isa kAllIsas[] = {Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512};
constexpr Precision kAllPrecisions[] = {Precision::kFast, Precision::kRefined, Precision::kExact,
                                        Precision::kDeterministic};

struct Options {
  size_t vertices = 100'000;
  uint32_t bones = 64;
  uint32_t influences = 4;
  double budget = 0.2;
  std::vector<size_t> sizes;  // empty: chosen from the cache sizes
  std::vector<size_t> placement_sizes = {100'000, 4'000'000};
  std::vector<size_t> engine_sizes = EngineOptions().sizes;
  std::vector<size_t> morph_sizes = MorphOptions().sizes;
  bool full = false;
  std::vector<std::string> isas, precisions, sections, scenes;
  size_t threads = 0;  // 0: every online CPU
  int cpu = -1;        // -1: the first CPU this process may use
  bool no_pin = false;
  std::string csv, json, plot;
  std::string peer;  // --peer: instead of the tables
};

// Progress on stderr: a rewritten line on a terminal, an occasional line otherwise.
class Progress {
 public:
  explicit Progress(size_t total) : total_(total), tty_(isatty(STDERR_FILENO) != 0) {}
  void step(const std::string& what) {
    ++done_;
    const double elapsed = steadySeconds() - start_;
    if (elapsed < 2.0) return;  // short runs stay quiet
    if (!tty_ && elapsed - last_ < 5.0) return;
    last_ = elapsed;
    std::fprintf(stderr, "%s[%3zu/%3zu] %5.1f s  %-60.60s%s", tty_ ? "\r" : "", done_, total_,
                 elapsed, what.c_str(), tty_ ? "" : "\n");
    std::fflush(stderr);
  }
  void finish() {
    if (tty_ && steadySeconds() - start_ >= 2.0) std::fprintf(stderr, "\r%90s\r", "");
  }

 private:
  size_t total_, done_ = 0;
  bool tty_;
  double start_ = steadySeconds(), last_ = 0;
};

struct Run {
  Context context;
  Options options;
  std::vector<Isa> isas;
  std::vector<Precision> precisions;
  std::vector<CaseResult> results;
  std::unique_ptr<Progress> progress;

  void add(const CaseSpec& spec) {
    CaseResult r = runCase(spec, context);
    r.spec.mesh = nullptr;  // meshes are freed section by section
    results.push_back(std::move(r));
    const CaseResult& last = results.back();
    if (progress)
      progress->step(last.spec.section + ": " + last.workload + " " + last.isa + " " +
                     last.precision + " " + last.spec.label);
  }
  std::vector<const CaseResult*> section(const std::string& name, const std::string& group = {}) {
    std::vector<const CaseResult*> rows;
    for (const CaseResult& r : results)
      if (r.spec.section == name && (group.empty() || r.spec.group == group)) rows.push_back(&r);
    return rows;
  }
  bool wants(const std::string& section) const {
    const auto& s = options.sections;
    return std::find(s.begin(), s.end(), section) != s.end();
  }
  Isa bestIsa() const { return isas.back(); }
};

std::string sizeName(size_t n) {
  std::ostringstream s;
  s << n;
  return s.str();
}

// --- The main table: every ISA and precision mode on one workload ---------------------------

void mainTable(Run& run, BenchMesh& mesh) {
  const std::string group = "main:" + mesh.name() + ":" + sizeName(mesh.vertexCount());
  CaseSpec spec;
  spec.section = "main";
  spec.group = group;
  spec.mesh = &mesh;
  spec.scene = mesh.workload().scene;
  spec.texture = mesh.workload().texture;
  spec.kernel = Kernel::kReference;
  run.add(spec);
  spec.kernel = Kernel::kNaive;
  run.add(spec);
  spec.kernel = Kernel::kPlan;
  for (Isa isa : run.isas) {
    for (Precision p : run.precisions) {
      spec.isa = isa;
      spec.scene.precision = p;
      run.add(spec);
    }
  }
  fillSpeedups(run.results);
  std::string stages;
  for (const CaseResult* r : run.section("main", group))
    if (r->spec.kernel == Kernel::kPlan && r->ran &&
        (stages.empty() || r->spec.scene.precision == Precision::kRefined))
      stages = r->stages;
  printMainTable(mesh.name() + ", " + sizeName(mesh.vertexCount()) + " vertices; " + stages,
                 run.section("main", group));
  std::fflush(stdout);
}

// --- The stage-cost table ------------------------------------------------------------------

struct Stage {
  const char* label;
  uint32_t influences;
  uint32_t outputs;
  bool normalize;
  TexGen texgen;
  Viewer viewer;
  uint32_t texcoord_count;
  enum { kIdentity, kLinearSphereMap, kExactSphereMap } texture;
  bool bounds = false;  // SceneDesc::bounds = kCamera: the box of P_c from the same pass
};

constexpr uint32_t kPos = kOutputPosition;
constexpr uint32_t kPosNormal = kOutputPosition | kOutputNormal;
constexpr uint32_t kPosTex = kOutputPosition | kOutputTexcoord;

// Each row adds one stage to the previous. From the reflection on, the texcoord output takes
// the normal output's place (the full pipeline of the speed targets outputs P_c and uv).
constexpr Stage kStages[] = {
    {"positions only (world matrix)", 0, kPos, false, TexGen::kNone, Viewer::kLocal, 2,
     Stage::kIdentity},
    {"+ skinning, 1 influence", 1, kPos, false, TexGen::kNone, Viewer::kLocal, 2, Stage::kIdentity},
    {"+ skinning, 2 influences", 2, kPos, false, TexGen::kNone, Viewer::kLocal, 2,
     Stage::kIdentity},
    {"+ skinning, 4 influences", 4, kPos, false, TexGen::kNone, Viewer::kLocal, 2,
     Stage::kIdentity},
    {"+ normals (out)", 4, kPosNormal, false, TexGen::kNone, Viewer::kLocal, 2, Stage::kIdentity},
    {"+ normalize", 4, kPosNormal, true, TexGen::kNone, Viewer::kLocal, 2, Stage::kIdentity},
    {"+ orthogonal reflection (R out)", 4, kPosTex, true, TexGen::kReflection, Viewer::kOrthogonal,
     3, Stage::kIdentity},
    {"+ local reflection (R out)", 4, kPosTex, true, TexGen::kReflection, Viewer::kLocal, 3,
     Stage::kIdentity},
    {"+ texture matrix (linear, 2 out)", 4, kPosTex, true, TexGen::kReflection, Viewer::kLocal, 2,
     Stage::kLinearSphereMap},
    {"+ exact sphere map", 4, kPosTex, true, TexGen::kSphereMap, Viewer::kLocal, 2,
     Stage::kExactSphereMap},
    // The culling box: the budget is 3 % of the full pipeline (the row above).
    {"+ bounds (camera-space box)", 4, kPosTex, true, TexGen::kSphereMap, Viewer::kLocal, 2,
     Stage::kExactSphereMap, true},
    // Tangents, on "+ normalize" (the 4-influence positions + normals case; the budget
    // is 25 % of it): T_c and w (flipped where mirrored), normalized, then the bitangent.
    {"normalize + tangent (normalized, w)", 4, kPosNormal | kOutputTangent, true, TexGen::kNone,
     Viewer::kLocal, 2, Stage::kIdentity},
    {"normalize + tangent + bitangent", 4, kPosNormal | kOutputTangent | kOutputBitangent, true,
     TexGen::kNone, Viewer::kLocal, 2, Stage::kIdentity},
};

void stageTable(Run& run) {
  const Options& o = run.options;
  std::vector<std::unique_ptr<BenchMesh>> meshes(5);  // by influence count
  auto meshFor = [&](uint32_t k) -> BenchMesh& {
    const uint32_t with = std::max(k, 1u);  // positions-only reuses a skinned mesh's vertices
    const uint32_t key = k == 0 ? 4 : with;
    if (!meshes[key])
      meshes[key] = std::make_unique<BenchMesh>(meshdata::skinnedScene(o.vertices, o.bones, key));
    return *meshes[key];
  };
  int index = 0;
  for (const Stage& st : kStages) {
    BenchMesh& mesh = meshFor(st.influences);
    const meshdata::Workload& w = mesh.workload();
    CaseSpec spec;
    spec.section = "stages";
    spec.group = "stages:" + std::to_string(index++);
    spec.label = st.label;
    spec.mesh = &mesh;
    SceneDesc& s = spec.scene;
    s = w.scene;
    s.influences = st.influences;
    s.bone_count = st.influences > 0 ? w.scene.bone_count : 0;
    s.outputs = st.outputs;
    s.normalize = st.normalize;
    s.texgen = st.texgen;
    s.viewer = st.viewer;
    s.texcoord_count = st.texcoord_count;
    s.bounds = st.bounds ? BoundsSpace::kCamera : BoundsSpace::kNone;
    spec.texture = glm::mat4(1.0f);
    if (st.texture == Stage::kLinearSphereMap) spec.texture = w.texture;
    if (st.texture == Stage::kExactSphereMap) {
      SphereMapLayout layout;
      layout.source = SphereMapSource::kExact;
      layout.handedness = s.handedness;
      sphereMapMatrix(layout, &spec.texture);
    }
    spec.kernel = Kernel::kReference;
    run.add(spec);
    spec.kernel = Kernel::kPlan;
    for (Isa isa : run.isas) {
      spec.isa = isa;
      run.add(spec);
    }
  }
  fillSpeedups(run.results);
  printStageTable("stage cost: skinned synthetic, " + sizeName(o.vertices) + " vertices, " +
                      std::to_string(o.bones) + " bones, " +
                      precisionName(meshFor(4).workload().scene.precision),
                  run.section("stages"));
  std::fflush(stdout);
}

// --- Sizes and threads ---------------------------------------------------------------------

std::vector<size_t> defaultSizes(const Run& run) {
  const Machine& m = run.context.machine;
  return sweepSizes(run.options.sizes, m.l2_bytes, m.l3_bytes, run.options.full);
}

// Keeps the largest mesh in `largest` for the thread table (generating it and its double
// reference is the slowest part of a run).
void sizeTable(Run& run, const std::vector<size_t>& sizes, std::unique_ptr<BenchMesh>* largest) {
  const Options& o = run.options;
  for (size_t n : sizes) {
    auto owned = std::make_unique<BenchMesh>(meshdata::skinnedScene(n, o.bones, o.influences));
    BenchMesh& mesh = *owned;
    CaseSpec spec;
    spec.section = "sizes";
    spec.group = "sizes:" + sizeName(n);
    spec.mesh = &mesh;
    spec.scene = mesh.workload().scene;
    spec.texture = mesh.workload().texture;
    spec.isa = run.bestIsa();
    run.add(spec);
    if (!*largest || (*largest)->vertexCount() < n) *largest = std::move(owned);
  }
  printSizeTable("sizes: skinned synthetic, " + std::to_string(o.influences) +
                     " influences, full pipeline, " + isaName(run.bestIsa()) + " " +
                     precisionName(Precision::kRefined) + ", one core",
                 run.section("sizes"));
  std::fflush(stdout);
}

void threadTable(Run& run, const std::vector<BenchMesh*>& meshes) {
  const Options& o = run.options;
  for (BenchMesh* m : meshes) {
    BenchMesh& mesh = *m;
    const size_t n = mesh.vertexCount();
    for (size_t t = 1; t <= o.threads; ++t) {
      CaseSpec spec;
      spec.section = "threads";
      spec.group = "threads:" + sizeName(n);
      spec.mesh = &mesh;
      spec.scene = mesh.workload().scene;
      spec.texture = mesh.workload().texture;
      spec.isa = run.bestIsa();
      spec.threads = t;
      run.add(spec);
    }
  }
  printThreadTable(std::string("threads: runParallel through a pinned worker pool, ") +
                       isaName(run.bestIsa()) + " refined, full pipeline",
                   run.section("threads"));
  std::fflush(stdout);
}

// --- Stream placement ----------------------------------------------------------------------

// The skinned full pipeline, and positions + normals with 4 influences and bone-matrix normals
// (ozz-animation's SkinningJob case), with the streams as users allocate them and staggered.
void placementTable(Run& run) {
  const Options& o = run.options;
  for (size_t n : o.placement_sizes) {
    BenchMesh mesh(meshdata::skinnedScene(n, o.bones, 4));
    const meshdata::Workload& w = mesh.workload();
    SceneDesc positions_normals = w.scene;
    positions_normals.normal_matrix = NormalMatrixMode::kBoneMatrix;
    positions_normals.normalize = false;
    positions_normals.texgen = TexGen::kNone;
    positions_normals.outputs = kOutputPosition | kOutputNormal;
    const struct {
      const char* label;
      SceneDesc scene;
      glm::mat4 texture;
    } kScenes[] = {{"full pipeline", w.scene, w.texture},
                   {"P+N 4 infl, bone-matrix", positions_normals, glm::mat4(1.0f)}};
    for (const auto& scene : kScenes) {
      for (Isa isa : run.isas) {
        for (Placement placement : {Placement::kSeparate, Placement::kStaggered}) {
          CaseSpec spec;
          spec.section = "placement";
          spec.group = "placement:" + sizeName(n) + ":" + scene.label + ":" + isaName(isa);
          spec.label = scene.label;
          spec.mesh = &mesh;
          spec.scene = scene.scene;
          spec.texture = scene.texture;
          spec.isa = isa;
          spec.placement = placement;
          run.add(spec);
        }
      }
    }
  }
  printPlacementTable(
      "placement: separate allocations (each stream page-aligned, so all at one page offset, as "
      "glibc's mmap places streams of 128 KiB and more) vs staggered in one MeshBuffers block; "
      "4 influences, " +
          std::to_string(o.bones) + " bones, refined, one core",
      run.section("placement"));
  std::fflush(stdout);
}

// --- The engine path: interleaved vertices, write-once outputs, poses on threads ------------

void engineSection(Run& run) {
  EngineOptions engine;
  engine.sizes = run.options.engine_sizes;
  engine.bones = run.options.bones;
  engine.influences = run.options.influences;
  engine.isa = run.bestIsa();
  engine.budget = run.options.budget;
  for (CaseResult& r : runEngineSection(run.context, engine)) {
    run.results.push_back(std::move(r));
    const CaseResult& last = run.results.back();
    if (run.progress) run.progress->step("engine: " + last.spec.label);
  }
}

// --- Morph targets before skinning: fused against a separate scalar pass ---------------------

void morphSection(Run& run) {
  MorphOptions morph;
  morph.sizes = run.options.morph_sizes;
  morph.bones = run.options.bones;
  morph.influences = run.options.influences;
  morph.isa = run.bestIsa();
  morph.budget = run.options.budget;
  for (CaseResult& r : runMorphSection(run.context, morph)) {
    run.results.push_back(std::move(r));
    if (run.progress) run.progress->step("morph: " + run.results.back().spec.label);
  }
}

// --- Eight influences against four, and meshes of varying counts ---------------------------

void influencesSection(Run& run) {
  InfluencesOptions influences;
  influences.vertices = run.options.vertices;
  influences.bones = run.options.bones;
  for (Isa isa : run.isas) {
    if (isa != Isa::kScalar) influences.isas.push_back(isa);
  }
  if (influences.isas.empty()) influences.isas = run.isas;
  influences.budget = run.options.budget;
  for (CaseResult& r : runInfluencesSection(run.context, influences)) {
    run.results.push_back(std::move(r));
    if (run.progress) run.progress->step("influences: " + run.results.back().spec.label);
  }
}

// --- Command line --------------------------------------------------------------------------

template <class T, class Parse>
bool parseList(const std::vector<std::string>& names, const char* what, Parse parse,
               std::vector<T>* out) {
  for (const std::string& n : names) {
    T value;
    if (!parse(n.c_str(), &value)) {
      std::fprintf(stderr, "vertexpipe-bench: unknown %s '%s'\n", what, n.c_str());
      return false;
    }
    out->push_back(value);
  }
  return true;
}

int benchMain(int argc, char** argv) {
  Options o;
  CLI::App app{
      "vertexpipe-bench: speed, roofline and accuracy of every vertexpipe kernel on this "
      "machine.\nWith no arguments: the default torus scene and the synthetic skinned mesh on "
      "every ISA and precision mode, the stage-cost table, a size sweep (L2, L3, memory), "
      "thread scaling, stream placement and the engine path (100k and 4M vertices each).",
      "vertexpipe-bench"};
  app.add_option("--vertices", o.vertices, "vertices of the synthetic skinned mesh")
      ->capture_default_str()
      ->check(CLI::Range(size_t{1}, size_t{1} << 32));
  app.add_option("--bones", o.bones, "bones in its palette (u8 indices up to 256, else u16)")
      ->capture_default_str()
      ->check(CLI::Range(1u, 65536u));
  app.add_option("--influences", o.influences, "bone influences per vertex")
      ->capture_default_str()
      ->check(CLI::Range(0u, kMaxInfluences));
  app.add_option("--budget", o.budget, "seconds of timed samples per case (plus ~10% warm-up)")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 60.0));
  app.add_option("--sizes", o.sizes,
                 "vertex counts of the size sweep (default: fits L2, fits L3, 4x L3)")
      ->delimiter(',')
      ->check(CLI::Range(size_t{1}, size_t{1} << 32));
  app.add_flag("--full", o.full, "add 10,000,000 vertices to the size sweep and thread table");
  app.add_option("--placement-sizes", o.placement_sizes,
                 "vertex counts of the stream-placement table")
      ->capture_default_str()
      ->delimiter(',')
      ->check(CLI::Range(size_t{1}, size_t{1} << 32));
  app.add_option("--engine-sizes", o.engine_sizes,
                 "vertex counts of the engine section (interleaved, write-once, poses)")
      ->capture_default_str()
      ->delimiter(',')
      ->check(CLI::Range(size_t{1}, size_t{1} << 32));
  app.add_option("--morph-sizes", o.morph_sizes,
                 "vertex counts of the morph section (8 dense targets before skinning)")
      ->capture_default_str()
      ->delimiter(',')
      ->check(CLI::Range(size_t{1}, size_t{1} << 32));
  app.add_option("--isa", o.isas,
                 "ISAs to measure: scalar,sse4.1,avx2,avx512 (default: all "
                 "this CPU runs)")
      ->delimiter(',');
  app.add_option("--precision", o.precisions,
                 "precision modes: fast,refined,exact,deterministic (default: all)")
      ->delimiter(',');
  app.add_option(
         "--sections", o.sections,
         "tables to run: main,stages,sizes,threads,placement,engine,morph (default: all), and "
         "influences (8 against 4, varying counts; on request only)")
      ->delimiter(',')
      ->check(CLI::IsMember(
          {"main", "stages", "sizes", "threads", "placement", "engine", "morph", "influences"}));
  app.add_option("--threads", o.threads,
                 "thread table from 1 to T threads (default: every online CPU)")
      ->check(CLI::Range(size_t{1}, size_t{256}));
  app.add_option("--cpu", o.cpu,
                 "pin the measuring thread to this CPU (default: the first "
                 "one allowed, e.g. by taskset)")
      ->check(CLI::Range(0, 4095));
  app.add_flag("--no-pin", o.no_pin, "do not pin threads");
#if defined(VERTEXPIPE_BENCH_HAVE_IO)
  app.add_option(
         "--scene", o.scenes,
         "also run a scene file (JSON, see docs/scene-format or tools/support/io/scene.h) in the "
         "main table; repeatable")
      ->check(CLI::ExistingFile);
#endif
  app.add_option("--csv", o.csv, "write every figure of every case as CSV to FILE");
  app.add_option("--json", o.json, "write every figure and the machine as JSON to FILE");
  app.add_option("--plot", o.plot,
                 "draw throughput against max texel error per ISA and precision (PNG, gnuplot)");
  app.add_option("--peer", o.peer,
                 "instead of the tables: vertexpipe against a peer library on the same data, in "
                 "this process (ozz: ozz-animation's SkinningJob, needs a build with "
                 "-DVERTEXPIPE_BENCH_OZZ=ON); --sizes (default 4096,100000,4000000), --bones, "
                 "--isa, --budget, --cpu apply")
      ->check(CLI::IsMember({"ozz"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

#if !defined(VERTEXPIPE_BENCH_HAVE_OZZ)
  if (o.peer == "ozz") {
    std::fprintf(stderr,
                 "vertexpipe-bench: --peer ozz needs a build configured with "
                 "-DVERTEXPIPE_BENCH_OZZ=ON\n");
    return 2;
  }
#endif

  Run run;
  run.options = o;
  if (run.options.sections.empty())
    run.options.sections = {"main", "stages", "sizes", "threads", "placement", "engine", "morph"};
  // ISAs and precisions.
  std::vector<Isa> requested;
  if (!parseList(o.isas, "ISA", parseIsa, &requested)) return 2;
  for (Isa isa : requested) {
    if (isa == Isa::kAuto) isa = vertexpipe::bestIsa();
    if (!isaSupported(isa)) {
      std::fprintf(stderr, "vertexpipe-bench: ISA %s is not supported by this CPU or build\n",
                   isaName(isa));
      return 2;
    }
  }
  for (Isa isa : kAllIsas)
    if (isaSupported(isa) &&
        (requested.empty() || std::count(requested.begin(), requested.end(), isa) > 0))
      run.isas.push_back(isa);
  if (!parseList(o.precisions, "precision", parsePrecision, &run.precisions)) return 2;
  if (run.precisions.empty())
    run.precisions.assign(std::begin(kAllPrecisions), std::end(kAllPrecisions));

  // Where we run, the clock, the machine and its limits.
  Context& c = run.context;
  c.timing.budget_seconds = o.budget;
  c.pin = !o.no_pin;
  const std::vector<int> allowed = allowedCpus();
  const int cpu = o.cpu >= 0 ? o.cpu : allowed.front();
  c.machine = describeMachine();
  if (c.pin && pinThisThread(cpu)) {
    c.machine.pinning = "pinned to CPU " + std::to_string(cpu);
  } else {
    c.machine.pinning = c.pin ? "not pinned (sched_setaffinity refused)" : "not pinned";
    c.pin = false;
  }
  // Thread-table workers: the measuring CPU first, then the others.
  c.worker_cpus = {cpu};
  for (int other : onlineCpus())
    if (other != cpu) c.worker_cpus.push_back(other);
  if (run.options.threads == 0) run.options.threads = onlineCpus().size();
  c.clock.calibrate();
  c.machine.clock = c.clock.describe();
  const size_t l3 = c.machine.l3_bytes != 0 ? c.machine.l3_bytes : (32u << 20);
  c.roofline = measureRoofline(c.clock, std::max<size_t>(4 * l3, size_t{64} << 20));
  printMachine(c);
  std::fflush(stdout);
#if defined(VERTEXPIPE_BENCH_HAVE_OZZ)
  if (o.peer == "ozz")
    return runOzzPeer(c,
                      {o.sizes, o.isas.empty() ? std::vector<Isa>{} : run.isas, o.bones, o.budget});
#endif

  // Workloads.
  std::vector<std::unique_ptr<BenchMesh>> main_meshes;
  main_meshes.push_back(std::make_unique<BenchMesh>(meshdata::defaultTorusScene()));
  main_meshes.push_back(
      std::make_unique<BenchMesh>(meshdata::skinnedScene(o.vertices, o.bones, o.influences)));
#if defined(VERTEXPIPE_BENCH_HAVE_IO)
  for (const std::string& path : o.scenes) {
    io::LoadedScene scene;
    if (const io::Result r = io::loadScene(path, &scene); !r) {
      std::fprintf(stderr, "vertexpipe-bench: %s\n", r.error.c_str());
      return 2;
    }
    scene.workload.name = path;
    main_meshes.push_back(std::make_unique<BenchMesh>(std::move(scene.workload)));
  }
#endif
  const std::vector<size_t> sizes = defaultSizes(run);
  const std::vector<size_t> thread_sizes = threadTableSizes(o.vertices, sizes, run.wants("sizes"));

  size_t total = 0;
  if (run.wants("main"))
    total += main_meshes.size() * (2 + run.isas.size() * run.precisions.size());
  if (run.wants("stages")) total += std::size(kStages) * (1 + run.isas.size());
  if (run.wants("sizes")) total += sizes.size();
  if (run.wants("threads")) total += thread_sizes.size() * run.options.threads;
  if (run.wants("placement")) total += o.placement_sizes.size() * 2 * run.isas.size() * 2;
  if (run.wants("engine")) total += o.engine_sizes.size() * 5;
  if (run.wants("morph")) total += o.morph_sizes.size() * 3;
  if (run.wants("influences")) total += 12 * run.isas.size();
  run.progress = std::make_unique<Progress>(total);

  const double start = steadySeconds();
  if (run.wants("main"))
    for (auto& mesh : main_meshes) mainTable(run, *mesh);
  if (run.wants("stages")) stageTable(run);
  std::unique_ptr<BenchMesh> largest;
  if (run.wants("sizes")) sizeTable(run, sizes, &largest);
  if (run.wants("threads")) {
    std::vector<BenchMesh*> meshes;
    for (size_t n : thread_sizes)
      meshes.push_back(n == o.vertices || !largest ? main_meshes[1].get() : largest.get());
    threadTable(run, meshes);
  }
  largest.reset();
  if (run.wants("placement")) placementTable(run);
  if (run.wants("engine")) engineSection(run);
  if (run.wants("morph")) morphSection(run);
  if (run.wants("influences")) influencesSection(run);
  run.progress->finish();

  // Files, then the verdict.
  int status = 0;
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
  auto report = [&status](const std::string& error) {
    if (error.empty()) return;
    std::fprintf(stderr, "vertexpipe-bench: %s\n", error.c_str());
    status = 2;
  };
  if (!o.csv.empty()) report(writeCsv(o.csv, c, run.results));
  if (!o.json.empty()) report(writeJson(o.json, c, run.results, command_line));
  if (!o.plot.empty()) report(writePlot(o.plot, c, run.results));

  // A plan that cannot be built for a valid scene is a failure; a baseline that does not
  // cover a scene (the naive loop) is merely not applicable.
  size_t failed = 0, skipped = 0;
  for (const CaseResult& r : run.results) {
    if (!r.ran && r.spec.kernel != Kernel::kPlan) ++skipped;
    if (r.failed()) ++failed;
  }
  std::printf("\n%zu cases in %.1f s; %zu failed; %zu not applicable\n", run.results.size(),
              steadySeconds() - start, failed, skipped);
  if (failed > 0) {
    std::fprintf(stderr, "vertexpipe-bench: %zu case%s failed (FAIL rows):\n%s", failed,
                 failed == 1 ? "" : "s", failureSummary(run.results).c_str());
    return 1;
  }
  return status;
}

}  // namespace
}  // namespace vertexpipe::bench

int main(int argc, char** argv) { return vertexpipe::bench::benchMain(argc, argv); }
