// SPDX-License-Identifier: MIT
// The stream checks (stream_checks.h): a catalogue of every stream's name, then presence,
// length and overlap, element by element for strided streams.
#include "stream_checks.h"

#include <algorithm>
#include <cstdint>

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

constexpr size_t kMaxStreams = 3 + 3 + 2 + 4 + 4 + 4 + 4 + 3 + 4 + 3 + 4 + 4 + 3;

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

}  // namespace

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

}  // namespace vertexpipe::detail
