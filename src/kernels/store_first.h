// SPDX-License-Identifier: MIT
// The first 1..4 floats of an xmm register to memory, writing no byte past them: the pack stage
// stores a vertex's group this way (stage_format.h) so that the members of an interleaved
// vertex next to the group are never written. Shared by the lane types with 128-bit halves;
// inside the ISA's namespace like everything else in kernel files.
#pragma once

#include <immintrin.h>

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

template <int kComponents>
[[gnu::always_inline]] inline void storeFirstFloats(float* p, __m128 v) {
  if constexpr (kComponents == 4) {
    _mm_storeu_ps(p, v);
  } else if constexpr (kComponents == 1) {
    _mm_store_ss(p, v);
  } else {
    _mm_storel_pi(reinterpret_cast<__m64*>(p), v);
    if constexpr (kComponents == 3) _mm_store_ss(p + 2, _mm_movehl_ps(v, v));
  }
}

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
