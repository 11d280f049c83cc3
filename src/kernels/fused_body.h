// SPDX-License-Identifier: MIT
// THE kernel: one fused pass over a block of Lane::kWidth vertices, written once against the
// lane type of the including translation unit (lane_<isa>.h) and specialised at compile time on
// the influence count, the normal stage, the texgen stage and the precision. Everything else
// is a run-time constant of the call (KernelArgs), branched on once per block.
//
// Include after the lane header, with VERTEXPIPE_KERNEL_NAMESPACE defined: everything here
// lives in vertexpipe::kernels::<isa>, so the copies built with different ISA flags never meet.
//
// Skinning without gathers: the block's bone indices are turned into record offsets and its
// weights staged with a few vector operations; then for each vertex (lane) the weighted bone
// records are summed in their stored (AoS) layout, one full-width load and one multiply-add per
// kWidth floats of record, with the weight broadcast and the offset read as a scalar. The kWidth
// blended records are then transposed once per block into per-component vectors, so the cost
// of the transpose does not grow with the influence count. The rest is plain SoA math.
// How the 24 floats of a record are cut depends on the register file: in passes of
// L::kChunksPerPass chunks (SSE4.1: three 4-float chunks per pass), or, where the lane type
// has half vectors and the record is one and a half vectors (AVX-512), in one pass of a full
// and a half vector per lane. Measured on this project's Zen 5 (docs/benchmark.md): 96-byte
// records crossing cache lines, weights kept live across chunks, and a per-lane scalar staging
// loop each cost between a fifth and a half of the skinned throughput.
//
// Order of operations is fixed and written out below (madd chains from the constant term up),
// so deterministic mode, which only turns fusing off, is bit-identical on every lane type.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>

#include "kernels/kernel_slices.h"
#include "kernels/kernel_table.h"
#include "kernels/static_for.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

// L is the including TU's Lane (a parameter so that the masked-tail operations, which only
// masked lane types define, are looked up only where they are used).
template <class L, int kInfluences, NormalStage kNormal, TexGenStage kTexGen,
          PrecisionStage kPrecision>
struct FusedKernel {
  using F = typename L::F;
  static constexpr int kWidth = L::kWidth;
  static constexpr bool kFma = L::kHasFma && kPrecision != PrecisionStage::kDeterministic;
  static constexpr bool kEstimate =
      kPrecision == PrecisionStage::kFast || kPrecision == PrecisionStage::kRefined;
  static constexpr bool kHasNormal = kNormal != NormalStage::kNone;
  // Positions-only scenes blend only the 3x4 half of each record.
  static constexpr int kBlendFloats = kHasNormal ? kRecordFloats : kRecordPositionFloats;
  // The record is blended in full-width chunks from its start; the last one may run into the
  // record's padding (AVX-512: floats 0..15 and 16..31), never past the record.
  static constexpr int kChunks = (kBlendFloats + kWidth - 1) / kWidth;
  static_assert(kRecordStride % kWidth == 0, "chunks tile the record");
  static constexpr int chunkStart(int chunk) { return chunk * kWidth; }
  static constexpr int kChunksPerPass = L::kChunksPerPass < kChunks ? L::kChunksPerPass : kChunks;
  static constexpr int kPasses = (kChunks + kChunksPerPass - 1) / kChunksPerPass;
  template <int kValue>
  using Int = std::integral_constant<int, kValue>;
  // A record of one and a half vectors (AVX-512 and normals: 16 + 8 floats) is blended in one
  // pass per lane instead of two chunks: each lane's offsets and broadcast weights are read
  // once for both parts, and the second part is done in half vectors, which pair lanes l and
  // l + 8 into one full vector for the transpose.
  static constexpr bool kOneAndHalf =
      L::kHalfVectors && kBlendFloats == kWidth + kWidth / 2 && kInfluences > 0;

  struct Call {
    bool right_handed;
    bool divide_per_vertex;
    bool implicit_last;
    uint32_t texcoord_count;
    bool want_position;  // P_c needed: an output or the texgen reads it
    bool index_u16;
  };

  // P_c is needed: always when the texgen reads it (a compile-time constant, so those kernels
  // carry no branch on it), else when an output asks for it.
  static bool wantPosition(const Call& call) {
    return texGenNeedsPosition(kTexGen) || call.want_position;
  }

  static F madd(F a, F b, F c) { return L::template madd<kFma>(a, b, c); }
  static F nmadd(F a, F b, F c) { return L::template nmadd<kFma>(a, b, c); }
  static F dot3(F ax, F ay, F az, F bx, F by, F bz) {
    return madd(az, bz, madd(ay, by, L::mul(ax, bx)));
  }

  // x / |x| per docs/semantics.md decisions 4 and 5; the zero vector stays zero.
  static void normalize(F& x, F& y, F& z) {
    const F zero = L::zero();
    if constexpr (kEstimate) {
      const F length2 = dot3(x, y, z, x, y, z);
      F inverse = L::rsqrtEstimate(length2);
      if constexpr (kPrecision == PrecisionStage::kRefined) {
        // One Newton-Raphson step: r' = r * (1.5 - 0.5 * a * r * r).
        const F half_a = L::mul(L::set1(0.5f), length2);
        const F correction = nmadd(L::mul(half_a, inverse), inverse, L::set1(1.5f));
        inverse = L::mul(inverse, correction);
      }
      const auto is_zero = L::equal(length2, zero);
      x = L::select(is_zero, zero, L::mul(x, inverse));
      y = L::select(is_zero, zero, L::mul(y, inverse));
      z = L::select(is_zero, zero, L::mul(z, inverse));
    } else {
      // Scale by a power of two (exact) so that the largest component lands in [1, 4): no
      // overflow or underflow in the squares over the whole finite range, denormals included.
      const F largest = L::max(L::abs(x), L::max(L::abs(y), L::abs(z)));
      const F scale = L::exponentScale(largest);
      const F sx = L::mul(x, scale), sy = L::mul(y, scale), sz = L::mul(z, scale);
      const F length2 = dot3(sx, sy, sz, sx, sy, sz);
      const F inverse = L::div(L::set1(1.0f), L::sqrt(length2));
      // x * 0 is 0 for finite x and NaN for Inf or NaN: an Inf or NaN component poisons all three.
      const F poison = L::add(L::add(L::mul(x, zero), L::mul(y, zero)), L::mul(z, zero));
      const auto is_zero = L::equal(length2, zero);
      x = L::add(L::select(is_zero, zero, L::mul(sx, inverse)), poison);
      y = L::add(L::select(is_zero, zero, L::mul(sy, inverse)), poison);
      z = L::add(L::select(is_zero, zero, L::mul(sz, inverse)), poison);
    }
  }

  // Sphere map of R (decision 6): returns s and t before the texture matrix.
  static void sphereMap(const Call& call, F rx, F ry, F rz, F& s, F& t) {
    const F half = L::set1(0.5f);
    // Left-handed uses (1 - Rz) and t = 1/2 - Ry/m; right-handed (Rz + 1) and t = 1/2 + Ry/m.
    // Multiplying by +-1 is exact, so both are the same IEEE operations as the formulas.
    const F sign = L::set1(call.right_handed ? 1.0f : -1.0f);
    const F q = L::add(L::mul(sign, rz), L::set1(1.0f));
    F x = rx, y = ry, w = q;
    F inverse_m;
    if constexpr (kEstimate) {
      const F length2 = dot3(x, y, w, x, y, w);
      F inverse = L::rsqrtEstimate(length2);
      if constexpr (kPrecision == PrecisionStage::kRefined) {
        const F half_a = L::mul(half, length2);
        inverse = L::mul(inverse, nmadd(L::mul(half_a, inverse), inverse, L::set1(1.5f)));
      }
      inverse_m = L::mul(half, inverse);
      const auto is_zero = L::equal(length2, L::zero());
      inverse_m = L::select(is_zero, L::zero(), inverse_m);
    } else {
      const F largest = L::max(L::abs(x), L::max(L::abs(y), L::abs(w)));
      const F scale = L::exponentScale(largest);
      x = L::mul(x, scale);
      y = L::mul(y, scale);
      w = L::mul(w, scale);
      const F length = L::sqrt(dot3(x, y, w, x, y, w));
      const auto is_zero = L::equal(length, L::zero());
      inverse_m = L::select(is_zero, L::zero(), L::div(half, length));
    }
    // m == 0 gives inverse_m == 0 and so (1/2, 1/2).
    s = madd(x, inverse_m, half);
    t = madd(L::mul(sign, y), inverse_m, half);
  }

  // Elements [first, first + kWidth) of a stream; kTail: [first, first + valid) only (masked).
  template <bool kTail>
  [[gnu::always_inline]] static inline F loadBlock(const float* p, size_t first, size_t valid) {
    if constexpr (kTail) {
      return L::loadN(p + first, valid);
    } else {
      static_cast<void>(valid);
      return L::load(p + first);
    }
  }

  // One block of kWidth vertices starting at `first`. kTail (masked lane types only): `valid` <
  // kWidth, and the masked loads and stores touch elements [first, first + valid) only.
  // Skinned: `staged` holds this block's influences when the previous block staged them (else
  // the block stages its own), and `stage_next`, when not null, receives the next full block's.
  template <bool kTail, class Staged>
  static void block(const FrameData& frame, const KernelArgs& args, const Call& call, size_t first,
                    size_t valid, const Staged* staged, Staged* stage_next) {
    auto in = [&](const float* p) { return loadBlock<kTail>(p, first, valid); };
    auto out = [&](float* p, F v) {
      if constexpr (kTail) {
        L::storeN(p + first, v, valid);
      } else {
        L::store(p + first, v);
      }
    };

    // Record components, SoA: m[0..11] the 3x4 rows, m[12..23] the normal rows (3 used of 4).
    // Indexed by compile-time constants only, so each m[c] is a register. A row of the output
    // is computed as soon as the pass that completes its components is transposed, which lets
    // the registers of the consumed components be reused by the next pass.
    F m[kRecordFloats];
    F pc[3] = {L::zero(), L::zero(), L::zero()};
    F nc[3] = {L::zero(), L::zero(), L::zero()};
    // The rows whose last component is among chunks [before, after).
    auto finishRows = [&](auto before, auto after) __attribute__((always_inline)) {
      constexpr auto completed = [](int component, int chunks_before, int chunks_after) {
        return component >= chunkStart(chunks_before) && component < chunkStart(chunks_after);
      };
      staticFor<3>([&](auto r) __attribute__((always_inline)) {
        if constexpr (completed(4 * r + 3, before, after)) {
          if (wantPosition(call)) {
            const F px = in(args.position[0]), py = in(args.position[1]);
            const F pz = in(args.position[2]);
            pc[r] =
                madd(m[4 * r + 2], pz, madd(m[4 * r + 1], py, madd(m[4 * r], px, m[4 * r + 3])));
          }
        }
        if constexpr (kHasNormal && completed(14 + 4 * r, before, after)) {
          const F nx = in(args.normal[0]), ny = in(args.normal[1]), nz = in(args.normal[2]);
          nc[r] = dot3(m[12 + 4 * r], m[13 + 4 * r], m[14 + 4 * r], nx, ny, nz);
        }
      });
    };
    if constexpr (kInfluences == 0) {
      staticFor<kBlendFloats>([&](auto c) { m[c] = L::set1(frame.model_view[c]); });
      finishRows(Int<0>{}, Int<kChunks>{});
    } else {
      Influences own;
      if (staged == nullptr) {
        stageBlock<kTail>(frame, args, call, first, valid, own);
        staged = &own;
      }
      if (stage_next != nullptr)
        stageBlock<false>(frame, args, call, first + kWidth, kWidth, *stage_next);
      if constexpr (kOneAndHalf) {
        F full[kWidth], halves[kWidth / 2];
        blendOneAndHalf(frame.palette, *staged, full, halves);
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
          blendPass<kFirst, kEnd>(frame.palette, *staged, m);
          finishRows(Int<kFirst>{}, Int<kEnd>{});
        });
      }
    }

    if (wantPosition(call)) {
      if (args.out_position[0]) {
        for (int r = 0; r < 3; ++r) out(args.out_position[r], pc[r]);
      }
      if (args.out_clip[0]) {
        for (int r = 0; r < 4; ++r) {
          const float* row = frame.projection + 4 * r;
          out(args.out_clip[r],
              madd(L::set1(row[2]), pc[2],
                   madd(L::set1(row[1]), pc[1], madd(L::set1(row[0]), pc[0], L::set1(row[3])))));
        }
      }
    }

    if constexpr (kHasNormal) {
      if constexpr (kNormal == NormalStage::kTransformNormalize) normalize(nc[0], nc[1], nc[2]);
      if (args.out_normal[0]) {
        for (int r = 0; r < 3; ++r) out(args.out_normal[r], nc[r]);
      }
    }

    if constexpr (kTexGen != TexGenStage::kNone) {
      if (args.out_texcoord[0]) texcoords(frame, args, call, pc, nc, in, out);
    }
  }

  template <class In, class Out>
  static void texcoords(const FrameData& frame, const KernelArgs& args, const Call& call,
                        const F* pc, const F* nc, const In& in, const Out& out) {
    // The generated coordinate t = (g0, g1, g2, g3) with compile-time known constant tails.
    F g[3];
    if constexpr (kTexGen == TexGenStage::kPassThrough) {
      g[0] = in(args.texcoord[0]);
      g[1] = in(args.texcoord[1]);
    } else if constexpr (kTexGen == TexGenStage::kCameraNormal) {
      for (int c = 0; c < 3; ++c) g[c] = nc[c];
    } else if constexpr (kTexGen == TexGenStage::kCameraPosition) {
      for (int c = 0; c < 3; ++c) g[c] = pc[c];
    } else if constexpr (kTexGen == TexGenStage::kReflectLocal ||
                         kTexGen == TexGenStage::kSphereLocal) {
      // R = I - 2 (N.I) N, I = nrm(P_c): the eye-to-vertex direction reflected.
      F ix = pc[0], iy = pc[1], iz = pc[2];
      normalize(ix, iy, iz);
      const F d = dot3(nc[0], nc[1], nc[2], ix, iy, iz);
      const F d2 = L::add(d, d);
      g[0] = nmadd(d2, nc[0], ix);
      g[1] = nmadd(d2, nc[1], iy);
      g[2] = nmadd(d2, nc[2], iz);
    } else {
      // Orthogonal viewer: R = f - 2 (N.f) N with f = (0, 0, sign); N.f = sign * Nz exactly.
      const F sign = L::set1(call.right_handed ? -1.0f : 1.0f);
      const F d = L::mul(sign, nc[2]);
      const F d2 = L::add(d, d);
      g[0] = nmadd(d2, nc[0], L::zero());
      g[1] = nmadd(d2, nc[1], L::zero());
      g[2] = nmadd(d2, nc[2], sign);
    }
    constexpr bool kSphere =
        kTexGen == TexGenStage::kSphereLocal || kTexGen == TexGenStage::kSphereOrthogonal;
    if constexpr (kSphere) sphereMap(call, g[0], g[1], g[2], g[0], g[1]);

    // Rows 0 and 1 always, 2 and 3 when the count asks for them. Every index into t is a
    // compile-time constant, so t stays in registers: loops to the run-time count kept it on
    // the stack, and those stores and reloads competed with the blend's loads (docs/benchmark.md).
    const uint32_t count = call.texcoord_count;
    F t[4] = {L::zero(), L::zero(), L::zero(), L::zero()};
    staticFor<4>([&](auto r) __attribute__((always_inline)) {
      if (r >= 2 && r >= count) return;
      const float* row = frame.texture + 4 * r;
      if constexpr (kTexGen == TexGenStage::kPassThrough) {
        t[r] = madd(L::set1(row[1]), g[1], madd(L::set1(row[0]), g[0], L::set1(row[2])));
      } else if constexpr (kSphere) {
        t[r] = madd(L::set1(row[1]), g[1], madd(L::set1(row[0]), g[0], L::set1(row[3])));
      } else {
        t[r] = madd(L::set1(row[2]), g[2],
                    madd(L::set1(row[1]), g[1], madd(L::set1(row[0]), g[0], L::set1(row[3]))));
      }
    });
    if (call.divide_per_vertex) {
      // The first count - 1 components divided by the last, which becomes 1.
      const F last = count == 2 ? t[1] : count == 3 ? t[2] : t[3];
      staticFor<3>([&](auto r) __attribute__((always_inline)) {
        if (r + 1 < count) t[r] = L::div(t[r], last);
      });
      staticFor<4>([&](auto r) __attribute__((always_inline)) {
        if (r + 1 == count) t[r] = L::set1(1.0f);
      });
    }
    staticFor<4>([&](auto r) __attribute__((always_inline)) {
      if (r < count) out(args.out_texcoord[r], t[r]);
    });
  }

  // The block's influences, staged once per block with vector loads (the chunks reuse them):
  // for influence j and lane l, the offset of the lane's clamped bone record in the palette and
  // its weight. Lanes past `valid` (masked tails) read index 0 and weight 0 (bone 0; an implicit
  // weight of 1): finite values whose results are never stored.
  struct Influences {
    alignas(64) uint32_t offset[kInfluences][kWidth];
    alignas(64) float weight[kInfluences][kWidth];
  };
  struct Unstaged {};  // what block() is given when the kernel does not skin
  using Staging = std::conditional_t<(kInfluences > 0), Influences, Unstaged>;

  // Stages block [first, first + valid): the read of the influences is then far ahead of their
  // use. Read back right after they are stored, the vector stores of the offsets and weights
  // cannot be forwarded to the scalar loads and broadcasts of the blend, which then wait for
  // the stores to reach the cache: staging one block ahead measured 12 to 20 per cent faster on
  // AVX2 and AVX-512 (docs/benchmark.md).
  template <bool kTail>
  static void stageBlock(const FrameData& frame, const KernelArgs& args, const Call& call,
                         size_t first, size_t valid, Influences& staged) {
    if (call.index_u16) {
      stage<kTail>(frame, args, call, args.index_u16, first, valid, staged);
    } else {
      stage<kTail>(frame, args, call, args.index_u8, first, valid, staged);
    }
  }

  template <bool kTail, class Index>
  static void stage(const FrameData& frame, const KernelArgs& args, const Call& call,
                    const Index* const* indices, size_t first, size_t valid, Influences& staged) {
    auto in = [&](const float* p) { return loadBlock<kTail>(p, first, valid); };
    const uint32_t last_bone = frame.bone_count - 1;
    staticFor<kInfluences>([&](auto j) __attribute__((always_inline)) {
      if constexpr (kTail) {
        // Index loads are not masked (AVX-512F has no byte or word masking): copy the valid ones.
        Index padded[kWidth] = {};
        for (size_t lane = 0; lane < valid; ++lane) padded[lane] = indices[j][first + lane];
        L::template recordOffsets<kRecordStride>(padded, last_bone, staged.offset[j]);
      } else {
        L::template recordOffsets<kRecordStride>(indices[j] + first, last_bone, staged.offset[j]);
      }
    });
    if (call.implicit_last) {
      // The last weight is 1 - (w0 + w1 + ...), summed in stream order.
      F sum = L::zero();
      staticFor<kInfluences - 1>([&](auto j) __attribute__((always_inline)) {
        const F weight = in(args.weight[j]);
        L::store(staged.weight[j], weight);
        sum = j == 0 ? weight : L::add(sum, weight);
      });
      L::store(staged.weight[kInfluences - 1], L::sub(L::set1(1.0f), sum));
    } else {
      staticFor<kInfluences>([&](auto j) __attribute__((always_inline)) {
        L::store(staged.weight[j], in(args.weight[j]));
      });
    }
  }

  // A compiler barrier between passes: every offset and weight is then read again from
  // `staged`, one scalar load or broadcast each. Left alone, the compiler keeps those of one
  // pass alive for the next: kWidth x kInfluences vectors, far more than the register file, so
  // they spill, which costs more than the L1 loads (they run on the load ports, beside the
  // multiply-adds).
  [[gnu::always_inline]] static inline void rereadStaged(const Influences& staged) {
    asm volatile("" : : "r"(&staged) : "memory");
  }

  // The two steps of a lane's blend, from the first influence up: sum = w * record chunk, then
  // sum += w * record chunk. A lane type may provide its own (L::kHasBlendSteps: AVX-512, where
  // the compiler's own schedule of these loads spills, lane_avx512.h); the others measured
  // best as plain loads and multiply-adds.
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
      return madd(L::set1(*weight), L::load(record), sum);
    }
  }

  // Chunks [kFirst, kEnd) of every lane's blended record (weights broadcast, one multiply-add
  // per influence, from the first influence up), transposed into the components they add to m.
  // One pass reads each lane's offsets and weights once for all its chunks: as many chunks as
  // the lane type's registers hold accumulators for (L::kChunksPerPass).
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
  // floats [kWidth, kRecordFloats) of lane l (low half) and of lane l + kWidth / 2 (high half).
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

  // The tail of a lane type without masked memory operations: the valid elements are copied
  // into a zeroed lane-sized scratch, the block runs on it as on any full block, and only the
  // valid results are copied out. Lanes past `valid` read index 0 and weight 0 (finite values)
  // and their results are dropped.
  static void tailThroughScratch(const FrameData& frame, const KernelArgs& args, const Call& call,
                                 size_t first, size_t valid) {
    struct Scratch {
      float position[3][kWidth], normal[3][kWidth], texcoord[2][kWidth], weight[4][kWidth];
      float out_position[3][kWidth], out_clip[4][kWidth], out_normal[3][kWidth];
      float out_texcoord[4][kWidth];
      uint16_t index_u16[4][kWidth];
      uint8_t index_u8[4][kWidth];
    } scratch{};
    KernelArgs local = args;
    auto copyIn = [&](const float* const* from, const float** to, float(*buffer)[kWidth], int n) {
      for (int c = 0; c < n; ++c) {
        if (from[c] == nullptr) continue;
        for (size_t i = 0; i < valid; ++i) buffer[c][i] = from[c][first + i];
        to[c] = buffer[c];
      }
    };
    copyIn(args.position, local.position, scratch.position, 3);
    copyIn(args.normal, local.normal, scratch.normal, 3);
    copyIn(args.texcoord, local.texcoord, scratch.texcoord, 2);
    copyIn(args.weight, local.weight, scratch.weight, 4);
    for (int j = 0; j < kInfluences; ++j) {
      if (call.index_u16) {
        for (size_t i = 0; i < valid; ++i) scratch.index_u16[j][i] = args.index_u16[j][first + i];
        local.index_u16[j] = scratch.index_u16[j];
      } else {
        for (size_t i = 0; i < valid; ++i) scratch.index_u8[j][i] = args.index_u8[j][first + i];
        local.index_u8[j] = scratch.index_u8[j];
      }
    }
    auto redirect = [&](float* const* to, float** local_to, float(*buffer)[kWidth], int n) {
      for (int c = 0; c < n; ++c) {
        if (to[c] != nullptr) local_to[c] = buffer[c];
      }
    };
    redirect(args.out_position, local.out_position, scratch.out_position, 3);
    redirect(args.out_clip, local.out_clip, scratch.out_clip, 4);
    redirect(args.out_normal, local.out_normal, scratch.out_normal, 3);
    redirect(args.out_texcoord, local.out_texcoord, scratch.out_texcoord, 4);
    block<false, Staging>(frame, local, call, 0, kWidth, nullptr, nullptr);
    auto copyOut = [&](float* const* to, float(*buffer)[kWidth], int n) {
      for (int c = 0; c < n; ++c) {
        if (to[c] == nullptr) continue;
        for (size_t i = 0; i < valid; ++i) to[c][first + i] = buffer[c][i];
      }
    };
    copyOut(args.out_position, scratch.out_position, 3);
    copyOut(args.out_clip, scratch.out_clip, 4);
    copyOut(args.out_normal, scratch.out_normal, 3);
    copyOut(args.out_texcoord, scratch.out_texcoord, 4);
  }

  static void run(const FrameData& frame, const KernelArgs& args) {
    Call call;
    call.right_handed = (args.flags & kFlagRightHanded) != 0;
    call.divide_per_vertex = (args.flags & kFlagDividePerVertex) != 0;
    call.implicit_last = (args.flags & kFlagImplicitLast) != 0;
    call.index_u16 = (args.flags & kFlagIndexU16) != 0;
    call.texcoord_count = args.texcoord_count;
    call.want_position = args.out_position[0] != nullptr || args.out_clip[0] != nullptr ||
                         texGenNeedsPosition(kTexGen);
    const size_t full = args.count - args.count % kWidth;
    if constexpr (kInfluences > 0) {
      // Each full block stages the next one's influences (stageBlock says why).
      Influences staged[2];
      if (full > 0) stageBlock<false>(frame, args, call, 0, kWidth, staged[0]);
      int current = 0;
      for (size_t first = 0; first < full; first += kWidth) {
        Influences* next = first + kWidth < full ? &staged[current ^ 1] : nullptr;
        block<false>(frame, args, call, first, kWidth, &staged[current], next);
        current ^= 1;
      }
    } else {
      for (size_t first = 0; first < full; first += kWidth) {
        block<false, Staging>(frame, args, call, first, kWidth, nullptr, nullptr);
      }
    }
    if (full == args.count) return;
    if constexpr (L::kMaskedTail) {
      block<true, Staging>(frame, args, call, full, args.count - full, nullptr, nullptr);
    } else {
      tailThroughScratch(frame, args, call, full, args.count - full);
    }
  }
};

// The variants of one influence count, constant-initialised: no code runs to build them, so
// asking for the table of an ISA the CPU lacks is harmless.
template <int kInfluences, int kNormal, int kTexGen, int kPrecision>
constexpr KernelFn variant() {
  constexpr auto normal = static_cast<NormalStage>(kNormal);
  constexpr auto texgen = static_cast<TexGenStage>(kTexGen);
  constexpr auto precision = static_cast<PrecisionStage>(kPrecision);
  if constexpr (!validCombination(normal, texgen)) {
    return nullptr;
  } else {
    return &FusedKernel<Lane, kInfluences, normal, texgen,
                        canonicalPrecision(normal, texgen, precision)>::run;
  }
}

template <int kInfluences, int kNormal, int kTexGen, int... kP>
constexpr void fillPrecisions(InfluenceSlice& slice, std::integer_sequence<int, kP...>) {
  ((slice.fn[kNormal][kTexGen][kP] = variant<kInfluences, kNormal, kTexGen, kP>()), ...);
}
template <int kInfluences, int kNormal, int... kT>
constexpr void fillTexGens(InfluenceSlice& slice, std::integer_sequence<int, kT...>) {
  (fillPrecisions<kInfluences, kNormal, kT>(slice, std::make_integer_sequence<int, kPrecisions>{}),
   ...);
}
template <int kInfluences, int... kN>
constexpr void fillNormals(InfluenceSlice& slice, std::integer_sequence<int, kN...>) {
  (fillTexGens<kInfluences, kN>(slice, std::make_integer_sequence<int, kTexGenStages>{}), ...);
}

template <int kInfluences>
constexpr InfluenceSlice makeSlice() {
  InfluenceSlice slice{};
  fillNormals<kInfluences>(slice, std::make_integer_sequence<int, kNormalStages>{});
  return slice;
}

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
