// SPDX-License-Identifier: MIT
// The format stages: strided (interleaved) streams in and out of the packed arrays the other
// stages work on. An input group is the 1..L::kSpanWords consecutive words of a vertex that
// one load per vertex reaches (stage_table.h): a lane group of vertices is loaded with one
// load per vertex and transposed in registers. An output group is the same, stored back with one
// store per vertex where the caller allows the store to cover more than the group (bytes it
// writes afterwards), else with exactly the group's bytes. Specialised on the word or component
// count only: one variant each, whatever the stride or the attributes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "kernels/stage_table.h"
#include "kernels/static_for.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

// kComponents: the words of an input group (unpack), or the floats of an output group (pack).
template <class L, int kComponents>
struct FormatStage {
  using F = typename L::F;
  static constexpr size_t kWidth = static_cast<size_t>(L::kWidth);
  static constexpr int kPaddedRows = kComponents <= 4 ? 4 : 8;  // what storeRows transposes

  // The word pointers are copied into locals first: vector stores may alias anything, so
  // through `words` every store would reload every pointer.
  static void unpack(const char* base, size_t stride, size_t count, size_t wide_count,
                     float* const* words) {
    float* to[kComponents];
    staticFor<kComponents>([&](auto c) { to[c] = words[c]; });
    const size_t wide = wide_count < count ? wide_count : count;
    size_t i = 0;
    for (; i + kWidth <= wide; i += kWidth) {
      F rows[kMaxGroupWords];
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

  static void pack(const float* const* components, size_t count, size_t wide_count, char* base,
                   size_t stride) {
    const float* from[kComponents];
    staticFor<kComponents>([&](auto c) { from[c] = components[c]; });
    const size_t wide = wide_count < count ? wide_count : count;
    size_t i = 0;
    auto lanes = [&](auto store_wide) {
      // Rows past the group are padding; the padding of a wide store lands on bytes the caller
      // writes afterwards.
      F rows[kPaddedRows];
      staticFor<kPaddedRows>([&](auto c) {
        if constexpr (c < kComponents) {
          rows[c] = L::load(from[c] + i);
        } else {
          rows[c] = L::zero();
        }
      });
      L::template storeRows<kComponents, store_wide>(base + i * stride, stride, rows);
    };
    for (; i + kWidth <= wide; i += kWidth) lanes(std::true_type{});
    for (; i + kWidth <= count; i += kWidth) lanes(std::false_type{});
    for (; i < count; ++i) {
      for (int c = 0; c < kComponents; ++c) {
        std::memcpy(base + i * stride + 4 * c, from[c] + i, sizeof(float));
      }
    }
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
