// SPDX-License-Identifier: MIT
// MeshBuffers: one block per mesh, the streams staggered within their pages (see the header
// for why). The block is page-aligned so that the stagger is exact, not relative to wherever
// the allocator happened to start the block.
#include "vertexpipe/mesh_buffers.h"

#include <cstdint>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

#include "scene_validation.h"
#include "status_helpers.h"
#include "stream_checks.h"

namespace vertexpipe {
namespace {

using detail::fail;

static_assert(kStreamPageBytes % kStreamAlignmentBytes == 0 &&
                  kStreamStaggerBytes % kStreamAlignmentBytes == 0,
              "the stagger keeps every stream aligned");

// Every stream of InputStreams and OutputStreams, at most.
constexpr size_t kMaxStreams = 3 + 3 + 2 + 3 * kMaxInfluences + 4 + 3 + 4 + 3 + 4 + 4 + 3;

// Calls f(stream) for every stream `need` marks, inputs then outputs, each group in the order
// of its struct: the order that numbers the streams for the stagger.
template <class F>
void forEachNeeded(const StreamSet& need, WritableInputStreams& in, OutputStreams& out, F&& f) {
  auto group = [&f](auto* streams, const bool* needed, int count) {
    for (int c = 0; c < count; ++c) {
      if (needed[c]) f(streams[c]);
    }
  };
  group(in.position, need.in.position, 3);
  group(in.normal, need.in.normal, 3);
  group(in.texcoord, need.in.texcoord, 2);
  group(in.bone_index_u8, need.in.bone_index_u8, kMaxInfluences);
  group(in.bone_index_u16, need.in.bone_index_u16, kMaxInfluences);
  group(in.weight, need.in.weight, kMaxInfluences);
  group(in.tangent, need.in.tangent, 4);
  group(out.position, need.out.position, 3);
  group(out.clip, need.out.clip, 4);
  group(out.normal, need.out.normal, 3);
  group(out.texcoord, need.out.texcoord, 4);
  group(out.tangent, need.out.tangent, 4);
  group(out.bitangent, need.out.bitangent, 3);
}

// Byte offsets of the streams in the block, and the block's size (a whole number of pages).
struct Layout {
  size_t offsets[kMaxStreams] = {};
  size_t count = 0;
  size_t bytes = 0;
  bool overflow = false;

  // Stream `count` goes at the first offset at or past the previous stream's end whose offset
  // in its page is count * kStreamStaggerBytes (mod the page). Every stream reserves at least
  // one line, so that streams of 0 vertices are still distinct and non-null.
  void add(size_t vertex_count, size_t element_bytes) {
    if (overflow) return;
    if (vertex_count > SIZE_MAX / element_bytes) {
      overflow = true;
      return;
    }
    const size_t used = vertex_count * element_bytes;
    if (used > SIZE_MAX - (kStreamAlignmentBytes - 1)) {
      overflow = true;
      return;
    }
    size_t reserved =
        (used + kStreamAlignmentBytes - 1) / kStreamAlignmentBytes * kStreamAlignmentBytes;
    if (reserved == 0) reserved = kStreamAlignmentBytes;
    const size_t wanted = count * kStreamStaggerBytes % kStreamPageBytes;
    const size_t padding =
        (wanted + kStreamPageBytes - bytes % kStreamPageBytes) % kStreamPageBytes;
    if (bytes > SIZE_MAX - padding || bytes + padding > SIZE_MAX - reserved) {
      overflow = true;
      return;
    }
    offsets[count++] = bytes + padding;
    bytes += padding + reserved;
  }

  // The block ends on a page boundary: the aligned operator new may round the size up to its
  // alignment, and this keeps that rounding from overflowing. No object may exceed PTRDIFF_MAX.
  void finish() {
    if (overflow) return;
    const size_t tail = (kStreamPageBytes - bytes % kStreamPageBytes) % kStreamPageBytes;
    if (bytes > static_cast<size_t>(PTRDIFF_MAX) - tail) {
      overflow = true;
      return;
    }
    bytes += tail;
  }
};

}  // namespace

MeshBuffers::~MeshBuffers() { release(); }

MeshBuffers::MeshBuffers(MeshBuffers&& other) noexcept
    : block_(other.block_),
      bytes_(other.bytes_),
      vertex_count_(other.vertex_count_),
      scene_(other.scene_),
      in_(other.in_),
      out_(other.out_) {
  other.block_ = nullptr;
  other.release();
}

MeshBuffers& MeshBuffers::operator=(MeshBuffers&& other) noexcept {
  if (this != &other) {
    release();
    block_ = other.block_;
    bytes_ = other.bytes_;
    vertex_count_ = other.vertex_count_;
    scene_ = other.scene_;
    in_ = other.in_;
    out_ = other.out_;
    other.block_ = nullptr;
    other.release();
  }
  return *this;
}

void MeshBuffers::release() {
  if (block_ != nullptr) ::operator delete (block_, std::align_val_t{kStreamPageBytes});
  block_ = nullptr;
  bytes_ = 0;
  vertex_count_ = 0;
  scene_ = SceneDesc{};
  in_ = WritableInputStreams{};
  out_ = OutputStreams{};
}

Status MeshBuffers::create(const SceneDesc& scene, size_t vertex_count, MeshBuffers* out) {
  if (out == nullptr) return fail(ErrorCode::kInvalidScene, "out", "null MeshBuffers pointer");
  if (Status s = detail::validateScene(scene); !s) return s;
  const StreamSet need = requiredStreams(scene);

  MeshBuffers made;
  Layout layout;
  forEachNeeded(need, made.in_, made.out_,
                [&](auto& stream) { layout.add(vertex_count, sizeof(*stream.data)); });
  layout.finish();
  if (layout.overflow) {
    return fail(ErrorCode::kSizeOverflow, "vertex_count",
                "the streams of this many vertices do not fit in one allocation", vertex_count);
  }
  void* block = ::operator new (layout.bytes, std::align_val_t{kStreamPageBytes}, std::nothrow);
  if (block == nullptr) {
    return fail(ErrorCode::kOutOfMemory, "vertex_count", "cannot allocate the streams",
                layout.bytes);
  }
  // Zeroed: every element (and the padding) is defined before the caller fills the inputs, and
  // the pages are faulted in here rather than in the first timed run.
  std::memset(block, 0, layout.bytes);

  unsigned char* base = static_cast<unsigned char*>(block);
  size_t k = 0;
  forEachNeeded(need, made.in_, made.out_, [&](auto& stream) {
    using Element = std::remove_reference_t<decltype(*stream.data)>;
    stream.data = reinterpret_cast<Element*>(base + layout.offsets[k++]);
    stream.size = vertex_count;
  });
  made.block_ = block;
  made.bytes_ = layout.bytes;
  made.vertex_count_ = vertex_count;
  made.scene_ = scene;
  *out = std::move(made);
  return Status{};
}

Status MeshBuffers::copyInputs(const InputStreams& source) {
  if (block_ == nullptr) {
    return fail(ErrorCode::kPlanNotReady, "buffers", "MeshBuffers::create() has not succeeded");
  }
  if (Status s = detail::checkInputs(scene_, source, vertex_count_); !s) return s;
  auto copy = [this](auto* to, const auto* from, int count) {
    for (int c = 0; c < count; ++c) {
      // The source may be these very streams: memmove, not memcpy.
      if (to[c].data != nullptr) {
        std::memmove(to[c].data, from[c].data, vertex_count_ * sizeof(*to[c].data));
      }
    }
  };
  copy(in_.position, source.position, 3);
  copy(in_.normal, source.normal, 3);
  copy(in_.texcoord, source.texcoord, 2);
  copy(in_.bone_index_u8, source.bone_index_u8, kMaxInfluences);
  copy(in_.bone_index_u16, source.bone_index_u16, kMaxInfluences);
  copy(in_.weight, source.weight, kMaxInfluences);
  copy(in_.tangent, source.tangent, 4);
  return Status{};
}

InputStreams readOnly(const WritableInputStreams& streams) {
  InputStreams r;
  auto view = [](const auto* from, auto* to, int count) {
    for (int c = 0; c < count; ++c) to[c] = {from[c].data, from[c].size};
  };
  view(streams.position, r.position, 3);
  view(streams.normal, r.normal, 3);
  view(streams.texcoord, r.texcoord, 2);
  view(streams.bone_index_u8, r.bone_index_u8, kMaxInfluences);
  view(streams.bone_index_u16, r.bone_index_u16, kMaxInfluences);
  view(streams.weight, r.weight, kMaxInfluences);
  view(streams.tangent, r.tangent, 4);
  return r;
}

InputStreams MeshBuffers::inputs() const { return readOnly(in_); }

}  // namespace vertexpipe
