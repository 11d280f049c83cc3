// SPDX-License-Identifier: MIT
// vertexpipe-blend-floor: how fast the AVX2 positions + normals blend can run on this core,
// measured on a hand-written copy of its loop, so that the library's loop has a measured
// floor to be compared with (docs/benchmark.md, "Offsets ahead, rows by input, and the floor").
//
// The work is the peer benchmark's case: 4 influences, 64 bones, 12-float records (one 64-byte
// line a bone), bone-matrix normals, SoA streams, 4096 vertices (in L2). The same algorithm as
// the library's AVX2 transform (stage_transform.h): per lane group of 8 vertices, each lane's
// record address from a stored byte offset (two lanes' offsets in one 64-bit load), each
// influence's weights one vector load splat in registers (vperm2f128 + vpermilps), every
// lane's record added in its stored layout (one full vector, and a half vector shared by lanes
// l and l + 4), then an 8x8 and two 4x4 transposes and the SoA transform. Each case is that
// loop with parts taken away or done differently:
//   skeleton            the record, weight and input loads, splats and multiply-adds, the
//                       stores, offsets precomputed; no transposes, no transform (the blended
//                       vectors are summed into the outputs): the loads' floor of the design;
//   skeleton, reloads   the same with each of the 3 rows loading its 6 inputs again;
//   one-load halves     the skeleton with one load a half vector (wrong data): what a vector
//                       load costs;
//   kernel              the whole loop, inputs loaded once and used input by input, offsets
//                       precomputed for the whole mesh (plus the offsets pass alone);
//   kernel, runs        the whole loop as the library runs it: offsets of a run of 128
//                       vertices computed just before it is blended, implicit last weight;
//                       and with the next run's offsets computed ahead (two runs of 64).
// Cycles per vertex against a chain of dependent adds timed just before each case (the core
// clock); best of 2000 calls. x86-64 with GCC or Clang; the cases run where the CPU has AVX2
// and FMA and are reported as not run otherwise.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <type_traits>
#include <utility>

#if !defined(__x86_64__) || !(defined(__GNUC__) || defined(__clang__))
int main() {
  std::fprintf(stderr, "vertexpipe-blend-floor: x86-64 with GCC or Clang only\n");
  return 2;
}
#else
#include <immintrin.h>

#include "measuring/measuring.h"

VERTEXPIPE_MEASURED_AVX2_BEGIN

namespace {

constexpr int kVertices = 4096;
constexpr int kInfluences = 4;
constexpr int kBones = 64;
constexpr int kGroups = kVertices / 8;

alignas(64) float g_palette[kBones * 16];
float* g_in[6];   // position x, y, z, normal x, y, z
float* g_out[6];  // the same, camera space
float* g_weight[kInfluences];
uint8_t* g_index[kInfluences];
uint32_t* g_offsets;  // [group][influence][lane]: byte offsets of the records

enum class Rows { kNone, kReloaded, kByInput };
enum class Halves { kRecord, kOneLoad };

// f(integral_constant<int, k>) for k = 0 .. kCount - 1: intrinsics' immediates from a loop.
template <class F, int... k>
[[gnu::always_inline]] inline void unrolledOver(F& f, std::integer_sequence<int, k...>) {
  (f(std::integral_constant<int, k>{}), ...);
}
template <int kCount, class F>
[[gnu::always_inline]] inline void unrolled(F&& f) {
  unrolledOver(f, std::make_integer_sequence<int, kCount>{});
}

uint32_t laneOffset(const uint32_t* offsets, int lane) {
  uint64_t pair;
  std::memcpy(&pair, offsets + (lane & ~1), sizeof pair);
  return (lane & 1) != 0 ? static_cast<uint32_t>(pair >> 32) : static_cast<uint32_t>(pair);
}
const float* recordAt(uint32_t offset) {
  return reinterpret_cast<const float*>(reinterpret_cast<const char*>(g_palette) + offset);
}

[[gnu::always_inline]] inline void transposeSquare(__m256* rows) {
  __m256 t[8], u[8];
  for (int k = 0; k < 4; ++k) {
    t[2 * k] = _mm256_unpacklo_ps(rows[2 * k], rows[2 * k + 1]);
    t[2 * k + 1] = _mm256_unpackhi_ps(rows[2 * k], rows[2 * k + 1]);
  }
  for (int k = 0; k < 2; ++k) {
    u[4 * k] = _mm256_shuffle_ps(t[4 * k], t[4 * k + 2], 0x44);
    u[4 * k + 1] = _mm256_shuffle_ps(t[4 * k], t[4 * k + 2], 0xEE);
    u[4 * k + 2] = _mm256_shuffle_ps(t[4 * k + 1], t[4 * k + 3], 0x44);
    u[4 * k + 3] = _mm256_shuffle_ps(t[4 * k + 1], t[4 * k + 3], 0xEE);
  }
  for (int q = 0; q < 4; ++q) {
    rows[q] = _mm256_permute2f128_ps(u[q], u[4 + q], 0x20);
    rows[4 + q] = _mm256_permute2f128_ps(u[q], u[4 + q], 0x31);
  }
}
[[gnu::always_inline]] inline void transposeHalves(__m256* rows) {
  const __m256 t0 = _mm256_unpacklo_ps(rows[0], rows[1]);
  const __m256 t1 = _mm256_unpackhi_ps(rows[0], rows[1]);
  const __m256 t2 = _mm256_unpacklo_ps(rows[2], rows[3]);
  const __m256 t3 = _mm256_unpackhi_ps(rows[2], rows[3]);
  rows[0] = _mm256_shuffle_ps(t0, t2, 0x44);
  rows[1] = _mm256_shuffle_ps(t0, t2, 0xEE);
  rows[2] = _mm256_shuffle_ps(t1, t3, 0x44);
  rows[3] = _mm256_shuffle_ps(t1, t3, 0xEE);
}

// One lane group: `offsets` its [influence][lane] record offsets.
template <Rows kRows, Halves kHalves, bool kImplicitLast, bool kTransform>
[[gnu::always_inline]] inline void group(int g, const uint32_t* offsets) {
  const int first = g * 8;
  __m256 weights[kInfluences], sum = _mm256_setzero_ps();
  for (int j = 0; j < kInfluences; ++j) {
    if (kImplicitLast && j == kInfluences - 1) {
      weights[j] = _mm256_sub_ps(_mm256_set1_ps(1.0f), sum);
    } else {
      weights[j] = _mm256_loadu_ps(g_weight[j] + first);
      sum = j == 0 ? weights[j] : _mm256_add_ps(sum, weights[j]);
    }
  }
  __m256 full[8], halves[4];
#pragma GCC unroll 4
  for (int j = 0; j < kInfluences; ++j) {
    const __m256 w = weights[j];
    const __m256 low = _mm256_permute2f128_ps(w, w, 0x00),
                 high = _mm256_permute2f128_ps(w, w, 0x11);
    const uint32_t* o = offsets + 8 * j;
    unrolled<8>([&](auto l) __attribute__((always_inline)) {
      const __m256 s = _mm256_permute_ps(l < 4 ? low : high, (l % 4) * 0x55);
      const __m256 x = _mm256_loadu_ps(recordAt(laneOffset(o, l)));
      full[l] = j == 0 ? _mm256_mul_ps(s, x) : _mm256_fmadd_ps(s, x, full[l]);
    });
    unrolled<4>([&](auto p) __attribute__((always_inline)) {
      const float* a = recordAt(laneOffset(o, p)) + 8;
      const float* b = recordAt(laneOffset(o, p + 4)) + 8;
      const __m256 x =
          kHalves == Halves::kOneLoad
              ? _mm256_loadu_ps(a)
              : _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(a)), _mm_loadu_ps(b), 1);
      const __m256 s = _mm256_permute_ps(w, p * 0x55);
      halves[p] = j == 0 ? _mm256_mul_ps(s, x) : _mm256_fmadd_ps(s, x, halves[p]);
    });
  }
  __m256 m[12];
  if (kTransform) {
    transposeSquare(full);
    transposeHalves(halves);
    for (int k = 0; k < 8; ++k) m[k] = full[k];
    for (int k = 0; k < 4; ++k) m[8 + k] = halves[k];
  } else {  // the 12 blended vectors summed: every one of them used, none transposed
    for (int k = 0; k < 12; ++k) m[k] = k < 8 ? full[k] : halves[k - 8];
    for (int k = 1; k < 12; ++k) m[k] = _mm256_add_ps(m[k], m[k - 1]);
  }
  __m256 pc[3], nc[3];
  if (kRows == Rows::kReloaded) {
    for (int r = 0; r < 3; ++r) {
      float* const* in = g_in;
      __asm__("" : "+r"(in));  // each row loads its inputs again
      const __m256* row = m + 4 * r;
      pc[r] = _mm256_fmadd_ps(
          row[2], _mm256_loadu_ps(in[2] + first),
          _mm256_fmadd_ps(row[1], _mm256_loadu_ps(in[1] + first),
                          _mm256_fmadd_ps(row[0], _mm256_loadu_ps(in[0] + first), row[3])));
      nc[r] =
          _mm256_fmadd_ps(row[2], _mm256_loadu_ps(in[5] + first),
                          _mm256_fmadd_ps(row[1], _mm256_loadu_ps(in[4] + first),
                                          _mm256_mul_ps(row[0], _mm256_loadu_ps(in[3] + first))));
    }
  } else {
    float* const* in = g_in;
    __asm__("" : "+r"(in) : "x"(m[11]));  // loaded after the blend
    for (int k = 0; k < 3; ++k) {
      const __m256 x = _mm256_loadu_ps(in[k] + first);
      for (int r = 0; r < 3; ++r)
        pc[r] = k == 0 ? _mm256_fmadd_ps(m[4 * r], x, m[4 * r + 3])
                       : _mm256_fmadd_ps(m[4 * r + k], x, pc[r]);
    }
    for (int k = 0; k < 3; ++k) {
      const __m256 x = _mm256_loadu_ps(in[3 + k] + first);
      for (int r = 0; r < 3; ++r)
        nc[r] = k == 0 ? _mm256_mul_ps(m[4 * r], x) : _mm256_fmadd_ps(m[4 * r + k], x, nc[r]);
    }
  }
  for (int r = 0; r < 3; ++r) {
    _mm256_storeu_ps(g_out[r] + first, pc[r]);
    _mm256_storeu_ps(g_out[3 + r] + first, nc[r]);
  }
}

// Offsets of the lane groups [first, end), stored from `to`.
void offsetsOf(int first, int end, uint32_t* to) {
  const __m256i last = _mm256_set1_epi32(kBones - 1);
  for (int at = first; at < end; at += 8)
    for (int j = 0; j < kInfluences; ++j) {
      const __m256i indices =
          _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(g_index[j] + at)));
      _mm256_store_si256(
          reinterpret_cast<__m256i*>(to + (at - first) / 8 * 8 * kInfluences + 8 * j),
          _mm256_slli_epi32(_mm256_min_epu32(indices, last), 6));
    }
}

template <Rows kRows, Halves kHalves, bool kTransform>
[[gnu::noinline]] void precomputed() {
  for (int g = 0; g < kGroups; ++g)
    group<kRows, kHalves, false, kTransform>(g, g_offsets + g * 8 * kInfluences);
}
[[gnu::noinline]] void offsetsPass() { offsetsOf(0, kVertices, g_offsets); }

// As the library runs it: runs of kRun vertices; kAhead: the next run's offsets computed
// before this run is blended, two buffers alternating.
template <int kRun, bool kAhead>
[[gnu::noinline]] void runs() {
  alignas(64) static uint32_t buffers[2][kRun / 8 * 8 * kInfluences];
  auto buffer = [](int run) { return buffers[kAhead ? run / kRun % 2 : 0]; };
  if (kAhead) offsetsOf(0, kRun, buffer(0));
  for (int run = 0; run < kVertices; run += kRun) {
    if (!kAhead) {
      offsetsOf(run, run + kRun, buffer(run));
    } else if (run + kRun < kVertices) {
      offsetsOf(run + kRun, run + 2 * kRun, buffer(run + kRun));
    }
    for (int at = run; at < run + kRun; at += 8)
      group<Rows::kByInput, Halves::kRecord, true, true>(
          at / 8, buffer(run) + (at - run) / 8 * 8 * kInfluences);
  }
}

float* stream(int k) {
  // Each stream in its own allocation, staggered by 320 bytes (the library's placement rule).
  constexpr int kStreams = 20;
  auto* p =
      static_cast<float*>(std::aligned_alloc(64, (kVertices + 80 * kStreams) * sizeof(float)));
  return p + 80 * k;
}

}  // namespace

VERTEXPIPE_MEASURED_AVX2_END

int main() {
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
    std::printf("vertexpipe-blend-floor: NOT RUN: this CPU has no AVX2 + FMA\n");
    return 0;
  }
  std::srand(1);
  for (float& v : g_palette) v = static_cast<float>(std::rand()) / static_cast<float>(RAND_MAX);
  for (int k = 0; k < 6; ++k) {
    g_in[k] = stream(k);
    g_out[k] = stream(6 + k);
    for (int i = 0; i < kVertices; ++i)
      g_in[k][i] = static_cast<float>(std::rand()) / static_cast<float>(RAND_MAX);
  }
  for (int j = 0; j < kInfluences; ++j) {
    g_weight[j] = stream(12 + j);
    g_index[j] = reinterpret_cast<uint8_t*>(stream(16 + j));
    for (int i = 0; i < kVertices; ++i) {
      g_weight[j][i] = 0.25f;
      g_index[j][i] = static_cast<uint8_t>(std::rand() % kBones);
    }
  }
  g_offsets = static_cast<uint32_t*>(std::aligned_alloc(64, kVertices * kInfluences * 4));
  offsetsPass();
  struct Case {
    const char* name;
    void (*run)();
  };
  const Case cases[] = {
      {"skeleton (loads, splats, multiply-adds, stores)",
       precomputed<Rows::kByInput, Halves::kRecord, false>},
      {"skeleton, each row reloading its inputs",
       precomputed<Rows::kReloaded, Halves::kRecord, false>},
      {"skeleton, one load a half vector", precomputed<Rows::kByInput, Halves::kOneLoad, false>},
      {"kernel, offsets precomputed, rows reloading",
       precomputed<Rows::kReloaded, Halves::kRecord, true>},
      {"kernel, offsets precomputed, rows by input",
       precomputed<Rows::kByInput, Halves::kRecord, true>},
      {"offsets pass alone", offsetsPass},
      {"kernel, runs of 128, offsets just before", runs<128, false>},
      {"kernel, runs of 64, next run's offsets ahead", runs<64, true>},
  };
  std::printf(
      "AVX2 P+N blend, 4 influences, 64 bones, %d vertices; cycles per vertex, best of 2000\n",
      kVertices);
  for (int round = 0; round < 3; ++round) {
    std::printf("round %d (core clock %.2f GHz)\n", round + 1,
                1e-9 / vertexpipe::tools::coreCycleSeconds());
    for (const Case& c : cases)
      std::printf("  %-50s %6.2f\n", c.name, vertexpipe::tools::cyclesPerVertex(c.run, kVertices));
  }
  return 0;
}
#endif
