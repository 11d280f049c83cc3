// SPDX-License-Identifier: MIT
// THE kernel: one fused pass over a block of Lane::kWidth vertices, written once against the
// lane type of the including translation unit (lane_<isa>.h) and specialised at compile time on
// the influence count, the normal stage, the texgen stage and the precision. Everything else
// is a run-time constant of the call (KernelArgs), branched on once per block.
//
// Include after the lane header, with VERTEXPIPE_KERNEL_NAMESPACE defined: everything here
// lives in vertexpipe::kernels::<isa>, so the copies built with different ISA flags never meet.
//
// Skinning without gathers: for each vertex (lane) the weighted bone records are summed in
// their stored (AoS) layout, one full-width load and one multiply-add per block of kWidth
// floats, with the weight broadcast and the (clamped) bone index read as a scalar. The kWidth
// blended records are then transposed once per block into per-component vectors, so the cost
// of the transpose does not grow with the influence count. The rest is plain SoA math.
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
  // The record is blended in full-width chunks; the last chunk is moved back so that it ends at
  // the record's end (AVX-512: floats 0..15 and 8..23), never reading past the record.
  static constexpr int kChunks = (kBlendFloats + kWidth - 1) / kWidth;
  static_assert(kRecordFloats % kWidth == 0 || kWidth == 16, "record chunking");
  static constexpr int chunkStart(int chunk) {
    return chunk * kWidth + kWidth <= kRecordFloats ? chunk * kWidth : kRecordFloats - kWidth;
  }

  struct Call {
    bool right_handed;
    bool divide_per_vertex;
    bool implicit_last;
    uint32_t texcoord_count;
    bool want_position;  // P_c needed: an output or the texgen reads it
    bool index_u16;
  };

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

  // One block of kWidth vertices starting at `first`. kTail (masked lane types only): `valid` <
  // kWidth, and the masked loads and stores touch elements [first, first + valid) only.
  template <bool kTail>
  static void block(const FrameData& frame, const KernelArgs& args, const Call& call, size_t first,
                    size_t valid) {
    auto in = [&](const float* p) {
      if constexpr (kTail) {
        return L::loadN(p + first, valid);
      } else {
        return L::load(p + first);
      }
    };
    auto out = [&](float* p, F v) {
      if constexpr (kTail) {
        L::storeN(p + first, v, valid);
      } else {
        L::store(p + first, v);
      }
    };

    // Record components, SoA: m[0..11] the 3x4 rows, m[12..23] the normal rows (3 used of 4).
    // Indexed by compile-time constants only, so each m[c] is a register. A row of the output
    // is computed as soon as the chunk that completes its components is transposed, which lets
    // the registers of the consumed components be reused by the next chunk.
    F m[kRecordFloats];
    F pc[3] = {L::zero(), L::zero(), L::zero()};
    F nc[3] = {L::zero(), L::zero(), L::zero()};
    auto finishRows = [&](auto done) __attribute__((always_inline)) {
      staticFor<3>([&](auto r) __attribute__((always_inline)) {
        if constexpr (completedNow(4 * r + 3, done)) {
          if (call.want_position) {
            const F px = in(args.position[0]), py = in(args.position[1]);
            const F pz = in(args.position[2]);
            pc[r] =
                madd(m[4 * r + 2], pz, madd(m[4 * r + 1], py, madd(m[4 * r], px, m[4 * r + 3])));
          }
        }
        if constexpr (kHasNormal && completedNow(14 + 4 * r, done)) {
          const F nx = in(args.normal[0]), ny = in(args.normal[1]), nz = in(args.normal[2]);
          nc[r] = dot3(m[12 + 4 * r], m[13 + 4 * r], m[14 + 4 * r], nx, ny, nz);
        }
      });
    };
    if constexpr (kInfluences == 0) {
      staticFor<kBlendFloats>([&](auto c) { m[c] = L::set1(frame.model_view[c]); });
      staticFor<kChunks>([&](auto chunk) __attribute__((always_inline)) {
        finishRows(std::integral_constant<int, chunk + 1>{});
      });
    } else {
      // Only the per-lane index reads differ between the widths: the rest of the block is shared.
      Influence influences[kWidth][kInfluences];
      if (call.index_u16) {
        stage<kTail>(frame, args, call, args.index_u16, first, valid, influences);
      } else {
        stage<kTail>(frame, args, call, args.index_u8, first, valid, influences);
      }
      staticFor<kChunks>([&](auto chunk) __attribute__((always_inline)) {
        blendChunk<chunk>(influences, m);
        finishRows(std::integral_constant<int, chunk + 1>{});
      });
    }

    if (call.want_position) {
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

    F t[4];
    const uint32_t count = call.texcoord_count;
    for (uint32_t r = 0; r < count; ++r) {
      const float* row = frame.texture + 4 * r;
      if constexpr (kTexGen == TexGenStage::kPassThrough) {
        t[r] = madd(L::set1(row[1]), g[1], madd(L::set1(row[0]), g[0], L::set1(row[2])));
      } else if constexpr (kSphere) {
        t[r] = madd(L::set1(row[1]), g[1], madd(L::set1(row[0]), g[0], L::set1(row[3])));
      } else {
        t[r] = madd(L::set1(row[2]), g[2],
                    madd(L::set1(row[1]), g[1], madd(L::set1(row[0]), g[0], L::set1(row[3]))));
      }
    }
    if (call.divide_per_vertex) {
      for (uint32_t r = 0; r + 1 < count; ++r) t[r] = L::div(t[r], t[count - 1]);
      t[count - 1] = L::set1(1.0f);
    }
    for (uint32_t r = 0; r < count; ++r) out(args.out_texcoord[r], t[r]);
  }

  // One lane's influence: its (clamped) bone's record and its weight.
  struct Influence {
    const float* record;
    float weight;
  };

  // The influences of the block's lanes, read once per block (the chunks reuse them). Lanes past
  // `valid` (masked tails) take bone 0 with weight 0: their results are never stored.
  template <bool kTail, class Index>
  static void stage(const FrameData& frame, const KernelArgs& args, const Call& call,
                    const Index* const* indices, size_t first, size_t valid,
                    Influence (&influences)[kWidth][kInfluences]) {
    constexpr int kStored = kInfluences;  // weight streams present in explicit mode
    const uint32_t last_bone = frame.bone_count - 1;
    for (int lane = 0; lane < kWidth; ++lane) {
      if (kTail && static_cast<size_t>(lane) >= valid) {
        for (int j = 0; j < kInfluences; ++j) influences[lane][j] = {frame.palette, 0.0f};
        continue;
      }
      const size_t vertex = first + static_cast<size_t>(lane);
      float weight[kInfluences];
      if (call.implicit_last) {
        float sum = 0.0f;
        for (int j = 0; j + 1 < kInfluences; ++j) {
          weight[j] = args.weight[j][vertex];
          sum = j == 0 ? weight[j] : sum + weight[j];
        }
        weight[kInfluences - 1] = 1.0f - sum;
      } else {
        for (int j = 0; j < kStored; ++j) weight[j] = args.weight[j][vertex];
      }
      for (int j = 0; j < kInfluences; ++j) {
        uint32_t bone = indices[j][vertex];
        bone = bone < last_bone ? bone : last_bone;
        influences[lane][j] = {frame.palette + static_cast<size_t>(bone) * kRecordFloats,
                               weight[j]};
      }
    }
  }

  // Whether component `component` is known once chunks [0, done) are blended.
  static constexpr bool completedBy(int component, int done) {
    return done > 0 && component < chunkStart(done - 1) + kWidth;
  }
  // Whether chunk done - 1 is the one that completes `component`.
  static constexpr bool completedNow(int component, int done) {
    return completedBy(component, done) && !completedBy(component, done - 1);
  }
  // Whether chunk `chunk` is the first to hold `component` (overlapping AVX-512 chunks).
  static constexpr bool firstHolder(int chunk, int component) {
    return component < kBlendFloats && component >= chunkStart(chunk) &&
           component < chunkStart(chunk) + kWidth && !completedBy(component, chunk);
  }

  // Chunk `kChunk` of every lane's blended record (weights broadcast, one multiply-add per
  // influence, from the first influence up), transposed into the components it adds to m.
  template <int kChunk>
  [[gnu::always_inline]] static inline void blendChunk(
      const Influence (&influences)[kWidth][kInfluences], F* m) {
    constexpr int kStart = chunkStart(kChunk);
    F rows[kWidth];
    staticFor<kWidth>([&](auto lane) __attribute__((always_inline)) {
      const Influence* lane_influences = influences[lane];
      F sum = L::mul(L::set1(lane_influences[0].weight), L::load(lane_influences[0].record + kStart));
      staticFor<kInfluences - 1>([&](auto j) __attribute__((always_inline)) {
        const Influence& influence = lane_influences[j + 1];
        sum = madd(L::set1(influence.weight), L::load(influence.record + kStart), sum);
      });
      rows[lane] = sum;
    });
    L::transposeSquare(rows);
    staticFor<kWidth>([&](auto k) __attribute__((always_inline)) {
      if constexpr (firstHolder(kChunk, kStart + k)) m[kStart + k] = rows[k];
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
    block<false>(frame, local, call, 0, kWidth);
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
    for (size_t first = 0; first < full; first += kWidth) {
      block<false>(frame, args, call, first, kWidth);
    }
    if (full == args.count) return;
    if constexpr (L::kMaskedTail) {
      block<true>(frame, args, call, full, args.count - full);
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
