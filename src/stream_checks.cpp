// SPDX-License-Identifier: MIT
// The stream checks (stream_checks.h): a catalogue of every stream's name, then presence,
// length and overlap, element by element for strided streams.
#include "stream_checks.h"

#include <algorithm>
#include <cstdint>

#include "pipeline.h"
#include "scene_validation.h"
#include "status_helpers.h"

namespace vertexpipe::detail {
namespace {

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
// The names of the kMaxInfluences streams of one per-influence array.
#define VERTEXPIPE_INFLUENCE_NAMES(s)                                     \
  {                                                                       \
    VERTEXPIPE_STREAM_NAME(s "[0]"), VERTEXPIPE_STREAM_NAME(s "[1]"),     \
        VERTEXPIPE_STREAM_NAME(s "[2]"), VERTEXPIPE_STREAM_NAME(s "[3]"), \
        VERTEXPIPE_STREAM_NAME(s "[4]"), VERTEXPIPE_STREAM_NAME(s "[5]"), \
        VERTEXPIPE_STREAM_NAME(s "[6]"), VERTEXPIPE_STREAM_NAME(s "[7]")  \
  }
static_assert(kMaxInfluences == 8, "VERTEXPIPE_INFLUENCE_NAMES names every influence");
constexpr StreamName kInIndexU8[kMaxInfluences] = VERTEXPIPE_INFLUENCE_NAMES("in.bone_index_u8");
constexpr StreamName kInIndexU16[kMaxInfluences] = VERTEXPIPE_INFLUENCE_NAMES("in.bone_index_u16");
constexpr StreamName kInWeight[kMaxInfluences] = VERTEXPIPE_INFLUENCE_NAMES("in.weight");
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
constexpr StreamName kInTangent[4] = {
    VERTEXPIPE_STREAM_NAME("in.tangent[0]"), VERTEXPIPE_STREAM_NAME("in.tangent[1]"),
    VERTEXPIPE_STREAM_NAME("in.tangent[2]"), VERTEXPIPE_STREAM_NAME("in.tangent[3]")};
constexpr StreamName kOutTangent[4] = {
    VERTEXPIPE_STREAM_NAME("out.tangent[0]"), VERTEXPIPE_STREAM_NAME("out.tangent[1]"),
    VERTEXPIPE_STREAM_NAME("out.tangent[2]"), VERTEXPIPE_STREAM_NAME("out.tangent[3]")};
constexpr StreamName kOutBitangent[3] = {VERTEXPIPE_STREAM_NAME("out.bitangent[0]"),
                                         VERTEXPIPE_STREAM_NAME("out.bitangent[1]"),
                                         VERTEXPIPE_STREAM_NAME("out.bitangent[2]")};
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

constexpr size_t kMaxStreams = 3 + 3 + 2 + 3 * kMaxInfluences + 4 + 3 + 4 + 3 + 4 + 4 + 3;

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
  for (uint32_t j = 0; j < kMaxInfluences; ++j) {
    list->add(in.bone_index_u8[j], kInIndexU8[j], need.bone_index_u8[j]);
  }
  for (uint32_t j = 0; j < kMaxInfluences; ++j) {
    list->add(in.bone_index_u16[j], kInIndexU16[j], need.bone_index_u16[j]);
  }
  for (uint32_t j = 0; j < kMaxInfluences; ++j)
    list->add(in.weight[j], kInWeight[j], need.weight[j]);
  for (int c = 0; c < 4; ++c) list->add(in.tangent[c], kInTangent[c], need.tangent[c]);
}

void addOutputs(const SceneDesc& scene, const OutputStreams& out, StreamList* list) {
  const StreamSet::Outputs need = requiredStreams(scene).out;
  for (int c = 0; c < 3; ++c) list->add(out.position[c], kOutPosition[c], need.position[c]);
  for (int c = 0; c < 4; ++c) list->add(out.clip[c], kOutClip[c], need.clip[c]);
  for (int c = 0; c < 3; ++c) list->add(out.normal[c], kOutNormal[c], need.normal[c]);
  for (int c = 0; c < 4; ++c) list->add(out.texcoord[c], kOutTexcoord[c], need.texcoord[c]);
  for (int c = 0; c < 4; ++c) list->add(out.tangent[c], kOutTangent[c], need.tangent[c]);
  for (int c = 0; c < 3; ++c) list->add(out.bitangent[c], kOutBitangent[c], need.bitangent[c]);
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
// Morph targets: up to kMaxMorphTargets of them, each with its own element count (the vertex
// count, or its sparse index count), so they are checked apart from the catalogue above. Their
// fields are named without the target number ("in.morph_targets[k].position[0]") and the
// Status value is the target k.

constexpr const char* kMorphIndexName = "in.morph_targets[k].index";
constexpr const char* kMorphPositionName[3] = {"in.morph_targets[k].position[0]",
                                               "in.morph_targets[k].position[1]",
                                               "in.morph_targets[k].position[2]"};
constexpr const char* kMorphNormalName[3] = {"in.morph_targets[k].normal[0]",
                                             "in.morph_targets[k].normal[1]",
                                             "in.morph_targets[k].normal[2]"};
constexpr const char* kMorphTangentName[3] = {"in.morph_targets[k].tangent[0]",
                                              "in.morph_targets[k].tangent[1]",
                                              "in.morph_targets[k].tangent[2]"};

// One morph stream of `elements` packed elements: present exactly when needed, long enough,
// packed, and within the address space. `may_be_empty`: a sparse target's stream, which may be
// empty (null, 0) when the target has no entries.
template <class T>
Status checkMorphStream(const Stream<const T>& s, bool needed, size_t elements, bool may_be_empty,
                        const char* field, size_t target) {
  if (!needed) {
    if (s.data != nullptr || s.size != 0) {
      return fail(ErrorCode::kUnexpectedStream, field,
                  "morph stream given that the scene does not use (leave it empty)", target);
    }
    return kOkStatus;
  }
  if (s.data == nullptr) {
    // A sparse target that moves no vertex may leave its streams empty.
    if (s.size == 0 && elements == 0 && may_be_empty) return kOkStatus;
    return fail(ErrorCode::kNullStream, field, "morph stream the scene needs is null", target);
  }
  if (s.size < elements) {
    return fail(ErrorCode::kShortStream, field,
                "morph stream holds fewer elements than the vertex count (dense) or the target's "
                "index count (sparse)",
                target);
  }
  if (!packed(s)) {
    return fail(ErrorCode::kInvalidStride, field, "morph streams must be packed (stride 0 or 4)",
                target);
  }
  if (s.size > (UINTPTR_MAX - reinterpret_cast<uintptr_t>(s.data)) / sizeof(T)) {
    return fail(ErrorCode::kSizeOverflow, field,
                "the stream's elements do not fit in the address space", target);
  }
  return kOkStatus;
}

// Whether the bytes [begin, end) of a morph stream meet the span of a needed output.
bool meets(uintptr_t begin, uintptr_t end, const StreamRef& out, size_t vertex_count) {
  const uintptr_t o = reinterpret_cast<uintptr_t>(out.data);
  return begin < out.end(vertex_count) && o < end;
}

Status checkMorph(const SceneDesc& scene, const InputStreams& in, size_t vertex_count,
                  const StreamList* outputs) {
  const uint32_t targets = scene.morph.targets;
  if (targets == 0) {
    if (in.morph_targets != nullptr || in.morph_target_count != 0) {
      return fail(ErrorCode::kUnexpectedStream, "in.morph_targets",
                  "morph targets given but scene.morph.targets is 0", in.morph_target_count);
    }
    return kOkStatus;
  }
  if (in.morph_targets == nullptr) {
    return fail(ErrorCode::kNullStream, "in.morph_targets",
                "the scene has morph targets (scene.morph.targets) but the array is null");
  }
  if (in.morph_target_count != targets) {
    return fail(
        in.morph_target_count < targets ? ErrorCode::kShortStream : ErrorCode::kUnexpectedStream,
        "in.morph_target_count", "must equal scene.morph.targets", in.morph_target_count);
  }
  const StreamSet::Inputs need = requiredStreams(scene).in;
  for (size_t k = 0; k < targets; ++k) {
    const MorphTarget& t = in.morph_targets[k];
    const bool sparse = need.morph_index;
    if (Status s = checkMorphStream(t.index, sparse, 0, true, kMorphIndexName, k); !s) return s;
    const size_t elements = sparse ? t.index.size : vertex_count;
    for (int c = 0; c < 3; ++c) {
      if (Status s = checkMorphStream(t.position[c], need.morph_position[c], elements, sparse,
                                      kMorphPositionName[c], k);
          !s) {
        return s;
      }
      if (Status s = checkMorphStream(t.normal[c], need.morph_normal[c], elements, sparse,
                                      kMorphNormalName[c], k);
          !s) {
        return s;
      }
      if (Status s = checkMorphStream(t.tangent[c], need.morph_tangent[c], elements, sparse,
                                      kMorphTangentName[c], k);
          !s) {
        return s;
      }
    }
    if (sparse) {
      // Strictly increasing and in range: the kernels find each block's entries by search and
      // scatter into the block without checking, so these are what keeps them inside it.
      const uint32_t* index = t.index.data;
      for (size_t e = 0; e < t.index.size; ++e) {
        if (index[e] >= vertex_count) {
          return fail(ErrorCode::kInvalidIndex, kMorphIndexName,
                      "sparse morph index at or past the vertex count", k);
        }
        if (e > 0 && index[e] <= index[e - 1]) {
          return fail(ErrorCode::kInvalidIndex, kMorphIndexName,
                      "sparse morph indices must be strictly increasing (no duplicates)", k);
        }
      }
    }
    if (outputs == nullptr || vertex_count == 0) continue;
    auto overlapsOutput = [&](const auto& stream, const char* field) {
      if (stream.data == nullptr || elements == 0) return kOkStatus;
      const uintptr_t begin = reinterpret_cast<uintptr_t>(stream.data);
      const uintptr_t end = begin + elements * sizeof(*stream.data);
      for (const StreamRef& o : *outputs) {
        if (o.needed && meets(begin, end, o, vertex_count)) {
          return fail(ErrorCode::kAliasing, o.name->field, field, k);
        }
      }
      return kOkStatus;
    };
    if (Status s = overlapsOutput(t.index, "overlaps in.morph_targets[k].index"); !s) return s;
    static constexpr const char* kOverlapPosition[3] = {"overlaps in.morph_targets[k].position[0]",
                                                        "overlaps in.morph_targets[k].position[1]",
                                                        "overlaps in.morph_targets[k].position[2]"};
    static constexpr const char* kOverlapNormal[3] = {"overlaps in.morph_targets[k].normal[0]",
                                                      "overlaps in.morph_targets[k].normal[1]",
                                                      "overlaps in.morph_targets[k].normal[2]"};
    static constexpr const char* kOverlapTangent[3] = {"overlaps in.morph_targets[k].tangent[0]",
                                                       "overlaps in.morph_targets[k].tangent[1]",
                                                       "overlaps in.morph_targets[k].tangent[2]"};
    for (int c = 0; c < 3; ++c) {
      if (Status s = overlapsOutput(t.position[c], kOverlapPosition[c]); !s) return s;
      if (Status s = overlapsOutput(t.normal[c], kOverlapNormal[c]); !s) return s;
      if (Status s = overlapsOutput(t.tangent[c], kOverlapTangent[c]); !s) return s;
    }
  }
  return kOkStatus;
}

}  // namespace

Status checkInputs(const SceneDesc& scene, const InputStreams& in, size_t vertex_count) {
  StreamList inputs;
  addInputs(scene, in, &inputs);
  if (Status s = checkList(inputs, vertex_count); !s) return s;
  return checkMorph(scene, in, vertex_count, nullptr);
}

Status checkStreams(const SceneDesc& scene, const InputStreams& in, const OutputStreams& out,
                    size_t vertex_count) {
  StreamList inputs, outputs;
  addInputs(scene, in, &inputs);
  addOutputs(scene, out, &outputs);
  if (Status s = checkList(inputs, vertex_count); !s) return s;
  if (Status s = checkList(outputs, vertex_count); !s) return s;
  if (Status s = checkAliasing(inputs, outputs, vertex_count); !s) return s;
  return checkMorph(scene, in, vertex_count, &outputs);
}

}  // namespace vertexpipe::detail
