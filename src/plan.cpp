// SPDX-License-Identifier: MIT
// The plan: everything between the public API and the per-ISA stages. create() validates the
// scene and picks its stages (src/pipeline.cpp); setFrame() prepares the palette; bind() checks
// the streams once; run() only checks the range, sets MXCSR and runs the pipeline.
#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include "cpu.h"
#include "kernels/stage_table.h"
#include "pipeline.h"
#include "plan_streams.h"
#include "vertexpipe/vertexpipe.h"

#if defined(__SSE__) || defined(_M_X64)
#include <xmmintrin.h>
#define VERTEXPIPE_HAVE_MXCSR 1
#endif

namespace vertexpipe {
namespace {

using kernels::NormalSource;

constexpr uint32_t kKnownOutputs = kOutputPosition | kOutputClip | kOutputNormal | kOutputTexcoord;

constexpr Status fail(ErrorCode code, const char* field, const char* message, uint64_t value = 0) {
  return Status{code, field, message, value};
}

constexpr Status kOkStatus{};

// ---------------------------------------------------------------------------------------------
// Stream catalogue. Status fields must be static strings, so every stream's name and the
// message naming it as the other side of an overlap are literals built here once.

struct StreamName {
  const char* field;
  const char* overlap;  // message when an output overlaps this stream
};
#define VERTEXPIPE_STREAM_NAME(s) \
  { s, "overlaps " s }

constexpr StreamName kInPosition[3] = {VERTEXPIPE_STREAM_NAME("in.position[0]"),
                                       VERTEXPIPE_STREAM_NAME("in.position[1]"),
                                       VERTEXPIPE_STREAM_NAME("in.position[2]")};
constexpr StreamName kInNormal[3] = {VERTEXPIPE_STREAM_NAME("in.normal[0]"),
                                     VERTEXPIPE_STREAM_NAME("in.normal[1]"),
                                     VERTEXPIPE_STREAM_NAME("in.normal[2]")};
constexpr StreamName kInTexcoord[2] = {VERTEXPIPE_STREAM_NAME("in.texcoord[0]"),
                                       VERTEXPIPE_STREAM_NAME("in.texcoord[1]")};
constexpr StreamName kInIndexU8[4] = {
    VERTEXPIPE_STREAM_NAME("in.bone_index_u8[0]"), VERTEXPIPE_STREAM_NAME("in.bone_index_u8[1]"),
    VERTEXPIPE_STREAM_NAME("in.bone_index_u8[2]"), VERTEXPIPE_STREAM_NAME("in.bone_index_u8[3]")};
constexpr StreamName kInIndexU16[4] = {
    VERTEXPIPE_STREAM_NAME("in.bone_index_u16[0]"), VERTEXPIPE_STREAM_NAME("in.bone_index_u16[1]"),
    VERTEXPIPE_STREAM_NAME("in.bone_index_u16[2]"), VERTEXPIPE_STREAM_NAME("in.bone_index_u16[3]")};
constexpr StreamName kInWeight[4] = {
    VERTEXPIPE_STREAM_NAME("in.weight[0]"), VERTEXPIPE_STREAM_NAME("in.weight[1]"),
    VERTEXPIPE_STREAM_NAME("in.weight[2]"), VERTEXPIPE_STREAM_NAME("in.weight[3]")};
constexpr StreamName kOutPosition[3] = {VERTEXPIPE_STREAM_NAME("out.position[0]"),
                                        VERTEXPIPE_STREAM_NAME("out.position[1]"),
                                        VERTEXPIPE_STREAM_NAME("out.position[2]")};
constexpr StreamName kOutClip[4] = {
    VERTEXPIPE_STREAM_NAME("out.clip[0]"), VERTEXPIPE_STREAM_NAME("out.clip[1]"),
    VERTEXPIPE_STREAM_NAME("out.clip[2]"), VERTEXPIPE_STREAM_NAME("out.clip[3]")};
constexpr StreamName kOutNormal[3] = {VERTEXPIPE_STREAM_NAME("out.normal[0]"),
                                      VERTEXPIPE_STREAM_NAME("out.normal[1]"),
                                      VERTEXPIPE_STREAM_NAME("out.normal[2]")};
constexpr StreamName kOutTexcoord[4] = {
    VERTEXPIPE_STREAM_NAME("out.texcoord[0]"), VERTEXPIPE_STREAM_NAME("out.texcoord[1]"),
    VERTEXPIPE_STREAM_NAME("out.texcoord[2]"), VERTEXPIPE_STREAM_NAME("out.texcoord[3]")};
#undef VERTEXPIPE_STREAM_NAME

// One stream, type-erased for the checks.
struct StreamRef {
  const void* data;
  size_t size;
  size_t element_bytes;
  size_t stride;  // bytes, 0 for packed
  const StreamName* name;
  bool needed;

  size_t step() const { return stride == 0 ? element_bytes : stride; }
  // One past the last byte of element vertex_count - 1 (vertex_count > 0, checked to fit).
  uintptr_t end(size_t vertex_count) const {
    return reinterpret_cast<uintptr_t>(data) + (vertex_count - 1) * step() + element_bytes;
  }
};

constexpr size_t kMaxStreams = 3 + 3 + 2 + 4 + 4 + 4 + 3 + 4 + 3 + 4;

class StreamList {
 public:
  template <class T>
  void add(const Stream<T>& s, const StreamName& name, bool needed) {
    refs_[count_++] = StreamRef{s.data, s.size, sizeof(T), s.stride, &name, needed};
  }
  const StreamRef* begin() const { return refs_; }
  const StreamRef* end() const { return refs_ + count_; }

 private:
  StreamRef refs_[kMaxStreams] = {};
  size_t count_ = 0;
};

// The streams the scene needs, from the one rule MeshBuffers uses too (stream_rules.cpp).
void addInputs(const SceneDesc& scene, const InputStreams& in, StreamList* list) {
  const StreamSet::Inputs need = requiredStreams(scene).in;
  for (int c = 0; c < 3; ++c) list->add(in.position[c], kInPosition[c], need.position[c]);
  for (int c = 0; c < 3; ++c) list->add(in.normal[c], kInNormal[c], need.normal[c]);
  for (int c = 0; c < 2; ++c) list->add(in.texcoord[c], kInTexcoord[c], need.texcoord[c]);
  for (int j = 0; j < 4; ++j) list->add(in.bone_index_u8[j], kInIndexU8[j], need.bone_index_u8[j]);
  for (int j = 0; j < 4; ++j) {
    list->add(in.bone_index_u16[j], kInIndexU16[j], need.bone_index_u16[j]);
  }
  for (int j = 0; j < 4; ++j) list->add(in.weight[j], kInWeight[j], need.weight[j]);
}

void addOutputs(const SceneDesc& scene, const OutputStreams& out, StreamList* list) {
  const StreamSet::Outputs need = requiredStreams(scene).out;
  for (int c = 0; c < 3; ++c) list->add(out.position[c], kOutPosition[c], need.position[c]);
  for (int c = 0; c < 4; ++c) list->add(out.clip[c], kOutClip[c], need.clip[c]);
  for (int c = 0; c < 3; ++c) list->add(out.normal[c], kOutNormal[c], need.normal[c]);
  for (int c = 0; c < 4; ++c) list->add(out.texcoord[c], kOutTexcoord[c], need.texcoord[c]);
}

// Presence and length of every stream, in catalogue order (so the first bad field is reported).
Status checkList(const StreamList& list, size_t vertex_count) {
  for (const StreamRef& s : list) {
    if (!s.needed) {
      if (s.data != nullptr || s.size != 0) {
        return fail(ErrorCode::kUnexpectedStream, s.name->field,
                    "stream given that the scene does not use (leave it empty)", s.size);
      }
      continue;
    }
    if (s.data == nullptr) {
      return fail(ErrorCode::kNullStream, s.name->field, "stream the scene needs is null");
    }
    if (s.size < vertex_count) {
      return fail(ErrorCode::kShortStream, s.name->field,
                  "stream holds fewer elements than the vertex count", s.size);
    }
    if (s.stride != 0 && (s.stride % s.element_bytes != 0)) {
      return fail(ErrorCode::kInvalidStride, s.name->field,
                  "stride is not a multiple of the element size (0 means packed)", s.stride);
    }
    // The library reads within [data, data + (size - 1) * stride + element_bytes): that range
    // must exist.
    const uintptr_t begin = reinterpret_cast<uintptr_t>(s.data);
    const size_t elements = s.size;
    if (elements > 0 && ((elements - 1) > (SIZE_MAX - s.element_bytes) / s.step() ||
                         begin > UINTPTR_MAX - ((elements - 1) * s.step() + s.element_bytes))) {
      return fail(ErrorCode::kSizeOverflow, s.name->field,
                  "the stream's elements do not fit in the address space", elements);
    }
  }
  return kOkStatus;
}

// Whether an element of one stream shares a byte with an element of the other, among the
// elements a run touches, [0, vertex_count). Streams with one stride interleave without
// touching when their elements sit at different offsets within the stride; streams with
// different strides count as overlapping wherever their spans do.
bool overlaps(const StreamRef& a, const StreamRef& b, size_t vertex_count) {
  const uintptr_t a0 = reinterpret_cast<uintptr_t>(a.data);
  const uintptr_t b0 = reinterpret_cast<uintptr_t>(b.data);
  if (!(a0 < b.end(vertex_count) && b0 < a.end(vertex_count))) return false;
  const size_t stride = a.step();
  if (stride != b.step()) return true;
  // Offsets within one stride: a's element covers [0, ea), b's [d, d + eb) modulo the stride.
  const size_t d = (b0 >= a0 ? b0 - a0 : stride - (a0 - b0) % stride) % stride;
  return d < a.element_bytes || d + b.element_bytes > stride;
}

// Every needed output against every needed input and every other needed output. Only the
// elements a run touches count: [0, vertex_count).
Status checkAliasing(const StreamList& inputs, const StreamList& outputs, size_t vertex_count) {
  if (vertex_count == 0) return kOkStatus;
  for (const StreamRef* o = outputs.begin(); o != outputs.end(); ++o) {
    if (!o->needed) continue;
    for (const StreamRef& i : inputs) {
      if (i.needed && overlaps(*o, i, vertex_count)) {
        return fail(ErrorCode::kAliasing, o->name->field, i.name->overlap);
      }
    }
    for (const StreamRef* p = outputs.begin(); p != o; ++p) {
      if (p->needed && overlaps(*o, *p, vertex_count)) {
        return fail(ErrorCode::kAliasing, o->name->field, p->name->overlap);
      }
    }
  }
  return kOkStatus;
}

// ---------------------------------------------------------------------------------------------
// Frame preparation, in double: the fold V * B and the normal matrix both lose less when
// rounded to float once at the end.

struct Affine {
  double m[3][4];  // rows of the upper 3x4
};

Affine affineOf(const glm::mat4& a) {
  Affine r;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) r.m[row][col] = a[col][row];  // glm is m[column][row]
  }
  return r;
}

// a * b for affine matrices (implicit last row 0 0 0 1).
Affine multiply(const Affine& a, const Affine& b) {
  Affine r;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) {
      double s = col == 3 ? a.m[row][3] : 0.0;
      for (int k = 0; k < 3; ++k) s += a.m[row][k] * b.m[k][col];
      r.m[row][col] = s;
    }
  }
  return r;
}

// Writes one palette record: the 3x4 rows, then (with_normal_rows) the normal-matrix rows
// padded with a zero.
void writeRecord(const Affine& m, NormalMatrixMode mode, bool with_normal_rows, float* record) {
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) {
      record[row * 4 + col] = static_cast<float>(m.m[row][col]);
    }
  }
  if (!with_normal_rows) return;
  double n[3][3];
  if (mode == NormalMatrixMode::kBoneMatrix) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) n[r][c] = m.m[r][c];
    }
  } else {
    // The inverse transpose is cofactor / det. The cofactor matrix alone points the normals
    // the same way and stays finite when det is 0 or tiny (a bone scaled to zero), so it is
    // the fallback whenever the inverse is not representable in float.
    const auto& a = m.m;
    double cof[3][3];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        const int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
        cof[r][c] = a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1];
      }
    }
    const double det = a[0][0] * cof[0][0] + a[0][1] * cof[0][1] + a[0][2] * cof[0][2];
    bool use_cofactor = det == 0.0;
    for (int r = 0; r < 3 && !use_cofactor; ++r) {
      for (int c = 0; c < 3; ++c) {
        n[r][c] = cof[r][c] / det;
        if (std::fabs(n[r][c]) > static_cast<double>(FLT_MAX)) use_cofactor = true;
      }
    }
    if (use_cofactor) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) n[r][c] = cof[r][c];
      }
    }
  }
  float* nm = record + kernels::kNormalRowsOffset;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) nm[r * 4 + c] = static_cast<float>(n[r][c]);
    nm[r * 4 + 3] = 0.0f;
  }
}

void writeRows(const glm::mat4& m, float* rows) {
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) rows[row * 4 + col] = m[col][row];
  }
}

// ---------------------------------------------------------------------------------------------
// MXCSR: the kernels' results must not depend on the caller's floating-point state, so run()
// sets a known state (round to nearest, exceptions masked, FTZ/DAZ per precision) and puts the
// caller's back afterwards, sticky flags included.

#if defined(VERTEXPIPE_HAVE_MXCSR)
constexpr unsigned kMxcsrDefault = 0x1F80;  // all exceptions masked, round to nearest
constexpr unsigned kMxcsrFtzDaz = 0x8040;   // flush-to-zero (bit 15), denormals-are-zero (bit 6)

class ScopedMxcsr {
 public:
  explicit ScopedMxcsr(bool flush_denormals) : saved_(_mm_getcsr()) {
    const unsigned wanted = kMxcsrDefault | (flush_denormals ? kMxcsrFtzDaz : 0u);
    if ((saved_ & ~0x3Fu) != wanted) _mm_setcsr(wanted);
  }
  ~ScopedMxcsr() { _mm_setcsr(saved_); }
  ScopedMxcsr(const ScopedMxcsr&) = delete;
  ScopedMxcsr& operator=(const ScopedMxcsr&) = delete;

 private:
  unsigned saved_;
};
#else
class ScopedMxcsr {
 public:
  explicit ScopedMxcsr(bool) {}
};
#endif

std::atomic<uint64_t> g_next_plan_id{1};

const SceneDesc kDefaultScene{};

const char* normalMatrixName(NormalMatrixMode m) {
  return m == NormalMatrixMode::kBoneMatrix ? "bone-matrix" : "inverse-transpose";
}
const char* viewerName(Viewer v) { return v == Viewer::kOrthogonal ? "orthogonal" : "local"; }
const char* handednessName(Handedness h) { return h == Handedness::kRight ? "right" : "left"; }

// Appends printf-style text to a fixed buffer; truncates rather than overflows.
class LineWriter {
 public:
  LineWriter(char* buffer, size_t capacity) : buffer_(buffer), capacity_(capacity) {
    buffer_[0] = '\0';
  }
#if defined(__GNUC__)
  __attribute__((format(printf, 2, 3)))
#endif
  void
  append(const char* format, ...) {
    if (length_ + 1 >= capacity_) return;
    va_list args;
    va_start(args, format);
    const int n = std::vsnprintf(buffer_ + length_, capacity_ - length_, format, args);
    va_end(args);
    if (n > 0) length_ = std::min(capacity_ - 1, length_ + static_cast<size_t>(n));
  }

 private:
  char* buffer_;
  size_t capacity_;
  size_t length_ = 0;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Scene validation.

namespace detail {

Status validateScene(const SceneDesc& s) {
  if (s.influences > 4) {
    return fail(ErrorCode::kInvalidScene, "scene.influences", "must be 0..4", s.influences);
  }
  if (static_cast<unsigned>(s.weight_mode) > static_cast<unsigned>(WeightMode::kImplicitLast)) {
    return fail(ErrorCode::kInvalidScene, "scene.weight_mode", "unknown WeightMode",
                static_cast<uint64_t>(s.weight_mode));
  }
  if (static_cast<unsigned>(s.index_type) > static_cast<unsigned>(IndexType::kU16)) {
    return fail(ErrorCode::kInvalidScene, "scene.index_type", "unknown IndexType",
                static_cast<uint64_t>(s.index_type));
  }
  if (s.influences == 0) {
    if (s.bone_count != 0) {
      return fail(ErrorCode::kInvalidScene, "scene.bone_count",
                  "must be 0 without skinning (influences == 0)", s.bone_count);
    }
  } else {
    const uint32_t max_bones = s.index_type == IndexType::kU8 ? 256u : 65536u;
    if (s.bone_count == 0 || s.bone_count > max_bones) {
      return fail(ErrorCode::kInvalidScene, "scene.bone_count",
                  s.index_type == IndexType::kU8 ? "must be 1..256 with uint8 indices"
                                                 : "must be 1..65536 with uint16 indices",
                  s.bone_count);
    }
  }
  if (static_cast<unsigned>(s.normal_matrix) >
      static_cast<unsigned>(NormalMatrixMode::kBoneMatrix)) {
    return fail(ErrorCode::kInvalidScene, "scene.normal_matrix", "unknown NormalMatrixMode",
                static_cast<uint64_t>(s.normal_matrix));
  }
  if (static_cast<unsigned>(s.texgen) > static_cast<unsigned>(TexGen::kSphereMap)) {
    return fail(ErrorCode::kInvalidScene, "scene.texgen", "unknown TexGen",
                static_cast<uint64_t>(s.texgen));
  }
  if (static_cast<unsigned>(s.viewer) > static_cast<unsigned>(Viewer::kOrthogonal)) {
    return fail(ErrorCode::kInvalidScene, "scene.viewer", "unknown Viewer",
                static_cast<uint64_t>(s.viewer));
  }
  if (static_cast<unsigned>(s.handedness) > static_cast<unsigned>(Handedness::kRight)) {
    return fail(ErrorCode::kInvalidScene, "scene.handedness", "unknown Handedness",
                static_cast<uint64_t>(s.handedness));
  }
  if (s.texcoord_count < 2 || s.texcoord_count > 4) {
    return fail(ErrorCode::kInvalidScene, "scene.texcoord_count", "must be 2, 3 or 4",
                s.texcoord_count);
  }
  if (s.projected && s.texgen == TexGen::kNone) {
    return fail(ErrorCode::kInvalidScene, "scene.projected",
                "projected texcoords need a texgen mode (texgen is kNone)");
  }
  if (s.divide_per_vertex && !s.projected) {
    return fail(ErrorCode::kInvalidScene, "scene.divide_per_vertex",
                "divide_per_vertex needs projected");
  }
  if (s.outputs == 0) {
    return fail(ErrorCode::kInvalidScene, "scene.outputs", "no output requested");
  }
  if ((s.outputs & ~kKnownOutputs) != 0) {
    return fail(ErrorCode::kInvalidScene, "scene.outputs", "unknown Output bits",
                s.outputs & ~kKnownOutputs);
  }
  const bool texcoord_out = (s.outputs & kOutputTexcoord) != 0;
  if (texcoord_out && s.texgen == TexGen::kNone) {
    return fail(ErrorCode::kInvalidScene, "scene.texgen",
                "kOutputTexcoord needs a texgen mode (texgen is kNone)");
  }
  // A texgen whose result is never written would be wasted work, and is usually a forgotten
  // output bit: reject it rather than guess.
  if (!texcoord_out && s.texgen != TexGen::kNone) {
    return fail(ErrorCode::kInvalidScene, "scene.outputs",
                "texgen is set but kOutputTexcoord is not requested");
  }
  if (static_cast<unsigned>(s.precision) > static_cast<unsigned>(Precision::kDeterministic)) {
    return fail(ErrorCode::kInvalidScene, "scene.precision", "unknown Precision",
                static_cast<uint64_t>(s.precision));
  }
  if (static_cast<unsigned>(s.bounds) > static_cast<unsigned>(BoundsSpace::kCamera)) {
    return fail(ErrorCode::kInvalidScene, "scene.bounds", "unknown BoundsSpace",
                static_cast<uint64_t>(s.bounds));
  }
  return kOkStatus;
}

uint32_t storedWeights(const SceneDesc& scene) {
  if (scene.influences == 0) return 0;
  return scene.weight_mode == WeightMode::kImplicitLast ? scene.influences - 1 : scene.influences;
}

Status checkInputs(const SceneDesc& scene, const InputStreams& in, size_t vertex_count) {
  StreamList inputs;
  addInputs(scene, in, &inputs);
  return checkList(inputs, vertex_count);
}

Status checkStreams(const SceneDesc& scene, const InputStreams& in, const OutputStreams& out,
                    size_t vertex_count) {
  StreamList inputs, outputs;
  addInputs(scene, in, &inputs);
  addOutputs(scene, out, &outputs);
  if (Status s = checkList(inputs, vertex_count); !s) return s;
  if (Status s = checkList(outputs, vertex_count); !s) return s;
  return checkAliasing(inputs, outputs, vertex_count);
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Plan.

namespace {

// The palette layout a pose is prepared for: plans that agree on it can share poses.
struct PaletteLayout {
  uint32_t bone_count = 0;
  NormalSource source = NormalSource::kNone;
  NormalMatrixMode mode = NormalMatrixMode::kInverseTranspose;  // kInverseTranspose unless normals
  bool operator==(const PaletteLayout& o) const {
    return bone_count == o.bone_count && source == o.source && mode == o.mode;
  }
  int recordStride() const { return kernels::recordStride(source); }
  size_t paletteFloats() const { return size_t{bone_count} * recordStride(); }
};

PaletteLayout paletteLayout(const SceneDesc& scene, const detail::StageKey& key) {
  PaletteLayout layout;
  layout.bone_count = scene.influences > 0 ? scene.bone_count : 0;
  layout.source = key.normal_source;
  if (key.normal_source != NormalSource::kNone) layout.mode = scene.normal_matrix;
  return layout;
}

}  // namespace

struct Pose::Impl {
  kernels::FrameData frame;
  float* palette = nullptr;  // 64-byte aligned, owned
  size_t palette_floats = 0;
  PaletteLayout layout;
  bool ready = false;

  ~Impl() { release(); }
  void release() {
    if (palette != nullptr) ::operator delete (palette, std::align_val_t{64});
    palette = nullptr;
    palette_floats = 0;
  }
};

Pose::Pose() = default;
Pose::~Pose() { delete impl_; }
Pose::Pose(Pose&& other) noexcept : impl_(other.impl_) { other.impl_ = nullptr; }
Pose& Pose::operator=(Pose&& other) noexcept {
  if (this != &other) {
    delete impl_;
    impl_ = other.impl_;
    other.impl_ = nullptr;
  }
  return *this;
}
bool Pose::ready() const { return impl_ != nullptr && impl_->ready; }

namespace {

// Gives `pose` storage for `layout`'s palette (allocating only if it has less). On failure the
// pose is unchanged.
Status reservePose(const PaletteLayout& layout, Pose::Impl** pose) {
  if (*pose == nullptr) {
    *pose = new (std::nothrow) Pose::Impl;
    if (*pose == nullptr) return fail(ErrorCode::kOutOfMemory, "pose", "cannot allocate the pose");
  }
  Pose::Impl& p = **pose;
  const size_t floats = layout.paletteFloats();
  if (floats > p.palette_floats) {
    auto* palette = static_cast<float*>(
        ::operator new (floats * sizeof(float), std::align_val_t{64}, std::nothrow));
    if (palette == nullptr) {
      return fail(ErrorCode::kOutOfMemory, "scene.bone_count",
                  "cannot allocate the palette storage", layout.bone_count);
    }
    // The records' padding is loaded by the wide lanes (and discarded): keep it defined.
    std::memset(palette, 0, floats * sizeof(float));
    p.release();
    p.palette = palette;
    p.palette_floats = floats;
  }
  return kOkStatus;
}

}  // namespace

struct Plan::Impl {
  SceneDesc scene;
  Isa isa = Isa::kScalar;
  detail::Pipeline pipeline;
  PaletteLayout layout;
  bool flush_denormals = false;
  uint64_t id = 0;
  Pose own_pose;  // setFrame() and run(binding, ...)
  char description[384] = {};
};

Plan::Plan() = default;
Plan::~Plan() { delete impl_; }
Plan::Plan(Plan&& other) noexcept : impl_(other.impl_) { other.impl_ = nullptr; }
Plan& Plan::operator=(Plan&& other) noexcept {
  if (this != &other) {
    delete impl_;
    impl_ = other.impl_;
    other.impl_ = nullptr;
  }
  return *this;
}

namespace {

Status chooseIsa(const PlanOptions& options, Isa* chosen) {
  if (static_cast<unsigned>(options.isa) > static_cast<unsigned>(Isa::kAvx512)) {
    return fail(ErrorCode::kIsaUnavailable, "options.isa", "unknown Isa",
                static_cast<uint64_t>(options.isa));
  }
  Isa wanted = options.isa;
  const char* field = "options.isa";
  if (wanted == Isa::kAuto && options.honour_environment) {
    const char* env = std::getenv("VERTEXPIPE_ISA");
    if (env != nullptr && env[0] != '\0') {
      field = "VERTEXPIPE_ISA";
      if (!parseIsa(env, &wanted)) {
        return fail(ErrorCode::kIsaUnavailable, field,
                    "unknown ISA name (scalar, sse4.1, avx2, avx512, auto)");
      }
    }
  }
  if (wanted == Isa::kAuto) wanted = bestIsa();
  const kernels::StageTable* table = detail::stageTable(wanted);
  if (table == nullptr) {
    return fail(ErrorCode::kIsaUnavailable, field, "ISA not built into this library",
                static_cast<uint64_t>(wanted));
  }
  if (!detail::cpuRunsIsa(wanted)) {
    return fail(ErrorCode::kIsaUnavailable, field, "ISA not supported by this CPU or OS",
                static_cast<uint64_t>(wanted));
  }
  // Link self-check: a table compiled for another ISA here means the build mixed up its
  // object files, and running it could fault on this CPU.
  if (table->isa != wanted) {
    return fail(ErrorCode::kIsaUnavailable, field, "kernel table reports another ISA (build error)",
                static_cast<uint64_t>(table->isa));
  }
  *chosen = wanted;
  return kOkStatus;
}

void describePlan(const Plan::Impl& p, char* buffer, size_t capacity) {
  const SceneDesc& s = p.scene;
  const detail::StageKey& k = p.pipeline.key;
  LineWriter line(buffer, capacity);
  const auto canonical = static_cast<Precision>(k.precision);
  line.append("%s %s", isaName(p.isa), precisionName(canonical));
  if (canonical != s.precision) {
    line.append(" (%s requested; no stage needs a root)", precisionName(s.precision));
  }
  line.append(":");
  if (s.influences == 0) {
    line.append(" no-skin(world)");
  } else {
    line.append(
        " skin%u(%s,%s,%u bones)", s.influences, s.index_type == IndexType::kU16 ? "u16" : "u8",
        s.weight_mode == WeightMode::kImplicitLast ? "implicit-last" : "explicit", s.bone_count);
  }
  if (k.normal_source == NormalSource::kNone) {
    line.append(" no-normal");
  } else {
    line.append(" normal(%s)%s", normalMatrixName(s.normal_matrix),
                k.normalize ? "+normalize" : "");
  }
  switch (s.texgen) {
    case TexGen::kNone:
      line.append(" no-texgen");
      break;
    case TexGen::kPassThrough:
      line.append(" texgen(pass-through)");
      break;
    case TexGen::kCameraSpaceNormal:
      line.append(" texgen(camera-normal)");
      break;
    case TexGen::kCameraSpacePosition:
      line.append(" texgen(camera-position)");
      break;
    case TexGen::kReflection:
      line.append(" texgen(reflect,%s,%s)", viewerName(s.viewer), handednessName(s.handedness));
      break;
    case TexGen::kSphereMap:
      line.append(" texgen(reflect,%s,%s)+sphere-map", viewerName(s.viewer),
                  handednessName(s.handedness));
      break;
  }
  if (s.texgen != TexGen::kNone) {
    line.append(" texmatrix(%u%s%s)", s.texcoord_count, s.projected ? ",projected" : "",
                s.divide_per_vertex ? ",divide-per-vertex" : "");
  }
  if ((s.outputs & kOutputClip) != 0) line.append(" clip");
  if (k.bounds) line.append(" bounds(camera)");
  line.append(" out:");
  const char* separator = "";
  const struct {
    uint32_t bit;
    const char* name;
  } kOutputs[] = {{kOutputPosition, "position"},
                  {kOutputClip, "clip"},
                  {kOutputNormal, "normal"},
                  {kOutputTexcoord, "texcoord"}};
  for (const auto& o : kOutputs) {
    if ((s.outputs & o.bit) != 0) {
      line.append("%s%s", separator, o.name);
      separator = ",";
    }
  }
}

}  // namespace

Status Plan::create(const SceneDesc& scene, const PlanOptions& options, Plan* out) {
  if (out == nullptr) return fail(ErrorCode::kInvalidScene, "out", "null Plan pointer");
  if (Status s = detail::validateScene(scene); !s) return s;
  Isa isa = Isa::kScalar;
  if (Status s = chooseIsa(options, &isa); !s) return s;

  const detail::StageKey key = detail::stageKey(scene);
  const detail::Pipeline pipeline = detail::makePipeline(*detail::stageTable(isa), key, scene);

  Impl* impl = new (std::nothrow) Impl;
  if (impl == nullptr) return fail(ErrorCode::kOutOfMemory, "plan", "cannot allocate the plan");
  impl->scene = scene;
  impl->isa = isa;
  impl->pipeline = pipeline;
  impl->layout = paletteLayout(scene, key);
  // The plan's own pose gets its storage now, so that setFrame() never allocates.
  if (Status s = reservePose(impl->layout, &impl->own_pose.impl_); !s) {
    delete impl;
    return s;
  }
  impl->flush_denormals =
      scene.precision == Precision::kFast || scene.precision == Precision::kRefined;
  impl->id = g_next_plan_id.fetch_add(1, std::memory_order_relaxed);
  describePlan(*impl, impl->description, sizeof(impl->description));

  delete out->impl_;
  out->impl_ = impl;
  return kOkStatus;
}

Status Plan::prepare(const FrameConstants& frame, Pose* pose) const {
  if (impl_ == nullptr) return fail(ErrorCode::kPlanNotReady, "plan", "create() has not succeeded");
  if (pose == nullptr) return fail(ErrorCode::kInvalidFrame, "pose", "null Pose pointer");
  const SceneDesc& scene = impl_->scene;
  if (scene.influences > 0) {
    if (frame.bones == nullptr) {
      return fail(ErrorCode::kInvalidFrame, "frame.bones", "null palette for a skinned scene");
    }
    if (frame.bone_count != scene.bone_count) {
      return fail(ErrorCode::kInvalidFrame, "frame.bone_count", "must equal scene.bone_count",
                  frame.bone_count);
    }
  } else {
    if (frame.bones != nullptr || frame.bone_count != 0) {
      return fail(ErrorCode::kInvalidFrame,
                  frame.bones != nullptr ? "frame.bones" : "frame.bone_count",
                  "palette given for a scene without skinning (influences == 0)", frame.bone_count);
    }
  }
  const PaletteLayout& layout = impl_->layout;
  if (Status s = reservePose(layout, &pose->impl_); !s) return s;

  Pose::Impl& p = *pose->impl_;
  const Affine view = affineOf(frame.view);
  kernels::FrameData& data = p.frame;
  const bool normal_rows = layout.source == NormalSource::kNormalMatrix;
  const int stride = layout.recordStride();
  for (size_t i = 0; i < frame.bone_count; ++i) {
    writeRecord(multiply(view, affineOf(frame.bones[i])), layout.mode, normal_rows,
                p.palette + i * stride);
  }
  writeRecord(multiply(view, affineOf(frame.world)), layout.mode, true, data.model_view);
  writeRows(frame.projection, data.projection);
  writeRows(frame.texture, data.texture);
  data.palette = layout.bone_count > 0 ? p.palette : nullptr;
  data.bone_count = layout.bone_count;
  p.layout = layout;
  p.ready = true;
  return kOkStatus;
}

Status Plan::setFrame(const FrameConstants& frame) {
  if (impl_ == nullptr) return fail(ErrorCode::kPlanNotReady, "plan", "create() has not succeeded");
  return prepare(frame, &impl_->own_pose);
}

Status Plan::bind(const InputStreams& in, const OutputStreams& out, size_t vertex_count,
                  Binding* binding) const {
  if (impl_ == nullptr) return fail(ErrorCode::kPlanNotReady, "plan", "create() has not succeeded");
  if (binding == nullptr) return fail(ErrorCode::kNullStream, "binding", "null Binding pointer");
  if (vertex_count > SIZE_MAX / sizeof(float)) {
    return fail(ErrorCode::kSizeOverflow, "vertex_count",
                "vertex count times 4 bytes does not fit in size_t", vertex_count);
  }
  if (Status s = detail::checkStreams(impl_->scene, in, out, vertex_count); !s) return s;
  binding->in = in;
  binding->out = out;
  binding->vertex_count = vertex_count;
  char* vertex = nullptr;
  size_t stride = 0;
  binding->whole_lines = detail::wholeLineLayout(out, &vertex, &stride);
  binding->plan_id = impl_->id;
  return kOkStatus;
}

Status Plan::run(const Pose& pose, const Binding& binding, size_t first, size_t count) const {
  return run(pose, binding, first, count, nullptr);
}

Status Plan::run(const Pose& pose, const Binding& binding, size_t first, size_t count,
                 Bounds* bounds) const {
  if (impl_ == nullptr) return fail(ErrorCode::kPlanNotReady, "plan", "create() has not succeeded");
  // Like a stream: given exactly when the scene asks for it, so a forgotten box is an error.
  if (impl_->pipeline.key.bounds && bounds == nullptr) {
    return fail(ErrorCode::kNullStream, "bounds",
                "the scene asks for bounds (scene.bounds): pass a Bounds to run()");
  }
  if (!impl_->pipeline.key.bounds && bounds != nullptr) {
    return fail(ErrorCode::kUnexpectedStream, "bounds",
                "bounds given but scene.bounds is kNone (pass nullptr)");
  }
  if (binding.plan_id != impl_->id) {
    return fail(ErrorCode::kPlanNotReady, "binding.plan_id",
                "binding was not made by this plan's bind()", binding.plan_id);
  }
  if (first > binding.vertex_count) {
    return fail(ErrorCode::kInvalidRange, "first", "first is past the bound vertex count", first);
  }
  if (count > binding.vertex_count - first) {
    return fail(ErrorCode::kInvalidRange, "count", "first + count exceeds the bound vertex count",
                count);
  }
  if (!pose.ready()) {
    return fail(ErrorCode::kPlanNotReady, "pose",
                &pose == &impl_->own_pose ? "setFrame() has not been called"
                                          : "pose has not been prepared (Plan::prepare)");
  }
  if (!(pose.impl_->layout == impl_->layout)) {
    return fail(ErrorCode::kInvalidFrame, "pose",
                "pose was prepared for another palette layout (bone count or normal mode)",
                pose.impl_->layout.bone_count);
  }
  if (count == 0) {
    if (bounds != nullptr) *bounds = Bounds{};
    return kOkStatus;
  }

  ScopedMxcsr fp_state(impl_->flush_denormals);
  detail::runPipeline(impl_->pipeline, pose.impl_->frame, binding, first, count, bounds);
  return kOkStatus;
}

Status Plan::run(const Binding& binding, size_t first, size_t count) const {
  return run(binding, first, count, nullptr);
}

Status Plan::run(const Binding& binding, size_t first, size_t count, Bounds* bounds) const {
  if (impl_ == nullptr) return fail(ErrorCode::kPlanNotReady, "plan", "create() has not succeeded");
  return run(impl_->own_pose, binding, first, count, bounds);
}

Status Plan::run(const InputStreams& in, const OutputStreams& out, size_t vertex_count) const {
  Binding binding;
  if (Status s = bind(in, out, vertex_count, &binding); !s) return s;
  return run(binding, 0, vertex_count);
}

const char* Plan::describe() const { return impl_ == nullptr ? "" : impl_->description; }
bool Plan::valid() const { return impl_ != nullptr; }
Isa Plan::isa() const { return impl_ == nullptr ? Isa::kAuto : impl_->isa; }
const SceneDesc& Plan::scene() const { return impl_ == nullptr ? kDefaultScene : impl_->scene; }

}  // namespace vertexpipe
