// SPDX-License-Identifier: MIT
// The transform stage: linear-blend skinning (or the one model-view matrix of an unskinned
// mesh), writing the camera-space position P_c and normal N_c of a block, and, for a scene with
// tangents, the tangent T_c by the blended 3x3 and its handedness w. Specialised on the
// influence count (0..4, or kRunTimeInfluences for 5..8: the first four unrolled as in the
// 4-influence variant, the others in a loop over BlockArgs::influences), where the normal's
// rows come from (NormalSource) and the multiply-add policy; index width and weight mode are
// run-time flags of the call.
//
// Skinning without gathers. For a run of lane groups, each influence's bone indices are read
// as vectors, clamped and scaled into the byte offsets of the lanes' records, and stored (see
// RecordOffsets); then, for a lane group (kWidth vertices), each lane's record address is one
// load of its offset, and each influence's weights are read as one vector and splat to each
// lane in registers.
// Then, influence by influence, every lane adds its weighted bone record in its stored (AoS)
// layout: one full-width load and one multiply-add per kWidth floats of record. The kWidth
// blended records are transposed once per lane group into per-component vectors, so the cost
// of the transpose does not grow with the influence count. The rest is plain SoA math.
// Going influence by influence rather than lane by lane gives every step kWidth independent
// multiply-adds instead of one dependent chain per lane.
// How a record is cut depends on the register file: in passes of L::kChunksPerPass chunks (the
// accumulators of one pass must fit in registers), or, where the lane type has half vectors and
// the record is one and a half vectors (AVX2 with 12 floats, AVX-512 with 24), in one pass of a
// full vector per lane and a half vector per lane shared by two lanes (lanes l and
// l + kWidth / 2), whose halves then need no transposing of their own lane order.
//
// Scheduling choices: five properties of the lane type, each measured per ISA
// (docs/benchmark.md, "Row inputs loaded again", "Offsets ahead, rows by input" and "The
// palette pointer, and the traffic alone"), decide how the compiler is steered where the same
// arithmetic schedules differently on each register file:
// - L::reloadsRowInputs(normal, wide_record, tangent): the rows load their inputs again after
//   the blend instead of keeping them live across it (reloaded());
// - L::kOffsetsAhead: the record offsets of the next run of vertices are computed before this
//   run is blended, rather than just before it is;
// - L::kRowsByInput: a one-and-a-half blend's rows are computed input by input, each input
//   loaded once (finishColumns), rather than row by row as each row's components complete;
// - L::kPairedOffsets: two lanes' record offsets are read with one 64-bit load and split with a
//   shift (one load fewer where loads bound the loop), rather than one 32-bit load each (two
//   instructions fewer a pair where instructions do);
// - L::kOffsetsByPointer: the lane groups of a run reach their offsets through a pointer that
//   advances with them, rather than by the group's index in the run (which GCC keeps in a
//   stack slot in some loops, and in registers in others).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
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
  // Influences kFixed.. of a kRunTime variant are blended in a loop over the call's count.
  static constexpr bool kRunTime = kInfluences == kRunTimeInfluences;
  static constexpr int kFixed = kRunTime ? kFixedInfluences : kInfluences;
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
  static constexpr float kInfinity = std::numeric_limits<float>::infinity();

  // The influences of one lane group: each influence's record offsets (computed for its run)
  // and its weights.
  static constexpr int kStoredInfluences = kRunTime          ? kMaxInfluences
                                           : kInfluences > 0 ? kInfluences
                                                             : 1;
  static constexpr int kRecordShift = kStride == 32 ? 7 : 6;
  static_assert(sizeof(float) * kStride == 1u << kRecordShift, "records are 64 or 128 bytes");
  // The lanes' record offsets are computed for a run of lane groups in a loop of their own,
  // so that the blend reads a lane's offset with one load. Where L::kOffsetsAhead, for the
  // next run while this one is blended (two buffers of 64 vertices: the blend's record loads
  // wait on a load of an offset stored long before); elsewhere just before the run is blended
  // (one buffer of 128), see "Scheduling choices" above.
  static constexpr size_t kOffsetRun = L::kOffsetsAhead ? 64 : 128;
  static constexpr size_t kOffsetBuffers = L::kOffsetsAhead ? 2 : 1;
  static_assert(kOffsetRun % kWidth == 0, "a run of offsets holds whole lane groups");
  struct RecordOffsets {
    alignas(64) uint32_t lane[kOffsetRun / kWidth][kStoredInfluences][kWidth];
  };
  struct Influences {
    const uint32_t (*offsets)[kWidth];  // [influence][lane]: byte offsets in the palette
    F weight[kStoredInfluences];
    uint32_t count;  // kFixed, or the call's count in a kRunTime variant
  };

  // Byte offsets of the records of the lane groups in [first, end) (multiples of kWidth).
  static void recordOffsets(const FrameData& frame, const BlockArgs& b, size_t first, size_t end,
                            RecordOffsets* out) {
    const uint32_t last_bone = frame.bone_count - 1;
    const bool u16 = (b.flags & kFlagIndexU16) != 0;
    const bool words = (b.flags & kFlagIndexWords) != 0;
    const uint32_t count = kRunTime ? b.influences : kFixed;
    for (size_t at = first; at < end; at += kWidth) {
      uint32_t(*to)[kWidth] = out->lane[(at - first) / kWidth];
      for (uint32_t j = 0; j < count; ++j) {
        const uint8_t* word = words ? b.index_words[j / 4] : nullptr;
        if (word != nullptr) {
          L::template recordOffsets<kRecordShift>(word + 4 * at, static_cast<int>(j % 4), last_bone,
                                                  to[j]);
        } else if (u16) {
          L::template recordOffsets<kRecordShift>(b.index_u16[j] + at, last_bone, to[j]);
        } else {
          L::template recordOffsets<kRecordShift>(b.index_u8[j] + at, last_bone, to[j]);
        }
      }
    }
  }

  // kUnitWeight: one influence whose weight is implicit, so exactly 1 (rigid skinning): a
  // compile-time constant, so the blend is the record itself, with no splats or multiplies.
  template <bool kUnitWeight>
  [[gnu::always_inline]] static inline Influences readInfluences(
      const BlockArgs& b, const float* const* weights, size_t first,
      const uint32_t (*offsets)[kWidth]) {
    Influences group;
    group.count = kRunTime ? b.influences : kFixed;
    group.offsets = offsets;
    if constexpr (kUnitWeight) {
      group.weight[0] = L::set1(1.0f);
    } else if (b.flags & kFlagImplicitLast) {
      // The last weight is 1 - (w0 + w1 + ...), summed in stream order. A kRunTime variant
      // stores all of its first kFixed weights.
      constexpr int kFixedStored = kRunTime ? kFixed : kFixed - 1;
      F sum = L::zero();
      staticFor<kFixedStored>([&](auto j) __attribute__((always_inline)) {
        group.weight[j] = L::load(weights[j] + first);
        sum = j == 0 ? group.weight[j] : L::add(sum, group.weight[j]);
      });
      if constexpr (kRunTime) {
        for (uint32_t j = kFixed; j + 1 < group.count; ++j) {
          group.weight[j] = L::load(weights[j] + first);
          sum = L::add(sum, group.weight[j]);
        }
      }
      group.weight[group.count - 1] = L::sub(L::set1(1.0f), sum);
    } else {
      auto loadWeight = [&](auto j) __attribute__((always_inline)) {
        group.weight[j] = L::load(weights[j] + first);
      };
      staticFor<kFixed>(loadWeight);
      if constexpr (kRunTime) {
        for (uint32_t j = kFixed; j < group.count; ++j) loadWeight(j);
      }
    }
    return group;
  }

  // Lane kLane's record of influence j.
  template <int kLane>
  [[gnu::always_inline]] static inline const float* record(const float* palette,
                                                           const uint32_t* offsets) {
    uint32_t offset;
    if constexpr (kWidth > 1 && L::kPairedOffsets) {
      // Two lanes' offsets in one load (L::kPairedOffsets). Lane 2k is the low half: the SIMD
      // lane types are x86's, little-endian.
      uint64_t pair;
      std::memcpy(&pair, offsets + (kLane & ~1), sizeof pair);
      offset = (kLane & 1) != 0 ? static_cast<uint32_t>(pair >> 32) : static_cast<uint32_t>(pair);
    } else {
      offset = offsets[kLane];
    }
    return reinterpret_cast<const float*>(reinterpret_cast<const char*>(palette) + offset);
  }

  // sum = w * x for the first influence, sum += w * x for the others: the same order on every
  // lane type, so deterministic mode stays bit-identical.
  template <bool kFirstInfluence>
  [[gnu::always_inline]] static inline void accumulate(F& sum, F w, F x) {
    if constexpr (kFirstInfluence) {
      sum = L::mul(w, x);
    } else {
      sum = M::madd(w, x, sum);
    }
  }

  // Chunks [kFirst, kEnd) of every lane's blended record, transposed into the components they
  // add to m.
  template <int kFirst, int kEnd>
  [[gnu::always_inline]] static inline void blendPass(const float* palette, const Influences& group,
                                                      F* m) {
    constexpr int kCount = kEnd - kFirst;
    F rows[kCount][kWidth];
    // Influence j's weighted chunks into rows (the first influence initialises them).
    auto add = [&](auto first_influence, uint32_t j) __attribute__((always_inline)) {
      const auto splats = L::weightSplats(group.weight[j]);
      staticFor<kWidth>([&](auto lane) __attribute__((always_inline)) {
        const float* r = record<lane>(palette, group.offsets[j]);
        const F w = L::template splat<lane>(splats);
        staticFor<kCount>([&](auto c) __attribute__((always_inline)) {
          accumulate<first_influence>(rows[c][lane], w, L::load(r + chunkStart(kFirst + c)));
        });
      });
    };
    staticFor<kFixed>([&](auto j)
                          __attribute__((always_inline)) { add(std::bool_constant<j == 0>{}, j); });
    if constexpr (kRunTime) {
      for (uint32_t j = kFixed; j < group.count; ++j) add(std::false_type{}, j);
    }
    staticFor<kCount>([&](auto c) __attribute__((always_inline)) {
      L::transposeSquare(rows[c]);
      constexpr int kStart = chunkStart(kFirst + c);
      staticFor<kWidth>([&](auto k) __attribute__((always_inline)) {
        if constexpr (kStart + k < kBlendFloats) m[kStart + k] = rows[c][k];
      });
    });
  }

  // The blend of kOneAndHalf records: full[l] = lane l's floats [0, kWidth); halves[p] = the
  // floats [kWidth, kBlendFloats) of lane p (low half) and of lane p + kWidth / 2 (high half).
  [[gnu::always_inline]] static inline void blendOneAndHalf(const float* palette,
                                                            const Influences& group, F* full,
                                                            F* halves) {
    auto add = [&](auto first_influence, uint32_t j) __attribute__((always_inline)) {
      const auto splats = L::weightSplats(group.weight[j]);
      staticFor<kWidth>([&](auto lane) __attribute__((always_inline)) {
        const float* r = record<lane>(palette, group.offsets[j]);
        accumulate<first_influence>(full[lane], L::template splat<lane>(splats), L::load(r));
      });
      staticFor<kWidth / 2>([&](auto pair) __attribute__((always_inline)) {
        const float* low = record<pair>(palette, group.offsets[j]);
        const float* high = record<pair + kWidth / 2>(palette, group.offsets[j]);
        const F w = L::template splatPair<pair>(group.weight[j], splats);
        accumulate<first_influence>(halves[pair], w, L::loadHalves(low + kWidth, high + kWidth));
      });
    };
    staticFor<kFixed>([&](auto j)
                          __attribute__((always_inline)) { add(std::bool_constant<j == 0>{}, j); });
    if constexpr (kRunTime) {
      for (uint32_t j = kFixed; j < group.count; ++j) add(std::false_type{}, j);
    }
  }

  // The tangent's w: -w (the sign bit flipped, exact for every w) where det < mirror_limit,
  // else w bit for bit. mirror_limit is 0 to flip where the 3x3 mirrors, -Inf never to flip
  // (no determinant is below it), so the sign rule is a constant of the call, not a branch.
  [[gnu::always_inline]] static inline F signedW(const F* m, F w, F mirror_limit) {
    // det = row0 . (row1 x row2), the rows of the blended 3x3.
    const F c0 = M::nmadd(m[6], m[9], L::mul(m[5], m[10]));
    const F c1 = M::nmadd(m[4], m[10], L::mul(m[6], m[8]));
    const F c2 = M::nmadd(m[5], m[8], L::mul(m[4], m[9]));
    const F det = M::dot3(m[0], m[1], m[2], c0, c1, c2);
    return L::select(L::less(det, mirror_limit), L::negate(w), w);
  }

  // The same pointer, which the compiler must assume changed (kReload), so that what is read
  // through it is read again (from L1) instead of kept in registers or on the stack: each row
  // of P_c, N_c and T_c loads its inputs again, which the blended rows need registers for
  // (where it pays depends on the ISA's registers and on what bounds its loop,
  // L::reloadsRowInputs; never without skinning, whose record stays in registers), and a
  // blend pass after the first reads its weights and offsets again.
  template <bool kReload, class Pointer>
  [[gnu::always_inline]] static inline Pointer reloaded(Pointer p) {
    if constexpr (kReload) asm("" : "+r"(p));
    return p;
  }

  // One lane group at `first`; kWantPosition: P_c is written; kWantTangent: T_c and its w are
  // (with P_c: tangent scenes always compute P_c). `model_view` is the caller's local copy of
  // the unskinned record (a local, the output stores cannot alias it, and its broadcasts stay
  // out of the loop).
  template <bool kWantPosition, bool kWantTangent, bool kUnitWeight>
  [[gnu::always_inline]] static inline void group(const float* palette, const BlockArgs& b,
                                                  const float* model_view, F mirror_limit,
                                                  size_t first, const uint32_t (*offsets)[kWidth]) {
    // Record components, SoA: m[0..11] the 3x4 rows, m[12..23] the normal rows (3 used of 4).
    // Indexed by compile-time constants only, so each m[c] is a register. A row of the output
    // is computed as soon as the pass that completes its components is transposed, which lets
    // the registers of the consumed components be reused by the next pass.
    F m[kBlendFloats];
    F pc[3], nc[3], tc[3];
    constexpr bool kReload =
        kInfluences > 0 && L::reloadsRowInputs(kHasNormal, kBlendFloats > 12, kWantTangent);
    auto finishRows = [&](auto before, auto after) __attribute__((always_inline)) {
      constexpr auto completed = [](int component, int chunks_before, int chunks_after) {
        return component >= chunkStart(chunks_before) && component < chunkStart(chunks_after);
      };
      staticFor<3>([&](auto r) __attribute__((always_inline)) {
        if constexpr (completed(4 * r + 3, before, after)) {
          if constexpr (kWantPosition) {
            const float* const* position = reloaded<kReload>(b.position);
            const F px = L::load(position[0] + first), py = L::load(position[1] + first);
            const F pz = L::load(position[2] + first);
            pc[r] = M::madd(m[4 * r + 2], pz,
                            M::madd(m[4 * r + 1], py, M::madd(m[4 * r], px, m[4 * r + 3])));
          }
          if constexpr (kWantTangent) {
            const float* const* tangent = reloaded<kReload>(b.tangent);
            const F tx = L::load(tangent[0] + first), ty = L::load(tangent[1] + first);
            const F tz = L::load(tangent[2] + first);
            tc[r] = M::dot3(m[4 * r], m[4 * r + 1], m[4 * r + 2], tx, ty, tz);
          }
          if constexpr (kRecordSource == NormalSource::kBoneMatrix) {
            const float* const* normal = reloaded<kReload>(b.normal);
            const F nx = L::load(normal[0] + first), ny = L::load(normal[1] + first);
            const F nz = L::load(normal[2] + first);
            nc[r] = M::dot3(m[4 * r], m[4 * r + 1], m[4 * r + 2], nx, ny, nz);
          }
        }
        if constexpr (kRecordSource == NormalSource::kNormalMatrix &&
                      completed(kNormalRowsOffset + 2 + 4 * r, before, after)) {
          const float* const* normal = reloaded<kReload>(b.normal);
          const F nx = L::load(normal[0] + first), ny = L::load(normal[1] + first);
          const F nz = L::load(normal[2] + first);
          constexpr int kRow = kNormalRowsOffset + 4 * r;
          nc[r] = M::dot3(m[kRow], m[kRow + 1], m[kRow + 2], nx, ny, nz);
        }
      });
    };
    // The rows of a one-and-a-half blend, all at once, input by input (L::kRowsByInput): each
    // input vector is loaded once, after the blend (kReload: its pointer depends on the blend's
    // last component, so the compiler cannot move the load above the blend and keep it live
    // across it), and multiplied into the three rows that use it.
    auto finishColumns = [&]() __attribute__((always_inline)) {
      auto columns = [&](const float* const* in, int row, bool translate, F* out)
          __attribute__((always_inline)) {
        if constexpr (kReload) asm("" : "+r"(in) : "v"(m[kBlendFloats - 1].v));
        staticFor<3>([&](auto k) __attribute__((always_inline)) {
          const F x = L::load(in[k] + first);
          staticFor<3>([&](auto r) __attribute__((always_inline)) {
            const F a = m[row + 4 * r + k];
            if constexpr (k == 0) {
              out[r] = translate ? M::madd(a, x, m[row + 4 * r + 3]) : L::mul(a, x);
            } else {
              out[r] = M::madd(a, x, out[r]);
            }
          });
        });
      };
      if constexpr (kWantPosition) columns(b.position, 0, true, pc);
      if constexpr (kWantTangent) columns(b.tangent, 0, false, tc);
      if constexpr (kRecordSource == NormalSource::kBoneMatrix) columns(b.normal, 0, false, nc);
      if constexpr (kRecordSource == NormalSource::kNormalMatrix) {
        columns(b.normal, kNormalRowsOffset, false, nc);
      }
    };
    if constexpr (kInfluences == 0) {
      staticFor<kBlendFloats>([&](auto c) { m[c] = L::set1(model_view[c]); });
      finishRows(Int<0>{}, Int<kChunks>{});
    } else {
      const Influences influences = readInfluences<kUnitWeight>(b, b.weight, first, offsets);
      if constexpr (kOneAndHalf) {
        F full[kWidth], halves[kWidth / 2];
        blendOneAndHalf(palette, influences, full, halves);
        L::transposeSquare(full);
        staticFor<kWidth>([&](auto k) __attribute__((always_inline)) { m[k] = full[k]; });
        if constexpr (!L::kRowsByInput) finishRows(Int<0>{}, Int<1>{});
        L::transposeHalves(halves);
        staticFor<kWidth / 2>([&](auto k)
                                  __attribute__((always_inline)) { m[kWidth + k] = halves[k]; });
        if constexpr (L::kRowsByInput) {
          finishColumns();
        } else {
          finishRows(Int<1>{}, Int<2>{});
        }
      } else {
        staticFor<kPasses>([&](auto pass) __attribute__((always_inline)) {
          constexpr int kFirst = pass * kChunksPerPass;
          constexpr int kEnd =
              kFirst + kChunksPerPass < kChunks ? kFirst + kChunksPerPass : kChunks;
          // A pass after the first reads its weights and record offsets again, through
          // pointers the compiler must assume changed: otherwise it keeps every lane's splat
          // weights and offsets of the first pass for the later ones, on the stack (they
          // outnumber the registers), and reloads them, and loads are what bounds the blend,
          // the shuffles that splat again are not (docs/benchmark.md).
          if constexpr (pass == 0) {
            blendPass<kFirst, kEnd>(palette, influences, m);
          } else {
            blendPass<kFirst, kEnd>(palette,
                                    readInfluences<kUnitWeight>(b, reloaded<true>(b.weight), first,
                                                                reloaded<true>(offsets)),
                                    m);
          }
          finishRows(Int<kFirst>{}, Int<kEnd>{});
        });
      }
    }
    if constexpr (kWantPosition) {
      staticFor<3>([&](auto r) { L::store(b.camera_position[r] + first, pc[r]); });
    }
    if constexpr (kHasNormal) {
      staticFor<3>([&](auto r) { L::store(b.camera_normal[r] + first, nc[r]); });
    }
    if constexpr (kWantTangent) {
      staticFor<3>([&](auto r) { L::store(b.camera_tangent[r] + first, tc[r]); });
      const F w = signedW(m, L::load(b.tangent[3] + first), mirror_limit);
      L::store(b.camera_tangent[3] + first, w);
    }
  }

  static void run(const FrameData& frame, const BlockArgs& block) {
    // A local copy: the stores to the output arrays cannot alias it, so its pointers stay in
    // registers instead of being reloaded for every lane group.
    const BlockArgs b = block;
    // The palette pointer too: read through `frame` in each lane group, every record load of
    // the group waited on two dependent loads (the frame's address from the stack, then the
    // palette's) instead of on its offset alone.
    const float* const palette = frame.palette;
    // Whether P_c is written is a compile-time switch of the loop: as a run-time branch inside
    // it, the compiler splits the blend's loads from its arithmetic around the branch and spills.
    float model_view[kInfluences == 0 ? kBlendFloats : 1];
    if constexpr (kInfluences == 0) {
      for (int c = 0; c < kBlendFloats; ++c) model_view[c] = frame.model_view[c];
    }
    // So is whether T_c is written: a scene without tangents runs the loops it ran before.
    const F mirror_limit = L::set1((b.flags & kFlagFlipMirrored) != 0 ? 0.0f : -kInfinity);
    RecordOffsets offsets[kOffsetBuffers];
    auto runEnd = [&](size_t run) {
      return run + kOffsetRun < b.count ? run + kOffsetRun : b.count;
    };
    auto offsetsOf = [&](size_t run) __attribute__((always_inline)) {
      if constexpr (kInfluences > 0) {
        recordOffsets(frame, b, run, runEnd(run), &offsets[(run / kOffsetRun) % kOffsetBuffers]);
      }
    };
    auto each = [&](auto want_position, auto want_tangent, auto unit_weight)
        __attribute__((always_inline)) {
      if (L::kOffsetsAhead && b.count > 0) offsetsOf(0);
      for (size_t run = 0; run < b.count; run += kOffsetRun) {
        const size_t end = runEnd(run);
        if (!L::kOffsetsAhead) {
          offsetsOf(run);
        } else if (end < b.count) {
          offsetsOf(end);
        }
        const RecordOffsets& these = offsets[(run / kOffsetRun) % kOffsetBuffers];
        const uint32_t(*lane)[kStoredInfluences][kWidth] = these.lane;
        for (size_t first = run; first < end; first += kWidth, ++lane) {
          group<want_position, want_tangent, unit_weight>(
              palette, b, model_view, mirror_limit, first,
              L::kOffsetsByPointer ? *lane : these.lane[(first - run) / kWidth]);
        }
      }
    };
    auto loops = [&](auto unit_weight) __attribute__((always_inline)) {
      if (b.camera_tangent[0] != nullptr) {
        each(std::true_type{}, std::true_type{}, unit_weight);
      } else if (!kHasNormal || b.camera_position[0] != nullptr) {
        each(std::true_type{}, std::false_type{}, unit_weight);
      } else {
        each(std::false_type{}, std::false_type{}, unit_weight);
      }
    };
    if constexpr (kInfluences == 1) {
      if ((b.flags & kFlagImplicitLast) != 0) {
        loops(std::true_type{});
        return;
      }
    }
    loops(std::false_type{});
  }
};

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
