// SPDX-License-Identifier: MIT
// The interface between `vertexpipe-bench --peer ozz` (peer_ozz.cpp, default flags) and
// peer_ozz_side.cpp, which is compiled twice with ozz-animation's skinning_job.cc: once for the
// default x86-64 target (SSE2) and once with -march=native, each with its namespaces renamed
// (bench/peer_ozz.cmake says why). Everything here is plain C++ that names neither ozz nor GLM,
// so both builds and the caller agree on it, and the table is constant-initialised data: the
// caller can read what a build needs before running any of its code.
#pragma once

#include <cstddef>
#include <cstdint>

namespace vertexpipe::bench {

// One ozz SkinningJob over vertices [0, vertex_count) of the pointed-to arrays. Positions and
// normals are interleaved float3 (12-byte stride); indices and weights per vertex at their
// strides (ozz stores influences - 1 weights, the last being 1 - the others).
struct OzzJobDesc {
  int vertex_count = 0;
  int influences = 1;
  // Each matrix is an ozz::math::Float4x4: 16 floats, column-major, 16-byte aligned.
  const float* joint_matrices = nullptr;
  const float* joint_inverse_transpose_matrices = nullptr;  // null: ozz uses joint_matrices
  size_t joint_count = 0;
  const uint16_t* joint_indices = nullptr;
  size_t joint_indices_stride = 0;  // bytes
  const float* joint_weights = nullptr;
  size_t joint_weights_stride = 0;  // bytes
  const float* in_positions = nullptr;
  const float* in_normals = nullptr;  // null: positions only
  float* out_positions = nullptr;
  float* out_normals = nullptr;
};

struct OzzJob;  // an ozz SkinningJob of one build, filled once

// CPU features a build was compiled to use (from the compiler's predefined macros).
enum OzzFeature : uint32_t {
  kOzzSse41 = 1u << 0,
  kOzzAvx = 1u << 1,
  kOzzAvx2 = 1u << 2,
  kOzzFma = 1u << 3,
  kOzzAvx512f = 1u << 4,
};

struct OzzSide {
  const char* name;   // "sse2" or "native"
  const char* simd;   // ozz's SIMD configuration, e.g. "OZZ_SIMD_AVX2 OZZ_SIMD_FMA"
  uint32_t features;  // OzzFeature bits this build's code may execute
  // Builds a job (null if ozz's Validate() refuses it); run() returns SkinningJob::Run().
  OzzJob* (*create)(const OzzJobDesc& desc);
  bool (*run)(const OzzJob* job);
  void (*destroy)(OzzJob* job);
  // The engine-style pass after ozz's skinning, on vertices [first, first + count): N
  // normalized, R = reflect(normalize(P), N) (local viewer), (u, v) = rows 0 and 1 of
  // texture * (R, 1). pos, nrm: interleaved float3; uv: interleaved float2; texture: 16 floats,
  // column-major.
  void (*post_pass)(const float* pos, const float* nrm, const float* texture, float* uv,
                    size_t first, size_t count);
};

extern const OzzSide kOzzSideSse2;
extern const OzzSide kOzzSideNative;

}  // namespace vertexpipe::bench
