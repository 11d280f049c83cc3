// SPDX-License-Identifier: MIT
// Four one-byte bone indices side by side in each vertex (glTF's JOINTS_0), read as one 32-bit
// word per vertex with exactly its four bytes, four vertices to a 128-bit block. Shared by the
// SIMD lane types' splitIndexWords (SSE4.1 instructions, which every SIMD ISA here has); inside
// the ISA's namespace like everything else in kernel files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include <smmintrin.h>

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

// The words of the four vertices at base + l * stride, in element l.
[[gnu::always_inline]] inline __m128i loadIndexWords(const char* base, size_t stride) {
  auto word = [&](int l) {
    int32_t w;
    std::memcpy(&w, base + static_cast<size_t>(l) * stride, sizeof w);
    return w;
  };
  __m128i words = _mm_cvtsi32_si128(word(0));
  words = _mm_insert_epi32(words, word(1), 1);
  words = _mm_insert_epi32(words, word(2), 2);
  return _mm_insert_epi32(words, word(3), 3);
}

// The pshufb control that puts byte j of the four words side by side in element j (a 4x4
// transpose of bytes).
[[gnu::always_inline]] inline __m128i indexWordTranspose() {
  return _mm_setr_epi8(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
}

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
