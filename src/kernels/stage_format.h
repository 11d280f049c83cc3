// SPDX-License-Identifier: MIT
// The format stages: strided (interleaved) streams in and out of the packed arrays the other
// stages work on. A group is the 1..4 float components one attribute keeps side by side in a
// vertex (stage_table.h); a lane group of vertices is loaded with one 16-byte load per vertex
// and transposed in registers, and stored back with exactly the group's bytes per vertex.
// Specialised on the component count only: one variant each, whatever the stride or the
// attribute.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "kernels/stage_table.h"
#include "kernels/static_for.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

template <class L, int kComponents>
struct FormatStage {
  using F = typename L::F;
  static constexpr size_t kWidth = static_cast<size_t>(L::kWidth);

  // The component pointers are copied into locals first: vector stores may alias anything, so
  // through `components` every store would reload every pointer.
  static void unpack(const char* base, size_t stride, size_t count, size_t wide_count,
                     float* const* components) {
    float* to[kComponents];
    staticFor<kComponents>([&](auto c) { to[c] = components[c]; });
    const size_t wide = wide_count < count ? wide_count : count;
    size_t i = 0;
    for (; i + kWidth <= wide; i += kWidth) {
      F rows[4];
      L::template loadRows<kComponents>(base + i * stride, stride, rows);
      staticFor<kComponents>([&](auto c) { L::store(to[c] + i, rows[c]); });
    }
    // The last vertices of a stream: only the group's own bytes.
    for (; i < count; ++i) {
      for (int c = 0; c < kComponents; ++c) {
        std::memcpy(to[c] + i, base + i * stride + 4 * c, sizeof(float));
      }
    }
  }

  // Four 8-bit bone indices side by side in each vertex (SplitIndicesFn): split a lane group at
  // a time in registers, instead of four byte stores per vertex.
  static void splitIndices(const char* base, size_t stride, size_t count, uint8_t* const* to) {
    uint8_t* at[4] = {to[0], to[1], to[2], to[3]};
    size_t i = 0;
    for (; i + kWidth <= count; i += kWidth) {
      L::splitIndexWords(base + i * stride, stride, at);
      for (int j = 0; j < 4; ++j) at[j] += kWidth;
    }
    for (; i < count; ++i) {
      for (int j = 0; j < 4; ++j) to[j][i] = static_cast<uint8_t>(base[i * stride + j]);
    }
  }

  static void pack(const float* const* components, size_t count, char* base, size_t stride) {
    const float* from[kComponents];
    staticFor<kComponents>([&](auto c) { from[c] = components[c]; });
    size_t i = 0;
    for (; i + kWidth <= count; i += kWidth) {
      F rows[4] = {L::zero(), L::zero(), L::zero(), L::zero()};  // rows past the group: padding
      staticFor<kComponents>([&](auto c) { rows[c] = L::load(from[c] + i); });
      L::template storeRows<kComponents>(base + i * stride, stride, rows);
    }
    for (; i < count; ++i) {
      for (int c = 0; c < kComponents; ++c) {
        std::memcpy(base + i * stride + 4 * c, from[c] + i, sizeof(float));
      }
    }
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
