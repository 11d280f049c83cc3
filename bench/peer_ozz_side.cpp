// SPDX-License-Identifier: MIT
// One build of the ozz side of `vertexpipe-bench --peer ozz`: fills and runs ozz-animation's
// SkinningJob, and the engine-style GLM pass an ozz user writes after it. Compiled twice, with
// -Dozz=... -Dglm=... renaming both namespaces and VERTEXPIPE_OZZ_SIDE naming the table it
// defines (bench/peer_ozz.cmake): keep this file free of other inline library code (standard
// containers and the like), whose out-of-line copies the two builds would share.
#include "peer_ozz_side.h"

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "ozz/base/maths/simd_math.h"
#include "ozz/base/span.h"
#include "ozz/geometry/runtime/skinning_job.h"

#if !defined(VERTEXPIPE_OZZ_SIDE) || !defined(VERTEXPIPE_OZZ_SIDE_NAME)
#error "compiled through bench/peer_ozz.cmake only"
#endif
// The baseline build stands for ozz as it ships; flags that reach past x86-64's SSE2 (an -mavx2
// in CMAKE_CXX_FLAGS survives the target's -march=x86-64) would make it another build.
#if defined(VERTEXPIPE_OZZ_SIDE_BASELINE) && (defined(__SSE3__) || defined(__AVX__))
#error "the ozz SSE2 build got flags beyond SSE2: remove -m<isa> flags from CMAKE_CXX_FLAGS"
#endif

namespace vertexpipe::bench {
namespace {

static_assert(sizeof(ozz::math::Float4x4) == 16 * sizeof(float) &&
                  alignof(ozz::math::Float4x4) == 16,
              "OzzJobDesc passes Float4x4 as 16 aligned floats");

// The span length ozz's Validate() asks for: `stride` bytes between the first elements of
// consecutive vertices, `used` bytes read or written per vertex.
template <class T>
ozz::span<T> stridedSpan(T* data, int vertices, size_t stride, size_t used) {
  const size_t bytes = vertices > 0 ? stride * static_cast<size_t>(vertices - 1) + used : 0;
  return ozz::span<T>(data, (bytes + sizeof(T) - 1) / sizeof(T));
}

ozz::span<const ozz::math::Float4x4> palette(const float* m, size_t count) {
  return {reinterpret_cast<const ozz::math::Float4x4*>(m), m != nullptr ? count : 0};
}

OzzJob* create(const OzzJobDesc& d) {
  constexpr size_t kFloat3 = 3 * sizeof(float);
  auto* job = new ozz::geometry::SkinningJob;
  const int n = d.vertex_count;
  job->vertex_count = n;
  job->influences_count = d.influences;
  job->joint_matrices = palette(d.joint_matrices, d.joint_count);
  job->joint_inverse_transpose_matrices =
      palette(d.joint_inverse_transpose_matrices, d.joint_count);
  job->joint_indices = stridedSpan(d.joint_indices, n, d.joint_indices_stride,
                                   sizeof(uint16_t) * static_cast<size_t>(d.influences));
  job->joint_indices_stride = d.joint_indices_stride;
  if (d.influences > 1) {
    job->joint_weights = stridedSpan(d.joint_weights, n, d.joint_weights_stride,
                                     sizeof(float) * static_cast<size_t>(d.influences - 1));
    job->joint_weights_stride = d.joint_weights_stride;
  }
  job->in_positions = stridedSpan(d.in_positions, n, kFloat3, kFloat3);
  job->in_positions_stride = kFloat3;
  job->out_positions = stridedSpan(d.out_positions, n, kFloat3, kFloat3);
  job->out_positions_stride = kFloat3;
  if (d.in_normals != nullptr) {
    job->in_normals = stridedSpan(d.in_normals, n, kFloat3, kFloat3);
    job->in_normals_stride = kFloat3;
    job->out_normals = stridedSpan(d.out_normals, n, kFloat3, kFloat3);
    job->out_normals_stride = kFloat3;
  }
  if (!job->Validate()) {
    delete job;
    return nullptr;
  }
  return reinterpret_cast<OzzJob*>(job);
}

bool run(const OzzJob* job) {
  return reinterpret_cast<const ozz::geometry::SkinningJob*>(job)->Run();
}

void destroy(OzzJob* job) { delete reinterpret_cast<ozz::geometry::SkinningJob*>(job); }

// What an engine writes after SkinningJob with GLM at hand: AoS in and out, one vertex at a time.
void postPass(const float* pos, const float* nrm, const float* texture, float* uv, size_t first,
              size_t count) {
  const glm::mat4 tex = glm::make_mat4(texture);
  for (size_t i = first; i < first + count; ++i) {
    const glm::vec3 n = glm::normalize(glm::make_vec3(nrm + 3 * i));
    const glm::vec3 e = glm::normalize(glm::make_vec3(pos + 3 * i));
    const glm::vec3 r = glm::reflect(e, n);
    const glm::vec2 t = glm::vec2(tex * glm::vec4(r, 1.0f));
    uv[2 * i] = t.x;
    uv[2 * i + 1] = t.y;
  }
}

constexpr uint32_t kFeatures = 0u
#if defined(__SSE4_1__)
                               | kOzzSse41
#endif
#if defined(__AVX__)
                               | kOzzAvx
#endif
#if defined(__AVX2__)
                               | kOzzAvx2
#endif
#if defined(__FMA__)
                               | kOzzFma
#endif
#if defined(__AVX512F__)
                               | kOzzAvx512f
#endif
    ;

#if defined(OZZ_SIMD_AVX2)
#define VERTEXPIPE_OZZ_SIMD "OZZ_SIMD_AVX2"
#elif defined(OZZ_SIMD_AVX)
#define VERTEXPIPE_OZZ_SIMD "OZZ_SIMD_AVX"
#elif defined(OZZ_SIMD_SSE4_2)
#define VERTEXPIPE_OZZ_SIMD "OZZ_SIMD_SSE4_2"
#elif defined(OZZ_SIMD_SSE4_1)
#define VERTEXPIPE_OZZ_SIMD "OZZ_SIMD_SSE4_1"
#elif defined(OZZ_SIMD_SSE2)
#define VERTEXPIPE_OZZ_SIMD "OZZ_SIMD_SSE2"
#else
#define VERTEXPIPE_OZZ_SIMD "OZZ_SIMD_REF"
#endif
#if defined(OZZ_SIMD_FMA)
#define VERTEXPIPE_OZZ_FMA " OZZ_SIMD_FMA"
#else
#define VERTEXPIPE_OZZ_FMA ""
#endif

}  // namespace

extern const OzzSide VERTEXPIPE_OZZ_SIDE = {VERTEXPIPE_OZZ_SIDE_NAME,
                                            VERTEXPIPE_OZZ_SIMD VERTEXPIPE_OZZ_FMA,
                                            kFeatures,
                                            &create,
                                            &run,
                                            &destroy,
                                            &postPass};

}  // namespace vertexpipe::bench
