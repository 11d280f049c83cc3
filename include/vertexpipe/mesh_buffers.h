// SPDX-License-Identifier: MIT
//
// MeshBuffers: every stream a scene reads and writes, in one allocation, each stream placed so
// that the streams of a mesh do not compete for the same cache sets.
//
//   vertexpipe::MeshBuffers buffers;
//   if (vertexpipe::Status s = vertexpipe::MeshBuffers::create(scene, n, &buffers); !s) { ... }
//   vertexpipe::WritableInputStreams in = buffers.writableInputs();
//   std::copy(xs, xs + n, in.position[0].data);  // ... or buffers.copyInputs(existing_streams)
//   plan.bind(buffers.inputs(), buffers.outputs(), n, &binding);
//
// Why placement matters. The kernels walk all of a mesh's streams in step: vertex i of every
// input is read and vertex i of every output is written within a few instructions. glibc gives
// each allocation of 128 KiB or more its own mmap, so separately allocated streams all start
// at the same offset within a 4 KiB page. Then element i of every stream has the same address
// bits 0-11: the streams' current cache lines all map to one L1 set (a skinned mesh has 15 to
// 30 streams, a set 8 or 12 ways), and the CPU's store-to-load check, which compares those bits
// first, makes loads of one stream wait on stores to another ("4K aliasing"). vertexpipe-bench's
// placement table measures what that costs on a machine.
//
// Streams you allocate yourself: give each a 64-byte aligned start (no vector load splits a
// cache line) and stagger the starts within the page, as this class does: stream k of a mesh at
// (k * kStreamStaggerBytes) mod 4096 bytes into its page, counting every input and output
// stream of the mesh, in any fixed order. Any distinct offsets 64 or more bytes apart help; the
// 320-byte step (5 cache lines) gives up to 64 streams distinct offsets and leaves each stream a
// few lines of read-ahead before it reaches the next stream's sets.
#pragma once

#include <cstddef>
#include <cstdint>

#include "vertexpipe/export.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {

// Start of every stream: a multiple of this.
inline constexpr size_t kStreamAlignmentBytes = 64;
// Stream k starts (k * kStreamStaggerBytes) mod kStreamPageBytes bytes into its page.
inline constexpr size_t kStreamStaggerBytes = 320;
inline constexpr size_t kStreamPageBytes = 4096;

// The input streams of a MeshBuffers with writable elements, laid out like InputStreams; the
// streams the scene does not read are empty.
struct WritableInputStreams {
  Stream<float> position[3];
  Stream<float> normal[3];
  Stream<float> texcoord[2];
  Stream<uint8_t> bone_index_u8[kMaxInfluences];
  Stream<uint16_t> bone_index_u16[kMaxInfluences];
  Stream<float> weight[kMaxInfluences];
  Stream<float> tangent[4];
};

// The same streams, read-only, as Plan::bind() takes them.
VERTEXPIPE_API InputStreams readOnly(const WritableInputStreams& streams);

class VERTEXPIPE_API MeshBuffers {
 public:
  MeshBuffers() = default;  // empty: every stream empty, vertexCount() 0
  ~MeshBuffers();
  MeshBuffers(MeshBuffers&& other) noexcept;
  MeshBuffers& operator=(MeshBuffers&& other) noexcept;
  MeshBuffers(const MeshBuffers&) = delete;
  MeshBuffers& operator=(const MeshBuffers&) = delete;

  // Allocates, in one block, every input and output stream `scene` needs for `vertex_count`
  // vertices (exactly the streams Plan::bind() requires for that scene, each `vertex_count`
  // elements; the others stay empty), zero-filled, placed as the header comment says with the
  // streams numbered in the order of the members of InputStreams, then OutputStreams. The
  // padding is under 4 KiB per stream: about 3 % or less for streams of 128 KiB and more, where
  // placement matters most; for meshes of a few hundred vertices it can exceed the streams
  // themselves. vertex_count 0 gives non-null streams of size 0. Errors: the scene's
  // (kInvalidScene, as Plan::create), kSizeOverflow when the block's size does not fit in
  // size_t, kOutOfMemory. On error `out` is left as it was.
  static Status create(const SceneDesc& scene, size_t vertex_count, MeshBuffers* out);

  // Copies vertexCount() elements of every input stream the scene reads from `source`, which
  // must hold exactly those streams, each at least vertexCount() long (checked as bind() checks
  // inputs; on error nothing is copied). For moving existing, separately allocated streams in.
  Status copyInputs(const InputStreams& source);

  // The inputs, writable, for filling them.
  WritableInputStreams writableInputs() { return in_; }
  // The streams to pass to Plan::bind() or Plan::run() with vertexCount() vertices.
  InputStreams inputs() const;
  OutputStreams outputs() { return out_; }

  size_t vertexCount() const { return vertex_count_; }
  const SceneDesc& scene() const { return scene_; }
  // Bytes of the block, padding included (0 when empty).
  size_t allocatedBytes() const { return bytes_; }

 private:
  void release();

  void* block_ = nullptr;
  size_t bytes_ = 0;
  size_t vertex_count_ = 0;
  SceneDesc scene_;
  WritableInputStreams in_;
  OutputStreams out_;
};

}  // namespace vertexpipe
