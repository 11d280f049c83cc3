// SPDX-License-Identifier: MIT
// The contract between the plan (src/plan.cpp) and the per-ISA kernels. Plain C++ only: this
// header is included by translation units built with different ISA flags, so it holds types,
// constexpr functions and extern declarations, and no inline code that could be emitted with
// AVX-512 instructions and then picked by the linker for everyone.
#pragma once

#include <cstddef>
#include <cstdint>

namespace vertexpipe {
enum class Isa : uint8_t;
}

namespace vertexpipe::kernels {

// The compile-time switches of the fused body. Everything else (index width, weight mode,
// handedness, texture-matrix output count, per-vertex divide, which outputs are written) is a
// run-time constant of the call: a branch on it is taken the same way for every block, costs
// nothing measurable, and keeps the number of instantiations (and the build time) sane.
enum class NormalStage : uint8_t { kNone, kTransform, kTransformNormalize };
enum class TexGenStage : uint8_t {
  kNone,
  kPassThrough,
  kCameraNormal,
  kCameraPosition,
  kReflectLocal,
  kReflectOrthogonal,
  kSphereLocal,
  kSphereOrthogonal,
};
// Same order and values as vertexpipe::Precision.
enum class PrecisionStage : uint8_t { kFast, kRefined, kExact, kDeterministic };

inline constexpr int kMaxInfluences = 4;
inline constexpr int kNormalStages = 3;
inline constexpr int kTexGenStages = 8;
inline constexpr int kPrecisions = 4;

constexpr bool texGenNeedsNormal(TexGenStage t) {
  return t == TexGenStage::kCameraNormal || t == TexGenStage::kReflectLocal ||
         t == TexGenStage::kReflectOrthogonal || t == TexGenStage::kSphereLocal ||
         t == TexGenStage::kSphereOrthogonal;
}
constexpr bool texGenNeedsPosition(TexGenStage t) {
  return t == TexGenStage::kCameraPosition || t == TexGenStage::kReflectLocal ||
         t == TexGenStage::kSphereLocal;
}
// Stages with a square root or a divide, where the precision mode changes the math.
constexpr bool needsRoot(NormalStage n, TexGenStage t) {
  return n == NormalStage::kTransformNormalize || t == TexGenStage::kReflectLocal ||
         t == TexGenStage::kSphereLocal || t == TexGenStage::kSphereOrthogonal;
}
// A combination the plan can build: texgen modes that read the normal need a normal stage.
constexpr bool validCombination(NormalStage n, TexGenStage t) {
  return n != NormalStage::kNone || !texGenNeedsNormal(t);
}
// Without a root stage fast, refined and exact run the same code (exact, with FMA); only
// deterministic differs (no FMA). Kernels instantiate canonical precisions only.
constexpr PrecisionStage canonicalPrecision(NormalStage n, TexGenStage t, PrecisionStage p) {
  return needsRoot(n, t) || p == PrecisionStage::kDeterministic ? p : PrecisionStage::kExact;
}

// Per-bone record in the prepared palette, in floats. Rows are row-major, so one influence's
// whole record is a few contiguous loads that the kernels transpose in registers instead of
// gathering component by component.
//   [0..11]  rows 0..2 of the 3x4 matrix view * bone:  m00 m01 m02 m03  m10 ... m23
//   [12..23] rows 0..2 of the 3x3 normal matrix, each padded with a 0: n00 n01 n02 0  n10 ...
//   [24..31] padding, never used in the math
// Records are kRecordStride floats (128 bytes, two cache lines) apart in a 64-byte aligned
// palette, so that every record load of every lane width is aligned: with 96-byte records half
// of the AVX-512 loads crossed a cache line, which cost a fifth of the skinned throughput.
inline constexpr int kRecordFloats = 24;
inline constexpr int kRecordPositionFloats = 12;
inline constexpr int kRecordStride = 32;

// Prepared by Plan::setFrame(); read-only during run().
struct FrameData {
  const float* palette = nullptr;  // bone_count records, 64-byte aligned
  uint32_t bone_count = 0;         // >= 1 when influences > 0; indices clamp to bone_count - 1
  alignas(64) float model_view[kRecordFloats];  // influences == 0: the record of view * world
  alignas(64) float projection[16];             // rows of the projection matrix, row-major
  alignas(64) float texture[16];                // rows of the texture matrix, row-major
};

// Run-time flags of a call (bit set).
enum CallFlags : uint32_t {
  kFlagIndexU16 = 1u << 0,      // bone indices are uint16 (else uint8)
  kFlagImplicitLast = 1u << 1,  // last weight = 1 - sum of the stored ones
  kFlagRightHanded = 1u << 2,   // f = (0,0,-1), sphere map uses (Rz + 1) and t = 1/2 + Ry/m
  kFlagDividePerVertex = 1u << 3,  // projected texcoords divided by component n-1 per vertex
};

// One call: `count` vertices; every pointer already points at the first vertex of the range.
// Null output pointers are outputs the scene did not ask for; null inputs are inputs it does
// not use. The kernel reads exactly elements [0, count) of each non-null stream and writes
// exactly elements [0, count) of each non-null output, whatever the lane width.
struct KernelArgs {
  const float* position[3] = {};
  const float* normal[3] = {};
  const float* texcoord[2] = {};
  const uint8_t* index_u8[4] = {};
  const uint16_t* index_u16[4] = {};
  const float* weight[4] = {};
  float* out_position[3] = {};
  float* out_clip[4] = {};
  float* out_normal[3] = {};
  float* out_texcoord[4] = {};  // the first texcoord_count are non-null when texcoords are out
  size_t count = 0;
  uint32_t texcoord_count = 2;  // 2..4
  uint32_t flags = 0;           // CallFlags
};

using KernelFn = void (*)(const FrameData& frame, const KernelArgs& args);

// The variants one ISA provides, indexed [influences][NormalStage][TexGenStage][PrecisionStage].
// Invalid combinations hold nullptr; non-canonical precisions point at the canonical variant.
struct KernelTable {
  Isa isa;  // the ISA this table's code was compiled for: a link-time self-check
  KernelFn fn[kMaxInfluences + 1][kNormalStages][kTexGenStages][kPrecisions];
};

// One getter per ISA translation unit. Only the ones built are defined: CMake sets
// VERTEXPIPE_HAVE_SSE41 / _AVX2 / _AVX512 (to 1) on the core library for those it compiled,
// and the plan references no other getter (VERTEXPIPE_SCALAR_ONLY builds the scalar one only).
const KernelTable& tableScalar();
const KernelTable& tableSse41();
const KernelTable& tableAvx2();
const KernelTable& tableAvx512();

}  // namespace vertexpipe::kernels
