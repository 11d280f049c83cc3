// SPDX-License-Identifier: MIT
// The transform stage: linear-blend skinning (or the one model-view matrix of an unskinned
// mesh), writing the camera-space position P_c and normal N_c of a block. Specialised on the
// influence count, where the normal's rows come from (NormalSource) and the multiply-add
// policy; index width and weight mode are run-time flags of the call.
//
// Skinning without gathers: the block's bone indices are turned into record offsets and its
// weights staged with a few vector operations; then for each vertex (lane) the weighted bone
// records are summed in their stored (AoS) layout, one full-width load and one multiply-add per
// kWidth floats of record, with the weight broadcast and the offset read as a scalar. The kWidth
// blended records are then transposed once per lane group into per-component vectors, so the
// cost of the transpose does not grow with the influence count. The rest is plain SoA math.
// How a record is cut depends on the register file: in passes of L::kChunksPerPass chunks, or,
// where the lane type has half vectors and the record is one and a half vectors (AVX2 with 12
// floats, AVX-512 with 24), in one pass of a full and a half vector per lane, the halves of two
// lanes then sharing one vector for the transpose.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "kernels/stage_table.h"
#include "kernels/static_for.h"
#include "kernels/vector_math.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

template <class L, int kInfluences, NormalSource kSource, bool kFmaWanted>
struct TransformStage {
  using F = typename L::F;
  using M = VectorMath<L, kFmaWanted>;
  static constexpr bool kFma = M::kFma;
  static constexpr int kWidth = L::kWidth;
  static constexpr bool kHasNormal = kSource != NormalSource::kNone;
  // Without skinning the model-view record always carries its normal rows.
  static constexpr NormalSource kRecordSource =
      kInfluences == 0 && kHasNormal ? NormalSource::kNormalMatrix : kSource;
  static constexpr int kBlendFloats = recordFloats(kRecordSource);
  static constexpr int kStride = recordStride(kRecordSource);
  // The record is blended in full-width chunks from its start; the last one may run into the
  // record's zero padding (AVX-512 with 12 floats: floats 0..15), never past the record.
  static constexpr int kChunks = (kBlendFloats + kWidth - 1) / kWidth;
  static_assert(kStride % kWidth == 0 || kWidth > kStride, "chunks tile the record");
  static_assert(kChunks * kWidth <= kStride || kInfluences == 0, "chunks stay in the record");
  static constexpr int chunkStart(int chunk) { return chunk * kWidth; }
  static constexpr int kChunksPerPass = L::kChunksPerPass < kChunks ? L::kChunksPerPass : kChunks;
  static constexpr int kPasses = (kChunks + kChunksPerPass - 1) / kChunksPerPass;
  static constexpr bool kOneAndHalf =
      L::kHalfVectors && kBlendFloats == kWidth + kWidth / 2 && kInfluences > 0;
  template <int kValue>
  using Int = std::integral_constant<int, kValue>;

  // The influences of one lane group, staged with vector loads: for influence j and lane l, the
  // offset of the lane's clamped bone record in the palette and its weight.
  struct Influences {
    alignas(64) uint32_t offset[kInfluences > 0 ? kInfluences : 1][kWidth];
    alignas(64) float weight[kInfluences > 0 ? kInfluences : 1][kWidth];
  };

  template <class Index>
  [[gnu::always_inline]] static inline void stage(const FrameData& frame, const BlockArgs& b,
                                                  const Index* const* indices, size_t first,
                                                  Influences& staged) {
    const uint32_t last_bone = frame.bone_count - 1;
    staticFor<kInfluences>([&](auto j) __attribute__((always_inline)) {
      L::template recordOffsets<kStride>(indices[j] + first, last_bone, staged.offset[j]);
    });
    if (b.flags & kFlagImplicitLast) {
      // The last weight is 1 - (w0 + w1 + ...), summed in stream order.
      F sum = L::zero();
      staticFor<kInfluences - 1>([&](auto j) __attribute__((always_inline)) {
        const F weight = L::load(b.weight[j] + first);
        L::store(staged.weight[j], weight);
        sum = j == 0 ? weight : L::add(sum, weight);
      });
      L::store(staged.weight[kInfluences - 1], L::sub(L::set1(1.0f), sum));
    } else {
      staticFor<kInfluences>([&](auto j) __attribute__((always_inline)) {
        L::store(staged.weight[j], L::load(b.weight[j] + first));
      });
    }
  }

  // Reading the influences far ahead of their use: read back right after they are stored, the
  // vector stores of the offsets and weights cannot be forwarded to the scalar loads and
  // broadcasts of the blend, which then wait for the stores to reach the cache.
  static void stageGroup(const FrameData& frame, const BlockArgs& b, size_t first,
                         Influences& staged) {
    if (b.flags & kFlagIndexU16) {
      stage(frame, b, b.index_u16, first, staged);
    } else {
      stage(frame, b, b.index_u8, first, staged);
    }
  }

  // A compiler barrier between passes: every offset and weight is then read again from
  // `staged`, one scalar load or broadcast each. Left alone, the compiler keeps those of one
  // pass alive for the next: kWidth x kInfluences values, more than the register file holds,
  // so they spill, which costs more than the L1 loads.
  [[gnu::always_inline]] static inline void rereadStaged(const Influences& staged) {
    asm volatile("" : : "r"(&staged) : "memory");
  }

  // The two steps of a lane's blend, from the first influence up: sum = w * record chunk, then
  // sum += w * record chunk. A lane type may provide its own (L::kHasBlendSteps, where the
  // compiler's own schedule of these loads spills: lane_avx512.h).
  [[gnu::always_inline]] static inline F blendFirst(const float* weight, const float* record) {
    if constexpr (L::kHasBlendSteps) {
      return L::blendFirst(weight, record);
    } else {
      return L::mul(L::set1(*weight), L::load(record));
    }
  }
  [[gnu::always_inline]] static inline F blendNext(F sum, const float* weight,
                                                   const float* record) {
    if constexpr (L::kHasBlendSteps) {
      return L::template blendNext<kFma>(sum, weight, record);
    } else {
      return M::madd(L::set1(*weight), L::load(record), sum);
    }
  }

  // Chunks [kFirst, kEnd) of every lane's blended record, transposed into the components they
  // add to m. One pass reads each lane's offsets and weights once for all its chunks.
  template <int kFirst, int kEnd>
  [[gnu::always_inline]] static inline void blendPass(const float* palette,
                                                      const Influences& staged, F* m) {
    constexpr int kCount = kEnd - kFirst;
    if constexpr (kWidth > 1 && kFirst > 0) rereadStaged(staged);
    F rows[kCount][kWidth];
    staticFor<kWidth>([&](auto lane) __attribute__((always_inline)) {
      const float* record = palette + staged.offset[0][lane];
      const float* weight = &staged.weight[0][lane];
      staticFor<kCount>([&](auto c) __attribute__((always_inline)) {
        rows[c][lane] = blendFirst(weight, record + chunkStart(kFirst + c));
      });
      staticFor<kInfluences - 1>([&](auto j) __attribute__((always_inline)) {
        const float* next = palette + staged.offset[j + 1][lane];
        const float* next_weight = &staged.weight[j + 1][lane];
        staticFor<kCount>([&](auto c) __attribute__((always_inline)) {
          rows[c][lane] = blendNext(rows[c][lane], next_weight, next + chunkStart(kFirst + c));
        });
      });
    });
    staticFor<kCount>([&](auto c) __attribute__((always_inline)) {
      L::transposeSquare(rows[c]);
      constexpr int kStart = chunkStart(kFirst + c);
      staticFor<kWidth>([&](auto k) __attribute__((always_inline)) {
        if constexpr (kStart + k < kBlendFloats) m[kStart + k] = rows[c][k];
      });
    });
  }

  // The blend of kOneAndHalf records: full[l] = lane l's floats [0, kWidth); halves[l] = the
  // floats [kWidth, kBlendFloats) of lane l (low half) and of lane l + kWidth / 2 (high half).
  // Same operations, in the same order, as blendPass: deterministic mode stays bit-identical.
  [[gnu::always_inline]] static inline void blendOneAndHalf(const float* palette,
                                                            const Influences& staged, F* full,
                                                            F* halves) {
    using H = typename L::H;
    auto blendLane = [&](auto lane, H& half) __attribute__((always_inline)) {
      L::blendFirstOneAndHalf(&staged.weight[0][lane], palette + staged.offset[0][lane], full[lane],
                              half);
      staticFor<kInfluences - 1>([&](auto j) __attribute__((always_inline)) {
        L::template blendNextOneAndHalf<kFma>(
            &staged.weight[j + 1][lane], palette + staged.offset[j + 1][lane], full[lane], half);
      });
    };
    staticFor<kWidth / 2>([&](auto lane) __attribute__((always_inline)) {
      H low, high;
      blendLane(lane, low);
      blendLane(std::integral_constant<int, lane + kWidth / 2>{}, high);
      halves[lane] = L::joinHalves(low, high);
    });
  }

  // One lane group at `first`. `staged` holds its influences; `stage_next`, when not null,
  // receives the next group's.
  [[gnu::always_inline]] static inline void group(const FrameData& frame, const BlockArgs& b,
                                                  size_t first, const Influences& staged,
                                                  Influences* stage_next, bool want_position) {
    // Record components, SoA: m[0..11] the 3x4 rows, m[12..23] the normal rows (3 used of 4).
    // Indexed by compile-time constants only, so each m[c] is a register. A row of the output
    // is computed as soon as the pass that completes its components is transposed, which lets
    // the registers of the consumed components be reused by the next pass.
    F m[kBlendFloats];
    F pc[3], nc[3];
    auto finishRows = [&](auto before, auto after) __attribute__((always_inline)) {
      constexpr auto completed = [](int component, int chunks_before, int chunks_after) {
        return component >= chunkStart(chunks_before) && component < chunkStart(chunks_after);
      };
      staticFor<3>([&](auto r) __attribute__((always_inline)) {
        if constexpr (completed(4 * r + 3, before, after)) {
          if (want_position) {
            const F px = L::load(b.position[0] + first), py = L::load(b.position[1] + first);
            const F pz = L::load(b.position[2] + first);
            pc[r] = M::madd(m[4 * r + 2], pz,
                            M::madd(m[4 * r + 1], py, M::madd(m[4 * r], px, m[4 * r + 3])));
          }
          if constexpr (kRecordSource == NormalSource::kBoneMatrix) {
            const F nx = L::load(b.normal[0] + first), ny = L::load(b.normal[1] + first);
            const F nz = L::load(b.normal[2] + first);
            nc[r] = M::dot3(m[4 * r], m[4 * r + 1], m[4 * r + 2], nx, ny, nz);
          }
        }
        if constexpr (kRecordSource == NormalSource::kNormalMatrix &&
                      completed(kNormalRowsOffset + 2 + 4 * r, before, after)) {
          const F nx = L::load(b.normal[0] + first), ny = L::load(b.normal[1] + first);
          const F nz = L::load(b.normal[2] + first);
          constexpr int kRow = kNormalRowsOffset + 4 * r;
          nc[r] = M::dot3(m[kRow], m[kRow + 1], m[kRow + 2], nx, ny, nz);
        }
      });
    };
    if constexpr (kInfluences == 0) {
      static_cast<void>(staged);
      static_cast<void>(stage_next);
      staticFor<kBlendFloats>([&](auto c) { m[c] = L::set1(frame.model_view[c]); });
      finishRows(Int<0>{}, Int<kChunks>{});
    } else {
      if (stage_next != nullptr) stageGroup(frame, b, first + kWidth, *stage_next);
      if constexpr (kOneAndHalf) {
        F full[kWidth], halves[kWidth / 2];
        blendOneAndHalf(frame.palette, staged, full, halves);
        L::transposeSquare(full);
        staticFor<kWidth>([&](auto k) __attribute__((always_inline)) { m[k] = full[k]; });
        finishRows(Int<0>{}, Int<1>{});
        L::transposeHalves(halves);
        staticFor<kWidth / 2>([&](auto k)
                                  __attribute__((always_inline)) { m[kWidth + k] = halves[k]; });
        finishRows(Int<1>{}, Int<2>{});
      } else {
        staticFor<kPasses>([&](auto pass) __attribute__((always_inline)) {
          constexpr int kFirst = pass * kChunksPerPass;
          constexpr int kEnd =
              kFirst + kChunksPerPass < kChunks ? kFirst + kChunksPerPass : kChunks;
          blendPass<kFirst, kEnd>(frame.palette, staged, m);
          finishRows(Int<kFirst>{}, Int<kEnd>{});
        });
      }
    }
    if (want_position) {
      staticFor<3>([&](auto r) { L::store(b.camera_position[r] + first, pc[r]); });
    }
    if constexpr (kHasNormal) {
      staticFor<3>([&](auto r) { L::store(b.camera_normal[r] + first, nc[r]); });
    }
  }

  static void run(const FrameData& frame, const BlockArgs& b) {
    const bool want_position = b.camera_position[0] != nullptr;
    if constexpr (kInfluences > 0) {
      // Each lane group stages the next one's influences (stageGroup says why).
      Influences staged[2];
      if (b.count > 0) stageGroup(frame, b, 0, staged[0]);
      int current = 0;
      for (size_t first = 0; first < b.count; first += kWidth) {
        Influences* next = first + kWidth < b.count ? &staged[current ^ 1] : nullptr;
        group(frame, b, first, staged[current], next, want_position);
        current ^= 1;
      }
    } else {
      const Influences none{};
      for (size_t first = 0; first < b.count; first += kWidth) {
        group(frame, b, first, none, nullptr, want_position);
      }
    }
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
