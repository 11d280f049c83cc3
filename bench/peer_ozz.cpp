// SPDX-License-Identifier: MIT
#include "peer_ozz.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <functional>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

#include "aligned.h"
#include "meshdata.h"
#include "peer_ozz_side.h"
#include "pool.h"
#include "roofline.h"
#include "rounds.h"
#include "timer.h"
#include "vertexpipe/mesh_buffers.h"
#include "workload.h"

#if !defined(VERTEXPIPE_BENCH_OZZ_VERSION)
#define VERTEXPIPE_BENCH_OZZ_VERSION "?"
#endif

namespace vertexpipe::bench {
namespace {

constexpr size_t kDefaultSizes[] = {4096, 100'000, 4'000'000};
// vertexpipe and ozz compute the same sums in other orders (and FMA or not): P and N differ by
// a few float roundings, 1e-7 relative. A wrong lane, weight or matrix is far above this.
constexpr double kAgreementTolerance = 5e-6;
// uv goes through the normalize of the blended normal, which can be short where the bones'
// rotations cancel: its rounding is amplified by 1 / |N|, and the shortest normal of a mesh gets
// shorter with the vertex count (1e-6 at 100k vertices, 4e-6 at 4M). The limit is the bench's
// own refined-precision uv tolerance against the double reference.
constexpr double kUvAgreementTolerance = 2e-5;

size_t roundUp(size_t v, size_t to) { return (v + to - 1) / to * to; }

// ---------------------------------------------------------------------------------------------
// Both sides' arrays, placed as MeshBuffers (vertexpipe/mesh_buffers.h) places a mesh's streams:
// every stream of one side of a case in one allocation, stream k starting (k * 320) mod 4096
// bytes past a page boundary, 64-byte aligned, in different L1 sets. A class of its own because
// one block holds ozz's interleaved arrays, and vertexpipe's serve several scenes of a case.
class StaggeredStreams {
 public:
  static constexpr size_t kPage = kStreamPageBytes;
  static constexpr size_t kStagger = kStreamStaggerBytes;

  StaggeredStreams() = default;
  // One stream per entry of `bytes`, zero-filled (so every page is faulted in before timing).
  explicit StaggeredStreams(const std::vector<size_t>& bytes) {
    size_t end = 0;
    for (size_t k = 0; k < bytes.size(); ++k) {
      const size_t stagger = k * kStagger % kPage;
      const size_t offset = stagger + roundUp(std::max(end, stagger) - stagger, kPage);
      offsets_.push_back(offset);
      end = offset + bytes[k];
    }
    const size_t total = std::max(roundUp(end, kPage), kPage);
    data_.reset(static_cast<unsigned char*>(std::aligned_alloc(kPage, total)));
    if (!data_) throw std::bad_alloc();
    std::memset(data_.get(), 0, total);
  }

  template <class T>
  T* get(size_t k) const {
    return reinterpret_cast<T*>(data_.get() + offsets_[k]);
  }

 private:
  struct Free {
    void operator()(unsigned char* p) const { std::free(p); }
  };
  std::vector<size_t> offsets_;
  std::unique_ptr<unsigned char, Free> data_;
};

// ---------------------------------------------------------------------------------------------
// One case's mesh in both layouts, the same values: ozz's interleaved float3 positions and
// normals, k uint16 indices and k - 1 weights per vertex; vertexpipe's one stream per component,
// index and weight with implicit-last weights (the same weights, the same rule for the last).

struct OzzArrays {
  StaggeredStreams block;
  const float* positions = nullptr;
  const float* normals = nullptr;
  const uint16_t* indices = nullptr;
  const float* weights = nullptr;
  float* out_positions = nullptr;
  float* out_normals = nullptr;
  float* out_uv = nullptr;
};

struct VpArrays {
  StaggeredStreams block;
  InputStreams in;
  float* out_position[3] = {};
  float* out_normal[3] = {};
  float* out_uv[2] = {};
};

struct CaseData {
  size_t n = 0;
  uint32_t influences = 4;
  bool normals = true;  // normals in, and normal (and uv) outputs
  OzzArrays ozz;
  VpArrays vp;
};

// From the first `k` influences of `m` (4 stored weights summing to 1): k = 4 keeps the first
// three weights, k = 2 stores w0 / (w0 + w1), k = 1 none.
float storedWeight(const meshdata::MeshData& m, uint32_t k, uint32_t j, size_t i) {
  if (k == 2) return m.weight[0][i] / (m.weight[0][i] + m.weight[1][i]);
  return m.weight[j][i];
}

std::unique_ptr<CaseData> makeCaseData(const meshdata::MeshData& m, uint32_t k, bool normals) {
  auto d = std::make_unique<CaseData>();
  const size_t n = m.vertexCount();
  d->n = n;
  d->influences = k;
  d->normals = normals;
  const size_t f = n * sizeof(float), f3 = 3 * f;
  const uint32_t stored = k - 1;

  // ozz: P, [N], indices, [weights], out P, [out N, out uv].
  std::vector<size_t> ozz_bytes = {f3};
  if (normals) ozz_bytes.push_back(f3);
  ozz_bytes.push_back(n * k * sizeof(uint16_t));
  if (stored > 0) ozz_bytes.push_back(n * stored * sizeof(float));
  ozz_bytes.push_back(f3);
  if (normals) {
    ozz_bytes.push_back(f3);
    ozz_bytes.push_back(2 * f);
  }
  OzzArrays& o = d->ozz;
  o.block = StaggeredStreams(ozz_bytes);
  size_t s = 0;
  float* pos = o.block.get<float>(s++);
  float* nrm = normals ? o.block.get<float>(s++) : nullptr;
  uint16_t* idx = o.block.get<uint16_t>(s++);
  float* w = stored > 0 ? o.block.get<float>(s++) : nullptr;
  o.out_positions = o.block.get<float>(s++);
  if (normals) {
    o.out_normals = o.block.get<float>(s++);
    o.out_uv = o.block.get<float>(s++);
  }
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      pos[3 * i + c] = m.position[c][i];
      if (nrm != nullptr) nrm[3 * i + c] = m.normal[c][i];
    }
    for (uint32_t j = 0; j < k; ++j) idx[k * i + j] = m.index_u16[j][i];
    for (uint32_t j = 0; j < stored; ++j) w[stored * i + j] = storedWeight(m, k, j, i);
  }
  o.positions = pos;
  o.normals = nrm;
  o.indices = idx;
  o.weights = w;

  // vertexpipe: P[3], [N[3]], indices[k], weights[k - 1], out P[3], [out N[3], out uv[2]].
  const size_t streams = 3 + (normals ? 3 : 0) + k + stored + 3 + (normals ? 5 : 0);
  std::vector<size_t> vp_bytes(streams, f);
  for (size_t j = 0; j < k; ++j) vp_bytes[3 + (normals ? 3 : 0) + j] = n * sizeof(uint16_t);
  VpArrays& v = d->vp;
  v.block = StaggeredStreams(vp_bytes);
  s = 0;
  auto input = [&](Stream<const float>* stream, const std::vector<float>& from) {
    float* p = v.block.get<float>(s++);
    std::copy(from.begin(), from.end(), p);
    *stream = {p, n};
  };
  for (int c = 0; c < 3; ++c) input(&v.in.position[c], m.position[c]);
  if (normals)
    for (int c = 0; c < 3; ++c) input(&v.in.normal[c], m.normal[c]);
  for (uint32_t j = 0; j < k; ++j) {
    uint16_t* p = v.block.get<uint16_t>(s++);
    std::copy(m.index_u16[j].begin(), m.index_u16[j].end(), p);
    v.in.bone_index_u16[j] = {p, n};
  }
  for (uint32_t j = 0; j < stored; ++j) {
    float* p = v.block.get<float>(s++);
    for (size_t i = 0; i < n; ++i) p[i] = storedWeight(m, k, j, i);
    v.in.weight[j] = {p, n};
  }
  for (auto& out : v.out_position) out = v.block.get<float>(s++);
  if (normals) {
    for (auto& out : v.out_normal) out = v.block.get<float>(s++);
    for (auto& out : v.out_uv) out = v.block.get<float>(s++);
  }
  return d;
}

// Palettes as ozz takes them (Float4x4: 16 floats, column-major, 16-byte aligned); a glm::mat4
// has the same layout.
AlignedVector<float> ozzPalette(const std::vector<glm::mat4>& bones) {
  AlignedVector<float> p(16 * bones.size());
  std::memcpy(p.data(), bones.data(), p.size() * sizeof(float));
  return p;
}

// The inverse transpose of each 3x3, in double as vertexpipe's setFrame computes it; ozz reads
// only the 3x3 of joint_inverse_transpose_matrices.
std::vector<glm::mat4> inverseTransposes(const std::vector<glm::mat4>& bones) {
  std::vector<glm::mat4> it;
  for (const glm::mat4& b : bones) {
    const glm::dmat3 m = glm::transpose(glm::inverse(glm::dmat3(glm::mat3(b))));
    glm::mat4 r(1.0f);
    for (int c = 0; c < 3; ++c)
      for (int row = 0; row < 3; ++row) r[c][row] = static_cast<float>(m[c][row]);
    it.push_back(r);
  }
  return it;
}

// The streams a vertexpipe plan for `scene` binds: the case's inputs, the normals only where
// the scene reads them, and the outputs it asks for.
InputStreams planInputs(const SceneDesc& scene, const CaseData& d) {
  InputStreams in = d.vp.in;
  if (scene.texgen == TexGen::kNone && (scene.outputs & kOutputNormal) == 0)
    for (auto& s : in.normal) s = {};
  return in;
}

OutputStreams planOutputs(const SceneDesc& scene, const CaseData& d) {
  OutputStreams out;
  const VpArrays& v = d.vp;
  if ((scene.outputs & kOutputPosition) != 0)
    for (int c = 0; c < 3; ++c) out.position[c] = {v.out_position[c], d.n};
  if ((scene.outputs & kOutputNormal) != 0)
    for (int c = 0; c < 3; ++c) out.normal[c] = {v.out_normal[c], d.n};
  if ((scene.outputs & kOutputTexcoord) != 0)
    for (int c = 0; c < 2; ++c) out.texcoord[c] = {v.out_uv[c], d.n};
  return out;
}

// ---------------------------------------------------------------------------------------------
// The contenders of one case.

// kTraffic: the case's memory traffic alone (roofline.h, widestTraffic), timed as a contender.
enum class Side { kOzz, kVertexpipe, kTraffic };

// Its work (run), calls per sample and per-round times are the Timed part (rounds.h).
struct Contender : Timed {
  std::string name;
  Side side = Side::kOzz;
  bool failed = false;     // a call returned an error (set by run)
  int versus = -1;         // the contender this one's ratio divides by, or -1
  int build = 0;           // ozz: its build (0 sse2, 1 native); vertexpipe: the build it pairs with
  Isa isa = Isa::kScalar;  // vertexpipe's
  int threads = 1;
  std::string not_run;  // non-empty: why this contender could not run (no timing)
};

struct Agreement {
  std::string text;
  bool passed = true;
};

// The outputs compared between contenders: ozz's interleaved array and vertexpipe's streams.
struct Output {
  const char* label;
  int components;
  float* ozz;
  float* const* vp;
  double tolerance;  // relative to the output's largest magnitude
};

// ---------------------------------------------------------------------------------------------
// Timing: the interleaved rounds of rounds.h over the contenders that can run. At a
// cache-resident size each timed sample follows one untimed call of the same contender, so its
// own buffers are the ones in the cache; larger meshes are timed cold.

void runRounds(std::deque<Contender>& cs, const Clock& clock, double budget, bool prewarm,
               size_t* rounds) {
  std::vector<Timed*> active;
  for (Contender& c : cs)
    if (c.not_run.empty()) active.push_back(&c);
  *rounds = bench::runRounds(active, clock, budget, prewarm);
}

// Speed of a relative to b, round by round (b's time over a's).
RatioStats ratio(const Contender& a, const Contender& b) {
  if (!a.not_run.empty() || !b.not_run.empty()) return {};
  return roundRatio(a, b);
}

// ---------------------------------------------------------------------------------------------
// Agreement: the first ozz contender (the SSE2 build, one thread) is run once and kept; every
// other contender is run once and compared with it.

struct Snapshot {
  std::vector<std::vector<float>> values;  // per output, interleaved
  std::vector<double> magnitude;           // per output, max |value|
};

Snapshot takeSnapshot(const std::vector<Output>& outputs, size_t n) {
  Snapshot s;
  for (const Output& o : outputs) {
    const size_t count = n * static_cast<size_t>(o.components);
    s.values.emplace_back(o.ozz, o.ozz + count);
    double m = 0;
    for (size_t i = 0; i < count; ++i) m = std::max(m, std::fabs(static_cast<double>(o.ozz[i])));
    s.magnitude.push_back(m);
  }
  return s;
}

Agreement compare(const Contender& c, const std::vector<Output>& outputs, const Snapshot& ref,
                  size_t n) {
  Agreement a;
  double worst_rel = 0;
  bool within = true;
  char text[64];
  for (size_t k = 0; k < outputs.size(); ++k) {
    const Output& o = outputs[k];
    const std::vector<float>& want = ref.values[k];
    double d = 0;
    for (size_t i = 0; i < n; ++i) {
      for (int comp = 0; comp < o.components; ++comp) {
        const size_t at = i * static_cast<size_t>(o.components) + static_cast<size_t>(comp);
        const float got = c.side == Side::kOzz ? o.ozz[at] : o.vp[comp][i];
        const double diff = std::fabs(static_cast<double>(got) - static_cast<double>(want[at]));
        d = std::isnan(diff) ? INFINITY : std::max(d, diff);
      }
    }
    const double rel = d / std::max(ref.magnitude[k], 1e-30);
    worst_rel = std::max(worst_rel, rel);
    if (!(rel <= o.tolerance)) within = false;  // NaN fails too
    std::snprintf(text, sizeof text, "%s %.1e  ", o.label, d);
    a.text += text;
  }
  a.passed = within && !c.failed;
  std::snprintf(text, sizeof text, "rel %.1e  ", worst_rel);
  a.text += text;
  if (c.failed) {
    a.text += "FAIL (a call returned an error)";
  } else if (!a.passed) {
    std::snprintf(text, sizeof text, "FAIL (above %.0e relative, uv %.0e)", kAgreementTolerance,
                  kUvAgreementTolerance);
    a.text += text;
  } else {
    a.text += "ok";
  }
  return a;
}

// ---------------------------------------------------------------------------------------------
// The run: sizes, cases, tables, summary.

struct SummaryRow {
  int order;  // the case's place in the list
  std::string case_name, pair;
  std::vector<std::string> cells;  // one per size
};

class PeerRun {
 public:
  PeerRun(const Context& context, const OzzPeerOptions& options)
      : context_(context), options_(options) {
    sizes_ = options.sizes;
    if (sizes_.empty()) sizes_.assign(std::begin(kDefaultSizes), std::end(kDefaultSizes));
    if (options.isas.empty()) {
      isas_ = {Isa::kSse41, Isa::kAvx2, Isa::kAvx512};
    } else {
      isas_ = options.isas;
    }
    sides_[0] = &kOzzSideSse2;
    sides_[1] = &kOzzSideNative;
  }

  int run();

 private:
  struct VpRunner {
    Plan plan;
    Binding binding;
  };
  struct HalfJobs {  // one ozz build's job split in two ranges, for the pool
    const OzzSide* side;
    OzzJob* half[2];
    bool* failed;
    static void entry(void* context, size_t i) {
      auto* h = static_cast<HalfJobs*>(context);
      if (h->half[i] != nullptr && !h->side->run(h->half[i])) *h->failed = true;
    }
  };
  struct JobDeleter {
    const OzzSide* side;
    void operator()(OzzJob* j) const { side->destroy(j); }
  };
  using JobPtr = std::unique_ptr<OzzJob, JobDeleter>;

  enum class Kind { kBoneMatrix, kInverseTranspose, kPositions, kFull, kThreads };

  // Why vertexpipe cannot run `isa` here: the CPU, or a build without its kernels.
  static std::string whyNot(Isa isa);
  // What a build needs that this CPU lacks, or empty.
  static std::string missingFeatures(const OzzSide& side);
  // sse4.1 (and scalar) against ozz as it ships, avx2 and avx512 against ozz built for the CPU.
  static int pairedBuild(Isa isa) { return isa == Isa::kAvx2 || isa == Isa::kAvx512 ? 1 : 0; }

  OzzJob* ozzJob(const OzzSide& s, const CaseData& d, const AlignedVector<float>& palette,
                 const AlignedVector<float>* inverse_transposes, size_t first, size_t count);
  VpRunner* vpRunner(Isa isa, const SceneDesc& scene, const FrameConstants& frame,
                     const CaseData& d, std::string* error);
  void runCase(Kind kind, const CaseData& d, const meshdata::Workload& w, size_t size_index);
  void printCase(const std::string& title, const std::deque<Contender>& cs,
                 const std::vector<Agreement>& agreement, size_t n, size_t rounds, bool prewarm,
                 const std::vector<std::pair<int, int>>& extra_pairs);
  void summarise(int order, const std::string& case_name, const std::string& pair,
                 size_t size_index, const std::string& cell);
  void printSummary() const;

  const Context& context_;
  OzzPeerOptions options_;
  std::vector<size_t> sizes_;
  std::vector<Isa> isas_;
  const OzzSide* sides_[2];
  std::vector<JobPtr> jobs_;                        // of the current case
  std::vector<std::unique_ptr<VpRunner>> runners_;  // of the current case
  std::vector<SummaryRow> summary_;
  std::vector<std::string> failures_;  // where and what, for stderr at the end
};

std::string PeerRun::missingFeatures(const OzzSide& s) {
  __builtin_cpu_init();
  const struct {
    uint32_t bit;
    const char* name;
    bool present;
  } features[] = {
      {kOzzSse41, "sse4.1", __builtin_cpu_supports("sse4.1") != 0},
      {kOzzAvx, "avx", __builtin_cpu_supports("avx") != 0},
      {kOzzAvx2, "avx2", __builtin_cpu_supports("avx2") != 0},
      {kOzzFma, "fma", __builtin_cpu_supports("fma") != 0},
      {kOzzAvx512f, "avx512f", __builtin_cpu_supports("avx512f") != 0},
  };
  std::string missing;
  for (const auto& f : features)
    if ((s.features & f.bit) != 0 && !f.present)
      missing += (missing.empty() ? "" : " ") + std::string(f.name);
  return missing;
}

std::string PeerRun::whyNot(Isa isa) {
  __builtin_cpu_init();
  bool cpu = true;
  if (isa == Isa::kSse41) cpu = __builtin_cpu_supports("sse4.1") != 0;
  if (isa == Isa::kAvx2)
    cpu = __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("fma") != 0;
  if (isa == Isa::kAvx512) cpu = __builtin_cpu_supports("avx512f") != 0;
  return cpu ? std::string("this build has no ") + isaName(isa) +
                   " kernels (VERTEXPIPE_SCALAR_ONLY or VERTEXPIPE_ENABLE_AVX512=OFF?)"
             : std::string("this CPU (or its OS) does not run ") + isaName(isa);
}

OzzJob* PeerRun::ozzJob(const OzzSide& s, const CaseData& d, const AlignedVector<float>& palette,
                        const AlignedVector<float>* inverse_transposes, size_t first,
                        size_t count) {
  const OzzArrays& o = d.ozz;
  const size_t k = d.influences;
  OzzJobDesc desc;
  desc.vertex_count = static_cast<int>(count);
  desc.influences = static_cast<int>(k);
  desc.joint_matrices = palette.data();
  desc.joint_inverse_transpose_matrices =
      inverse_transposes != nullptr ? inverse_transposes->data() : nullptr;
  desc.joint_count = palette.size() / 16;
  desc.joint_indices = o.indices + k * first;
  desc.joint_indices_stride = k * sizeof(uint16_t);
  if (k > 1) {
    desc.joint_weights = o.weights + (k - 1) * first;
    desc.joint_weights_stride = (k - 1) * sizeof(float);
  }
  desc.in_positions = o.positions + 3 * first;
  desc.out_positions = o.out_positions + 3 * first;
  if (d.normals) {
    desc.in_normals = o.normals + 3 * first;
    desc.out_normals = o.out_normals + 3 * first;
  }
  OzzJob* job = s.create(desc);
  if (job != nullptr) jobs_.push_back(JobPtr(job, JobDeleter{&s}));
  return job;
}

PeerRun::VpRunner* PeerRun::vpRunner(Isa isa, const SceneDesc& scene, const FrameConstants& frame,
                                     const CaseData& d, std::string* error) {
  auto r = std::make_unique<VpRunner>();
  PlanOptions options;
  options.isa = isa;
  options.honour_environment = false;
  Status s = Plan::create(scene, options, &r->plan);
  if (s) s = r->plan.setFrame(frame);
  if (s) s = r->plan.bind(planInputs(scene, d), planOutputs(scene, d), d.n, &r->binding);
  if (!s) {
    *error = std::string(errorCodeName(s.code)) + " " + s.field + ": " + s.message;
    return nullptr;
  }
  runners_.push_back(std::move(r));
  return runners_.back().get();
}

void PeerRun::runCase(Kind kind, const CaseData& d, const meshdata::Workload& w,
                      size_t size_index) {
  const size_t n = d.n;
  const uint32_t k = d.influences;
  const bool threads = kind == Kind::kThreads;
  const bool full = kind == Kind::kFull;
  const bool it = kind == Kind::kInverseTranspose;

  // Frame: the skinning cases use the bones as they are (ozz's model-space skinning); the full
  // pipeline needs camera space, so ozz gets view * bone (the view folded into its palette, as
  // vertexpipe's setFrame folds it).
  const std::vector<glm::mat4>& bones = w.mesh.palette;
  std::vector<glm::mat4> palette = bones;
  if (full)
    for (glm::mat4& b : palette) b = w.view * b;
  const AlignedVector<float> ozz_palette = ozzPalette(palette);
  const AlignedVector<float> ozz_it = ozzPalette(inverseTransposes(palette));

  SceneDesc scene;
  scene.influences = k;
  scene.bone_count = static_cast<uint32_t>(bones.size());
  scene.index_type = IndexType::kU16;
  scene.weight_mode = WeightMode::kImplicitLast;
  scene.normal_matrix = it ? NormalMatrixMode::kInverseTranspose : NormalMatrixMode::kBoneMatrix;
  scene.precision = Precision::kRefined;
  scene.normalize = false;
  scene.outputs = kOutputPosition | (d.normals && !full ? kOutputNormal : 0u);
  if (full) {
    scene.normalize = true;
    scene.texgen = TexGen::kReflection;
    scene.viewer = Viewer::kLocal;
    scene.texcoord_count = 2;
    scene.outputs = kOutputPosition | kOutputTexcoord;
  }
  FrameConstants frame;
  frame.bones = bones.data();
  frame.bone_count = bones.size();
  frame.view = full ? w.view : glm::mat4(1.0f);
  frame.texture = w.texture;

  std::string title;
  std::string case_name;
  int order = 0;
  switch (kind) {
    case Kind::kBoneMatrix:
      title = "P+N, 4 influences, bone-matrix normals, no normalize (ozz's own case)";
      case_name = "P+N 4 infl, bone-matrix normals";
      order = 0;
      break;
    case Kind::kInverseTranspose:
      title = "P+N, 4 influences, inverse-transpose normals (ozz given inverse-transpose matrices)";
      case_name = "P+N 4 infl, inverse-transpose normals";
      order = 1;
      break;
    case Kind::kPositions:
      title = "P only, " + std::to_string(k) + (k == 1 ? " influence" : " influences");
      case_name = "P only, " + std::to_string(k) + " infl";
      order = 2 + static_cast<int>(k);
      break;
    case Kind::kFull:
      title =
          "full pipeline: ozz P+N (view in its palette) + GLM pass (normalize, local reflection, "
          "2 texture rows -> uv) vs vertexpipe's fused plan; out P + uv";
      case_name = "full pipeline vs ozz + GLM pass";
      order = 7;
      break;
    case Kind::kThreads:
      title =
          "2 threads vs 1, P+N 4 influences, bone-matrix normals (the bench's worker pool: "
          "vertexpipe::runParallel, ozz in two ranges)";
      case_name = "2 threads, P+N 4 infl";
      order = 8;
      break;
  }

  std::unique_ptr<WorkerPool> pool;
  if (threads) pool = std::make_unique<WorkerPool>(2, context_.worker_cpus, context_.pin);
  std::deque<HalfJobs> halves;  // the contenders point to them
  struct TrafficStreams {
    std::vector<const void*> in;
    std::vector<int> in_bytes;
    std::vector<float*> out;
    volatile float sink = 0;  // what the loads read, so that they are not dead
  };
  std::deque<TrafficStreams> traffic_streams;  // the same

  std::deque<Contender> cs;
  int ozz_index[2][2] = {{-1, -1}, {-1, -1}};  // [build][threads - 1]
  for (int b = 0; b < 2; ++b) {
    const OzzSide& s = *sides_[b];
    const std::string base = std::string("ozz ") + s.name;
    const std::string missing = missingFeatures(s);
    for (int t = 1; t <= (threads ? 2 : 1); ++t) {
      Contender c;
      c.name = threads ? base + (t == 1 ? " 1 thread" : " 2 threads") : base;
      c.side = Side::kOzz;
      c.build = b;
      c.threads = t;
      if (!missing.empty()) {
        c.not_run = "NOT RUN: this CPU lacks " + missing + ", which this build was compiled for";
        cs.push_back(std::move(c));
        continue;
      }
      ozz_index[b][t - 1] = static_cast<int>(cs.size());
      cs.push_back(std::move(c));
      Contender& cc = cs.back();
      bool* failed = &cc.failed;
      if (t == 1) {
        OzzJob* job = ozzJob(s, d, ozz_palette, it ? &ozz_it : nullptr, 0, n);
        if (job == nullptr) {
          cc.not_run = "FAIL: ozz's SkinningJob::Validate() refused the job";
          continue;
        }
        const OzzSide* sp = &s;
        float* uv = d.ozz.out_uv;
        const float* p = d.ozz.out_positions;
        const float* nr = d.ozz.out_normals;
        const float* tex = &w.texture[0][0];
        if (full) {
          cc.run = [sp, job, failed, p, nr, tex, uv, n] {
            if (!sp->run(job)) *failed = true;
            sp->post_pass(p, nr, tex, uv, 0, n);
            clobberMemory(uv);
          };
        } else {
          cc.run = [sp, job, failed, p] {
            if (!sp->run(job)) *failed = true;
            clobberMemory(p);
          };
        }
      } else {
        // The split runParallel makes for two jobs: the first half of the 64-vertex blocks.
        const size_t split = std::min(n, (roundUp(n, 64) / 64 / 2) * 64);
        // (A mesh of one block is one range, as runParallel makes it: no empty job for ozz.)
        OzzJob* h0 = split > 0 ? ozzJob(s, d, ozz_palette, nullptr, 0, split) : nullptr;
        OzzJob* h1 = ozzJob(s, d, ozz_palette, nullptr, split, n - split);
        if ((split > 0 && h0 == nullptr) || h1 == nullptr) {
          cc.not_run = "FAIL: ozz's SkinningJob::Validate() refused a half job";
          continue;
        }
        halves.push_back(HalfJobs{&s, {h0, h1}, failed});
        HalfJobs* h = &halves.back();
        WorkerPool* pp = pool.get();
        const float* p = d.ozz.out_positions;
        cc.run = [pp, h, p] {
          WorkerPool::submit(pp, 2, &HalfJobs::entry, h);
          clobberMemory(p);
        };
      }
    }
  }

  for (Isa isa : isas_) {
    const std::string base = std::string("vp ") + isaName(isa);
    const int b = pairedBuild(isa);
    for (int t = 1; t <= (threads ? 2 : 1); ++t) {
      Contender c;
      c.name = threads ? base + (t == 1 ? " 1 thread" : " 2 threads") : base;
      c.side = Side::kVertexpipe;
      c.build = b;
      c.isa = isa;
      c.threads = t;
      c.versus = ozz_index[b][t - 1];
      if (!isaSupported(isa)) {
        c.not_run = "NOT RUN: " + whyNot(isa);
        cs.push_back(std::move(c));
        continue;
      }
      std::string error;
      VpRunner* r = vpRunner(isa, scene, frame, d, &error);
      if (r == nullptr) {
        c.not_run = "FAIL: " + error;
        cs.push_back(std::move(c));
        continue;
      }
      cs.push_back(std::move(c));
      Contender& cc = cs.back();
      bool* failed = &cc.failed;
      const float* p = d.vp.out_position[0];
      if (t == 1) {
        cc.run = [r, failed, p, n] {
          if (!r->plan.run(r->binding, 0, n)) *failed = true;
          clobberMemory(p);
        };
      } else {
        WorkerPool* pp = pool.get();
        cc.run = [r, failed, p, pp] {
          if (!runParallel(r->plan, r->binding, 2, &WorkerPool::submit, pp)) *failed = true;
          clobberMemory(p);
        };
      }
    }
  }

  // The streams vertexpipe's plan reads and writes, read and written and nothing else: how fast
  // any kernel on them could be, beside ozz as the kernels are (the single-thread cases).
  if (!threads) {
    Contender c;
    Isa traffic_isa = Isa::kScalar;
    const TrafficFn traffic = widestTraffic(&traffic_isa);
    c.name = std::string("traffic ") + isaName(traffic_isa);
    c.side = Side::kTraffic;
    c.isa = traffic_isa;
    c.build = ozz_index[1][0] >= 0 ? 1 : 0;
    c.versus = ozz_index[c.build][0];
    traffic_streams.emplace_back();
    TrafficStreams* t = &traffic_streams.back();
    const InputStreams in = planInputs(scene, d);
    const OutputStreams out = planOutputs(scene, d);
    auto read = [t](const void* data, size_t bytes) {
      if (data == nullptr) return;
      t->in.push_back(data);
      t->in_bytes.push_back(static_cast<int>(bytes));
    };
    for (const auto& stream : in.position) read(stream.data, sizeof(float));
    for (const auto& stream : in.normal) read(stream.data, sizeof(float));
    for (const auto& stream : in.bone_index_u16) read(stream.data, sizeof(uint16_t));
    for (const auto& stream : in.weight) read(stream.data, sizeof(float));
    auto write = [t](float* data) {
      if (data != nullptr) t->out.push_back(data);
    };
    for (const auto& stream : out.position) write(stream.data);
    for (const auto& stream : out.normal) write(stream.data);
    for (const auto& stream : out.texcoord) write(stream.data);
    c.run = [t, traffic, n] {
      t->sink = traffic(t->in.data(), t->in_bytes.data(), static_cast<int>(t->in.size()),
                        t->out.data(), static_cast<int>(t->out.size()), n);
      clobberMemory(t->out[0]);
    };
    cs.push_back(std::move(c));
  }

  // Cache-resident when one side's streams fit in half the last-level cache.
  const size_t l3 = context_.machine.l3_bytes != 0 ? context_.machine.l3_bytes : (32u << 20);
  OutputStreams probe_out;
  for (int c = 0; c < 3; ++c) probe_out.position[c] = {d.vp.out_position[c], n};
  if (d.normals)
    for (int c = 0; c < 3; ++c) probe_out.normal[c] = {d.vp.out_normal[c], n};
  const double bytes = bytesPerVertex(d.vp.in, probe_out) * static_cast<double>(n);
  const bool prewarm = bytes <= static_cast<double>(l3) / 2;

  size_t rounds = 0;
  runRounds(cs, context_.clock, options_.budget, prewarm, &rounds);

  // Agreement with the first ozz contender that ran.
  std::vector<Output> outputs;
  outputs.push_back({"P", 3, d.ozz.out_positions, d.vp.out_position, kAgreementTolerance});
  if (full)
    outputs.push_back({"uv", 2, d.ozz.out_uv, d.vp.out_uv, kUvAgreementTolerance});
  else if (d.normals)
    outputs.push_back({"N", 3, d.ozz.out_normals, d.vp.out_normal, kAgreementTolerance});
  std::vector<Agreement> agreement(cs.size());
  int ref = -1;
  for (size_t i = 0; i < cs.size() && ref < 0; ++i)
    if (cs[i].side == Side::kOzz && cs[i].not_run.empty()) ref = static_cast<int>(i);
  if (ref >= 0) {
    cs[ref].run();
    const Snapshot snapshot = takeSnapshot(outputs, n);
    agreement[ref].text = "(the reference)";
    agreement[ref].passed = !cs[ref].failed;
    for (size_t i = 0; i < cs.size(); ++i) {
      if (static_cast<int>(i) == ref || !cs[i].not_run.empty()) continue;
      if (cs[i].side == Side::kTraffic) {
        agreement[i].text = "(memory traffic only: no results)";
        continue;
      }
      cs[i].run();
      agreement[i] = compare(cs[i], outputs, snapshot, n);
    }
  }
  for (size_t i = 0; i < cs.size(); ++i) {
    const std::string where = std::to_string(n) + " vertices, " + case_name + ", " + cs[i].name;
    if (cs[i].not_run.rfind("FAIL", 0) == 0) failures_.push_back(where + ": " + cs[i].not_run);
    if (cs[i].not_run.empty() && !agreement[i].passed)
      failures_.push_back(where + ": " + agreement[i].text);
  }

  // Scaling pairs of the thread case: each contender's 2 threads over its 1 thread.
  std::vector<std::pair<int, int>> extra;
  if (threads)
    for (size_t i = 0; i + 1 < cs.size(); i += 2)
      extra.push_back({static_cast<int>(i + 1), static_cast<int>(i)});

  printCase(title, cs, agreement, n, rounds, prewarm, extra);

  // Summary cells: each vertexpipe contender over its ozz pair (in the thread case the two-thread
  // ones), and in the thread case every contender's scaling.
  auto cell = [&cs](const Contender& a, int versus) -> std::string {
    if (!a.not_run.empty()) return a.not_run.rfind("FAIL", 0) == 0 ? "FAIL" : "NOT RUN";
    if (versus < 0 || !cs[versus].not_run.empty()) return "NOT RUN";
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", ratio(a, cs[versus]).median);
    return text;
  };
  const char* suffix = threads ? " 2 threads" : "";
  for (const Contender& c : cs) {
    if (c.side == Side::kTraffic) {
      summarise(order, case_name, "traffic alone / ozz " + std::string(sides_[c.build]->name),
                size_index, cell(c, c.versus));
      continue;
    }
    if (c.side != Side::kVertexpipe || c.threads != (threads ? 2 : 1)) continue;
    const std::string pair =
        std::string(isaName(c.isa)) + suffix + " / ozz " + sides_[c.build]->name + suffix;
    summarise(order, case_name, pair, size_index, cell(c, c.versus));
  }
  for (auto [a, b] : extra) {
    const Contender& c = cs[a];
    const std::string who = c.side == Side::kVertexpipe
                                ? std::string(isaName(c.isa))
                                : std::string("ozz ") + sides_[c.build]->name;
    summarise(order, case_name, "scaling: " + who + " 2 threads / 1 thread", size_index,
              cell(c, b));
  }

  jobs_.clear();
  runners_.clear();
}

void PeerRun::printCase(const std::string& title, const std::deque<Contender>& cs,
                        const std::vector<Agreement>& agreement, size_t n, size_t rounds,
                        bool prewarm, const std::vector<std::pair<int, int>>& extra_pairs) {
  std::printf("\n== %s\n   %zu vertices, %u bones, %zu interleaved rounds%s\n", title.c_str(), n,
              options_.bones, rounds,
              prewarm ? ", each timed sample after one untimed call (cache-resident)"
                      : ", timed cold (larger than half the L3)");
  std::printf("  %-22s %9s %9s   %-41s  %s\n", "contender", "best", "median",
              "ratio vp/ozz: median [q1, q3]", "agreement with ozz sse2: max |d|");
  std::printf("  %-22s %9s %9s\n", "", "Mvtx/s", "Mvtx/s");
  for (size_t i = 0; i < cs.size(); ++i) {
    const Contender& c = cs[i];
    if (!c.not_run.empty()) {
      std::printf("  %-22s %s\n", c.name.c_str(), c.not_run.c_str());
      continue;
    }
    std::vector<double> t = c.seconds;
    const double best = *std::min_element(t.begin(), t.end());
    const double med = median(t);
    char ratio_text[64] = "";
    if (c.side != Side::kOzz) {
      if (c.versus < 0) {
        std::snprintf(ratio_text, sizeof ratio_text, "(its ozz build did not run)");
      } else {
        const RatioStats r = ratio(c, cs[c.versus]);
        std::snprintf(ratio_text, sizeof ratio_text, "/ %-20s %5.2f [%.2f, %.2f]",
                      cs[c.versus].name.c_str(), r.median, r.q1, r.q3);
      }
    }
    std::printf("  %-22s %9.1f %9.1f   %-41s  %s\n", c.name.c_str(),
                static_cast<double>(n) / best * 1e-6, static_cast<double>(n) / med * 1e-6,
                ratio_text, agreement[i].text.c_str());
  }
  for (auto [a, b] : extra_pairs) {
    if (!cs[a].not_run.empty() || !cs[b].not_run.empty()) continue;
    const RatioStats r = ratio(cs[a], cs[b]);
    std::printf("  scaling %-28s / %-20s %5.2f [%.2f, %.2f]\n", cs[a].name.c_str(),
                cs[b].name.c_str(), r.median, r.q1, r.q3);
  }
  std::fflush(stdout);
}

void PeerRun::summarise(int order, const std::string& case_name, const std::string& pair,
                        size_t size_index, const std::string& cell) {
  auto it = std::find_if(summary_.begin(), summary_.end(), [&](const SummaryRow& r) {
    return r.case_name == case_name && r.pair == pair;
  });
  if (it == summary_.end()) {
    summary_.push_back({order, case_name, pair, std::vector<std::string>(sizes_.size(), "-")});
    it = summary_.end() - 1;
  }
  it->cells[size_index] = cell;
}

void PeerRun::printSummary() const {
  std::vector<SummaryRow> rows = summary_;
  std::stable_sort(rows.begin(), rows.end(),
                   [](const SummaryRow& a, const SummaryRow& b) { return a.order < b.order; });
  std::printf(
      "\n== summary: vertexpipe / ozz, median over rounds of the per-round speed ratio (> 1: "
      "vertexpipe faster)\n");
  std::printf("  %-38s %-44s", "case", "pair");
  for (size_t n : sizes_) std::printf(" %9zu", n);
  std::printf("\n");
  std::string last;
  for (const SummaryRow& r : rows) {
    std::printf("  %-38s %-44s", r.case_name == last ? "" : r.case_name.c_str(), r.pair.c_str());
    for (const std::string& c : r.cells) std::printf(" %9s", c.c_str());
    std::printf("\n");
    last = r.case_name;
  }
}

int PeerRun::run() {
  std::printf("\n== --peer ozz: ozz-animation %s SkinningJob, in this process, on the same data\n",
              VERTEXPIPE_BENCH_OZZ_VERSION);
  for (const OzzSide* s : sides_) {
    const std::string missing = missingFeatures(*s);
    std::printf("   ozz %-7s %-28s %s%s\n", s->name,
                std::strcmp(s->name, "sse2") == 0 ? "(default x86-64 flags)" : "(-march=native)",
                s->simd, missing.empty() ? "" : ("; NOT RUN: this CPU lacks " + missing).c_str());
  }
  std::printf(
      "   pairs: vertexpipe sse4.1 (and scalar) with ozz sse2, avx2 and avx512 with ozz "
      "native\n");
  std::vector<std::string> not_run;
  for (Isa isa : isas_)
    if (!isaSupported(isa)) not_run.push_back(std::string(isaName(isa)) + ": " + whyNot(isa));
  for (const std::string& line : not_run) std::printf("   NOT RUN: vertexpipe %s\n", line.c_str());
  std::fflush(stdout);

  for (size_t si = 0; si < sizes_.size(); ++si) {
    const size_t n = sizes_[si];
    std::printf("\n######## %zu vertices, %u bones, one core%s\n", n, options_.bones,
                context_.pin ? "" : " (not pinned)");
    const meshdata::Workload w = meshdata::skinnedScene(n, options_.bones, 4);
    {
      const std::unique_ptr<CaseData> d = makeCaseData(w.mesh, 4, true);
      runCase(Kind::kBoneMatrix, *d, w, si);
      runCase(Kind::kInverseTranspose, *d, w, si);
      runCase(Kind::kFull, *d, w, si);
      runCase(Kind::kThreads, *d, w, si);
    }
    for (uint32_t k : {1u, 2u, 4u}) {
      const std::unique_ptr<CaseData> d = makeCaseData(w.mesh, k, false);
      runCase(Kind::kPositions, *d, w, si);
    }
  }
  printSummary();
  for (const std::string& line : not_run) std::printf("NOT RUN: vertexpipe %s\n", line.c_str());
  if (!failures_.empty()) {
    std::fflush(stdout);
    for (const std::string& f : failures_) std::fprintf(stderr, "FAIL: %s\n", f.c_str());
    std::fprintf(stderr,
                 "vertexpipe-bench --peer ozz: %zu contender(s) failed or disagree with ozz\n",
                 failures_.size());
    return 1;
  }
  return 0;
}

}  // namespace

int runOzzPeer(const Context& context, const OzzPeerOptions& options) {
  PeerRun run(context, options);
  return run.run();
}

}  // namespace vertexpipe::bench
