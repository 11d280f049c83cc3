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
//                       and with the next run's offsets computed ahead (two runs of 64);
//   interleaved input   the whole loop reading the engine scene's 44-byte vertex (position,
//                       normal, four weights, four 8-bit joints) itself instead of packed
//                       streams, as a transform with the format inside it would: before the
//                       blend, one 16-byte load a vertex for the four weights (words 6-9),
//                       transposed in registers; after it, one 32-byte load a vertex for the
//                       position and normal (words 0-7; kept across the blend they would not
//                       fit the 16 registers). Offsets precomputed, or computed in the lane
//                       group from the joints word (one 16-byte load more a vertex, words
//                       7-10), or as the library runs packed streams, for a run of 128
//                       vertices just before it is blended (from words 10-13). The same
//                       results as the packed kernel, checked.
// And an SSE4.1 copy of the kernel (compiled for SSE4.1: lane groups of 4, 4-float chunks,
// multiplies and adds), packed and interleaved, offsets precomputed or per run of 64, and with
// P_c and N_c written as an interleaved 24-byte vertex.
// Cycles per vertex against a chain of dependent adds timed just before each case (the core
// clock); best of 2000 calls. x86-64 with GCC or Clang; the AVX2 cases run where the CPU has
// AVX2 and FMA, the SSE4.1 ones where it has SSE4.1, and are reported as not run otherwise.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <type_traits>
#include <utility>
#include <vector>

#if !defined(__x86_64__) || !(defined(__GNUC__) || defined(__clang__))
int main() {
  std::fprintf(stderr, "vertexpipe-blend-floor: x86-64 with GCC or Clang only\n");
  return 2;
}
#else
#include <immintrin.h>

#include "measuring/measuring.h"

// unrolled<kCount>(f): f(integral_constant<int, k>) for k = 0 .. kCount - 1, intrinsics'
// immediates from a loop. Defined in each target region: an always-inline helper must have the
// target of the code it calls.
#define VERTEXPIPE_UNROLLED_HELPERS                                                         \
  template <class F, int... k>                                                              \
  [[gnu::always_inline]] inline void unrolledOver(F& f, std::integer_sequence<int, k...>) { \
    (f(std::integral_constant<int, k>{}), ...);                                             \
  }                                                                                         \
  template <int kCount, class F>                                                            \
  [[gnu::always_inline]] inline void unrolled(F&& f) {                                      \
    unrolledOver(f, std::make_integer_sequence<int, kCount>{});                             \
  }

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
// The same vertices interleaved: 11 words each (position, normal, weights, joints as one word),
// and a word more at the end, which the last vertex's 16-byte load reaches.
constexpr int kVertexBytes = 44;
char* g_vertices;
// P_c and N_c interleaved, 24 bytes a vertex (the SSE4.1 cases with interleaved outputs).
constexpr int kOutVertexBytes = 24;
char* g_vertices_out;

enum class Rows { kNone, kReloaded, kByInput };
enum class Halves { kRecord, kOneLoad };

float* stream(int k) {
  // Each stream in its own allocation, staggered by 320 bytes (the library's placement rule).
  constexpr int kStreams = 20;
  auto* p =
      static_cast<float*>(std::aligned_alloc(64, (kVertices + 80 * kStreams) * sizeof(float)));
  return p + 80 * k;
}

const float* recordAt(uint32_t offset) {
  return reinterpret_cast<const float*>(reinterpret_cast<const char*>(g_palette) + offset);
}

}  // namespace

VERTEXPIPE_MEASURED_AVX2_BEGIN

namespace {

VERTEXPIPE_UNROLLED_HELPERS

uint32_t laneOffset(const uint32_t* offsets, int lane) {
  uint64_t pair;
  std::memcpy(&pair, offsets + (lane & ~1), sizeof pair);
  return (lane & 1) != 0 ? static_cast<uint32_t>(pair >> 32) : static_cast<uint32_t>(pair);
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

[[gnu::always_inline]] inline __m256 loadPair(const float* low, const float* high) {
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(low)), _mm_loadu_ps(high), 1);
}

// The blend of one lane group: full[l] = lane l's floats 0..7, halves[p] = floats 8..11 of
// lanes p and p + 4; `offsets` its [influence][lane] record offsets.
template <Halves kHalves>
[[gnu::always_inline]] inline void blend(const __m256* weights, const uint32_t* offsets,
                                         __m256* full, __m256* halves) {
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
      const __m256 x = kHalves == Halves::kOneLoad ? _mm256_loadu_ps(a) : loadPair(a, b);
      const __m256 s = _mm256_permute_ps(w, p * 0x55);
      halves[p] = j == 0 ? _mm256_mul_ps(s, x) : _mm256_fmadd_ps(s, x, halves[p]);
    });
  }
}

// The blended components m[0..11] from the blend's vectors.
[[gnu::always_inline]] inline void components(__m256* full, __m256* halves, __m256* m) {
  transposeSquare(full);
  transposeHalves(halves);
  for (int k = 0; k < 8; ++k) m[k] = full[k];
  for (int k = 0; k < 4; ++k) m[8 + k] = halves[k];
}

// P_c and N_c input by input: input(k) is component k of the position (0..2) and the normal
// (3..5) of the lane group.
template <class Input>
[[gnu::always_inline]] inline void rowsByInput(const __m256* m, Input&& input, __m256* pc,
                                               __m256* nc) {
  for (int k = 0; k < 3; ++k) {
    const __m256 x = input(k);
    for (int r = 0; r < 3; ++r)
      pc[r] = k == 0 ? _mm256_fmadd_ps(m[4 * r], x, m[4 * r + 3])
                     : _mm256_fmadd_ps(m[4 * r + k], x, pc[r]);
  }
  for (int k = 0; k < 3; ++k) {
    const __m256 x = input(3 + k);
    for (int r = 0; r < 3; ++r)
      nc[r] = k == 0 ? _mm256_mul_ps(m[4 * r], x) : _mm256_fmadd_ps(m[4 * r + k], x, nc[r]);
  }
}

[[gnu::always_inline]] inline void storeOutputs(int first, const __m256* pc, const __m256* nc) {
  for (int r = 0; r < 3; ++r) {
    _mm256_storeu_ps(g_out[r] + first, pc[r]);
    _mm256_storeu_ps(g_out[3 + r] + first, nc[r]);
  }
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
  blend<kHalves>(weights, offsets, full, halves);
  __m256 m[12];
  if (kTransform) {
    components(full, halves, m);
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
    rowsByInput(
        m, [&](int k) { return _mm256_loadu_ps(in[k] + first); }, pc, nc);
  }
  storeOutputs(first, pc, nc);
}

// What the interleaved lane group reads before its blend: the weights (words 6-9 of each
// vertex) and, where kOffsetsInGroup, the record offsets from the joints word (word 10).
struct InterleavedBlendInputs {
  __m256 weights[kInfluences];
  alignas(32) uint32_t offsets[kInfluences * 8];
};

// Words `word`.. `word` + 3 of the interleaved lane group at `vertex`: lanes k and k + 4 in one
// register, then a 4x4 transpose in each half, so that rows[w] = word `word` + w of the eight
// lanes.
[[gnu::always_inline]] inline void words4(const char* vertex, int word, __m256* rows) {
  for (int k = 0; k < 4; ++k) {
    rows[k] = loadPair(reinterpret_cast<const float*>(vertex + k * kVertexBytes + 4 * word),
                       reinterpret_cast<const float*>(vertex + (k + 4) * kVertexBytes + 4 * word));
  }
  transposeHalves(rows);
}

// Record offsets of one lane group from its joints word.
[[gnu::always_inline]] inline void offsetsOfJoints(__m256 joints_word, uint32_t* to) {
  const __m256i joints = _mm256_castps_si256(joints_word);
  const __m256i last = _mm256_set1_epi32(kBones - 1), byte = _mm256_set1_epi32(0xff);
  unrolled<kInfluences>([&](auto j) __attribute__((always_inline)) {
    const __m256i index = _mm256_and_si256(_mm256_srli_epi32(joints, 8 * j), byte);
    _mm256_store_si256(reinterpret_cast<__m256i*>(to + 8 * j),
                       _mm256_slli_epi32(_mm256_min_epu32(index, last), 6));
  });
}

template <bool kOffsetsInGroup>
[[gnu::always_inline]] inline void interleavedBlendInputs(const char* vertex,
                                                          InterleavedBlendInputs* in) {
  words4(vertex, 6, in->weights);  // words 6-9: the four weights
  if (kOffsetsInGroup) {
    __m256 tail[4];
    words4(vertex, 7, tail);  // words 7-10: the joints word last
    offsetsOfJoints(tail[3], in->offsets);
  }
}

// The interleaved lane group: the blend of group() with the weights and offsets from
// interleavedBlendInputs, then the position and normal from the vertices again (rows by input).
template <bool kOffsetsInGroup>
[[gnu::always_inline]] inline void interleavedGroup(int g, const uint32_t* precomputed) {
  const int first = g * 8;
  const char* vertex = g_vertices + static_cast<size_t>(first) * kVertexBytes;
  InterleavedBlendInputs in;
  interleavedBlendInputs<kOffsetsInGroup>(vertex, &in);
  const uint32_t* offsets = kOffsetsInGroup ? in.offsets : precomputed;
  __m256 full[8], halves[4], m[12];
  blend<Halves::kRecord>(in.weights, offsets, full, halves);
  components(full, halves, m);
  // The position and normal: words 0-5 of the 32-byte rows, loaded after the blend.
  __asm__("" : "+r"(vertex) : "x"(m[11]));
  __m256 words[8];
  for (int l = 0; l < 8; ++l)
    words[l] = _mm256_loadu_ps(reinterpret_cast<const float*>(vertex + l * kVertexBytes));
  transposeSquare(words);
  __m256 pc[3], nc[3];
  rowsByInput(
      m, [&](int k) { return words[k]; }, pc, nc);
  storeOutputs(first, pc, nc);
}

template <bool kOffsetsInGroup>
[[gnu::noinline]] void interleaved() {
  for (int g = 0; g < kGroups; ++g)
    interleavedGroup<kOffsetsInGroup>(g, g_offsets + g * 8 * kInfluences);
}

// As the library runs the packed streams (runs<128, false>): the offsets of a run of 128
// vertices computed just before it is blended, here from the interleaved joints words (one
// 16-byte load a vertex, words 10-13).
[[gnu::noinline]] void interleavedRuns() {
  constexpr int kRun = 128;
  alignas(64) static uint32_t buffer[kRun / 8 * 8 * kInfluences];
  for (int run = 0; run < kVertices; run += kRun) {
    for (int at = run; at < run + kRun; at += 8) {
      __m256 tail[4];
      words4(g_vertices + static_cast<size_t>(at) * kVertexBytes, 10, tail);
      offsetsOfJoints(tail[0], buffer + (at - run) / 8 * 8 * kInfluences);
    }
    for (int at = run; at < run + kRun; at += 8)
      interleavedGroup<false>(at / 8, buffer + (at - run) / 8 * 8 * kInfluences);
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

}  // namespace

VERTEXPIPE_MEASURED_AVX2_END

VERTEXPIPE_MEASURED_SSE41_BEGIN

namespace {
namespace sse41 {

VERTEXPIPE_UNROLLED_HELPERS

// The same P+N blend on SSE4.1, as the library's SSE4.1 transform does it: lane groups of 4,
// each lane's 12-float record in three chunks of 4 (12 accumulators), weights splat with
// pshufd, multiplies and adds (no FMA), one 32-bit offset load a lane, a 4x4 transpose per
// chunk, the rows after the blend. Packed streams, or the engine vertex read by the loop itself
// (the weights before the blend, words 6-9; the position and normal after it, words 0-7), to
// tell what the interleaved layout costs where the loop is bound by its FP pipes and its loads
// together (docs/architecture.md, "Counts per vertex").
constexpr int kGroups4 = kVertices / 4;
uint32_t* g_offsets4;  // [group of 4][influence][lane]

[[gnu::always_inline]] inline void transpose4(__m128* r) {
  _MM_TRANSPOSE4_PS(r[0], r[1], r[2], r[3]);
}
template <int kLane>
[[gnu::always_inline]] inline __m128 splat(__m128 w) {
  return _mm_castsi128_ps(_mm_shuffle_epi32(_mm_castps_si128(w), kLane * 0x55));
}
// Words `word`.. `word` + 3 of the four vertices at `vertex`: rows[w] = word `word` + w.
[[gnu::always_inline]] inline void words4(const char* vertex, int word, __m128* rows) {
  for (int l = 0; l < 4; ++l)
    rows[l] = _mm_loadu_ps(reinterpret_cast<const float*>(vertex + l * kVertexBytes + 4 * word));
  transpose4(rows);
}

template <bool kInterleaved, bool kInterleavedOut>
[[gnu::always_inline]] inline void group(int g, const uint32_t* offsets) {
  const int first = 4 * g;
  const char* vertex = g_vertices + static_cast<size_t>(first) * kVertexBytes;
  __m128 w[kInfluences];
  if (kInterleaved) {
    words4(vertex, 6, w);
  } else {
    for (int j = 0; j < kInfluences; ++j) w[j] = _mm_loadu_ps(g_weight[j] + first);
  }
  __m128 acc[3][4];
  unrolled<kInfluences>([&](auto j) __attribute__((always_inline)) {
    unrolled<4>([&](auto l) __attribute__((always_inline)) {
      const float* record = recordAt(offsets[4 * j + l]);
      const __m128 s = splat<l>(w[j]);
      unrolled<3>([&](auto c) __attribute__((always_inline)) {
        const __m128 p = _mm_mul_ps(s, _mm_loadu_ps(record + 4 * c));
        acc[c][l] = j == 0 ? p : _mm_add_ps(acc[c][l], p);
      });
    });
  });
  __m128 m[12];
  for (int c = 0; c < 3; ++c) {
    transpose4(acc[c]);
    for (int k = 0; k < 4; ++k) m[4 * c + k] = acc[c][k];
  }
  __m128 in[8];
  if (kInterleaved) {
    __asm__("" : "+r"(vertex) : "x"(m[11]));  // loaded after the blend
    words4(vertex, 0, in);
    words4(vertex, 4, in + 4);
  } else {
    float* const* streams = g_in;
    __asm__("" : "+r"(streams) : "x"(m[11]));
    for (int k = 0; k < 6; ++k) in[k] = _mm_loadu_ps(streams[k] + first);
  }
  __m128 pc[3], nc[3];
  for (int r = 0; r < 3; ++r) {
    const __m128* row = m + 4 * r;
    pc[r] = _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(row[0], in[0]), _mm_mul_ps(row[1], in[1])),
                                  _mm_mul_ps(row[2], in[2])),
                       row[3]);
    nc[r] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(row[0], in[3]), _mm_mul_ps(row[1], in[4])),
                       _mm_mul_ps(row[2], in[5]));
  }
  if (kInterleavedOut) {
    // Each lane's P_c and N_c side by side (24 bytes a vertex): a 4x4 transpose of P_c x, y, z
    // and N_c x, one of N_c y, z; a 16-byte and an 8-byte store a vertex.
    __m128 low[4] = {pc[0], pc[1], pc[2], nc[0]};
    __m128 high[4] = {nc[1], nc[2], _mm_setzero_ps(), _mm_setzero_ps()};
    transpose4(low);
    transpose4(high);
    char* out = g_vertices_out + static_cast<size_t>(first) * kOutVertexBytes;
    for (int l = 0; l < 4; ++l) {
      _mm_storeu_ps(reinterpret_cast<float*>(out + l * kOutVertexBytes), low[l]);
      _mm_storel_pi(reinterpret_cast<__m64*>(out + l * kOutVertexBytes + 16), high[l]);
    }
  } else {
    for (int r = 0; r < 3; ++r) {
      _mm_storeu_ps(g_out[r] + first, pc[r]);
      _mm_storeu_ps(g_out[3 + r] + first, nc[r]);
    }
  }
}

// Offsets of the lane groups of 4 in [first, end), from the packed indices or the interleaved
// joints words (word 10), stored from `to`.
template <bool kInterleaved>
[[gnu::always_inline]] inline void offsetsOf(int first, int end, uint32_t* to) {
  const __m128i last = _mm_set1_epi32(kBones - 1);
  for (int at = first; at < end; at += 4) {
    uint32_t* group = to + (at - first) * kInfluences;
    if (kInterleaved) {
      __m128 words[4];
      words4(g_vertices + static_cast<size_t>(at) * kVertexBytes, 10, words);
      const __m128i joints = _mm_castps_si128(words[0]);
      unrolled<kInfluences>([&](auto j) __attribute__((always_inline)) {
        const __m128i index = _mm_and_si128(_mm_srli_epi32(joints, 8 * j), _mm_set1_epi32(0xff));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(group + 4 * j),
                         _mm_slli_epi32(_mm_min_epu32(index, last), 6));
      });
    } else {
      for (int j = 0; j < kInfluences; ++j) {
        int32_t packed;
        std::memcpy(&packed, g_index[j] + at, sizeof packed);
        _mm_storeu_si128(
            reinterpret_cast<__m128i*>(group + 4 * j),
            _mm_slli_epi32(_mm_min_epu32(_mm_cvtepu8_epi32(_mm_cvtsi32_si128(packed)), last), 6));
      }
    }
  }
}

template <bool kInterleaved>
[[gnu::noinline]] void precomputed() {
  for (int g = 0; g < kGroups4; ++g)
    group<kInterleaved, false>(g, g_offsets4 + g * 4 * kInfluences);
}
[[gnu::noinline]] void offsetsPass() { offsetsOf<false>(0, kVertices, g_offsets4); }

// As the library's SSE4.1 transform runs: the offsets of a run of 64 vertices, then its blend;
// kInterleavedOut: P_c and N_c stored into an interleaved 24-byte vertex instead of 6 streams.
template <bool kInterleaved, bool kInterleavedOut = false>
[[gnu::noinline]] void runs() {
  constexpr int kRun = 64;
  alignas(64) static uint32_t buffer[kRun * kInfluences];
  for (int run = 0; run < kVertices; run += kRun) {
    offsetsOf<kInterleaved>(run, run + kRun, buffer);
    for (int at = run; at < run + kRun; at += 4)
      group<kInterleaved, kInterleavedOut>(at / 4, buffer + (at - run) * kInfluences);
  }
}

// kRun, then its interleaved outputs copied into the output streams, for the check.
template <void (*kRun)()>
void deinterleaved() {
  kRun();
  for (int i = 0; i < kVertices; ++i) {
    for (int k = 0; k < 6; ++k) {
      std::memcpy(g_out[k] + i, g_vertices_out + static_cast<size_t>(i) * kOutVertexBytes + 4 * k,
                  sizeof(float));
    }
  }
}

}  // namespace sse41
}  // namespace

VERTEXPIPE_MEASURED_SSE41_END

struct Case {
  const char* name;
  void (*run)();
};

// Whether each of `runs` writes what `reference` writes, bit for bit.
bool sameOutputs(void (*reference)(), std::initializer_list<void (*)()> runs, const char* what) {
  std::vector<float> expected[6];
  reference();
  for (int k = 0; k < 6; ++k) expected[k].assign(g_out[k], g_out[k] + kVertices);
  for (void (*run)() : runs) {
    for (int k = 0; k < 6; ++k) std::fill(g_out[k], g_out[k] + kVertices, 0.0f);
    run();
    for (int k = 0; k < 6; ++k) {
      if (std::memcmp(expected[k].data(), g_out[k], kVertices * sizeof(float)) != 0) {
        std::printf("vertexpipe-blend-floor: the %s interleaved loop's output %d differs\n", what,
                    k);
        return false;
      }
    }
  }
  return true;
}

void measure(const char* title, const Case* cases, size_t count) {
  std::printf(
      "%s P+N blend, 4 influences, 64 bones, %d vertices; cycles per vertex, best of 2000\n", title,
      kVertices);
  for (int round = 0; round < 3; ++round) {
    std::printf("round %d (core clock %.2f GHz)\n", round + 1,
                1e-9 / vertexpipe::tools::coreCycleSeconds());
    for (size_t c = 0; c < count; ++c) {
      std::printf("  %-56s %6.2f\n", cases[c].name,
                  vertexpipe::tools::cyclesPerVertex(cases[c].run, kVertices));
    }
  }
}

int main() {
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const bool sse41 = __builtin_cpu_supports("sse4.1");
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
      g_weight[j][i] = 0.125f + 0.125f * static_cast<float>(std::rand() % 4);
      g_index[j][i] = static_cast<uint8_t>(std::rand() % kBones);
    }
  }
  g_vertices = static_cast<char*>(std::aligned_alloc(64, kVertices * kVertexBytes + 64));
  for (int i = 0; i < kVertices; ++i) {
    char* vertex = g_vertices + static_cast<size_t>(i) * kVertexBytes;
    for (int k = 0; k < 6; ++k) std::memcpy(vertex + 4 * k, g_in[k] + i, 4);
    for (int j = 0; j < kInfluences; ++j) {
      std::memcpy(vertex + 24 + 4 * j, g_weight[j] + i, 4);
      vertex[40 + j] = static_cast<char>(g_index[j][i]);
    }
  }
  std::memset(g_vertices + kVertices * kVertexBytes, 0, 64);
  g_offsets = static_cast<uint32_t*>(std::aligned_alloc(64, kVertices * kInfluences * 4));
  sse41::g_offsets4 = static_cast<uint32_t*>(std::aligned_alloc(64, kVertices * kInfluences * 4));
  g_vertices_out = static_cast<char*>(std::aligned_alloc(64, kVertices * kOutVertexBytes));
  int not_run = 0;
  if (avx2) {
    offsetsPass();
    // The interleaved loops compute what the packed one does, bit for bit.
    if (!sameOutputs(precomputed<Rows::kByInput, Halves::kRecord, true>,
                     {interleaved<false>, interleaved<true>, interleavedRuns}, "AVX2")) {
      return 1;
    }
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
        {"interleaved input, offsets precomputed", interleaved<false>},
        {"interleaved input, offsets from the joints in the group", interleaved<true>},
        {"interleaved input, runs of 128, offsets just before", interleavedRuns},
    };
    measure("AVX2", cases, sizeof cases / sizeof cases[0]);
  } else {
    std::printf("vertexpipe-blend-floor: AVX2 cases NOT RUN: this CPU has no AVX2 + FMA\n");
    ++not_run;
  }
  if (sse41) {
    sse41::offsetsPass();
    if (!sameOutputs(sse41::precomputed<false>,
                     {sse41::precomputed<true>, sse41::runs<false>, sse41::runs<true>,
                      sse41::deinterleaved<sse41::runs<false, true> >,
                      sse41::deinterleaved<sse41::runs<true, true> >},
                     "SSE4.1")) {
      return 1;
    }
    const Case cases[] = {
        {"kernel, offsets precomputed", sse41::precomputed<false>},
        {"kernel, runs of 64, offsets just before", sse41::runs<false>},
        {"interleaved input, offsets precomputed", sse41::precomputed<true>},
        {"interleaved input, runs of 64, offsets just before", sse41::runs<true>},
        {"interleaved output (P_c, N_c: 24 bytes), runs of 64", sse41::runs<false, true>},
        {"interleaved input and output, runs of 64", sse41::runs<true, true>},
    };
    measure("SSE4.1", cases, sizeof cases / sizeof cases[0]);
  } else {
    std::printf("vertexpipe-blend-floor: SSE4.1 cases NOT RUN: this CPU has no SSE4.1\n");
    ++not_run;
  }
  if (not_run > 0) std::printf("%d of the 2 ISAs' cases not run on this CPU\n", not_run);
  return 0;
}
#endif
