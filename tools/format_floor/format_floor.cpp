// SPDX-License-Identifier: MIT
// vertexpipe-format-floor: what the AVX2 format stages cost on the engine path's vertices, and
// the floor of the design they follow, so that the interleaved path's speed has a measured
// bound to be compared with (docs/benchmark.md, "The format stages' floor").
//
// The vertices are the bench's engine scene: in, a 44-byte glTF-style vertex (position,
// normal, four float weights, four 8-bit joints), which the library unpacks on AVX2 as an input
// group of 8 words and one of 3 (the joints word, which the transform reads as it is);
// out, a 20-byte vertex (position and a 2-float texture coordinate), one group of 5 floats
// stored with one 32-byte store a vertex. The stages are the library's own (stage_format.h and
// lane_avx2.h, compiled here with the same flags), called per block of 128 vertices as
// runStrided() calls them for interleaved input and output in the caches. Each is measured against
// the same loads and stores with nothing between them (no transposes): the memory operations that a
// design which unpacks into block arrays and packs out of them cannot avoid, whatever its
// shuffles. Cycles per vertex against the core clock, best of 2000 calls; 4096 vertices (input
// in L2) and 100000 (in L3). x86-64 with GCC or Clang; the cases run where the CPU has AVX2 and
// FMA and are reported as not run otherwise. (100000 vertices: best of 500.)
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#if !defined(__x86_64__) || !(defined(__GNUC__) || defined(__clang__))
int main() {
  std::fprintf(stderr, "vertexpipe-format-floor: x86-64 with GCC or Clang only\n");
  return 2;
}
#else
#include <immintrin.h>

#include "measuring/measuring.h"

VERTEXPIPE_MEASURED_AVX2_BEGIN

#define VERTEXPIPE_KERNEL_NAMESPACE avx2
#include "kernels/lane_avx2.h"
#include "kernels/stage_format.h"

namespace {

using Lane = vertexpipe::kernels::avx2::Lane;
template <int kWords>
using Format = vertexpipe::kernels::avx2::FormatStage<Lane, kWords>;

constexpr size_t kInStride = 44, kOutStride = 20;
constexpr size_t kBlock = 128;  // runStrided()'s block for buffers in the caches
constexpr size_t kWidth = 8;

// A block's packed arrays, as the library's block scratch holds them.
struct Scratch {
  alignas(64) float words[11][kBlock];  // 8 + 3 unpacked words
  alignas(64) float out[5][kBlock];     // position and texture coordinate, to be packed
};

struct Mesh {
  size_t vertices = 0;
  std::vector<char> in, out;
  Scratch scratch;
  float* words[11];
  const float* out_rows[5];
  explicit Mesh(size_t n) : vertices(n), in(n * kInStride + 64), out(n * kOutStride + 64) {
    for (size_t i = 0; i < in.size(); ++i) in[i] = static_cast<char>(std::rand());
    for (int w = 0; w < 11; ++w) words[w] = scratch.words[w];
    for (int c = 0; c < 5; ++c) {
      out_rows[c] = scratch.out[c];
      for (size_t i = 0; i < kBlock; ++i) scratch.out[c][i] = static_cast<float>(i);
    }
  }
};

// The library's unpack of one block: the 8-word group, the 3-word group.
void unpackBlock(Mesh& m, size_t first) {
  const char* base = m.in.data() + first * kInStride;
  Format<8>::unpack(base, kInStride, kBlock, kBlock, m.words);
  Format<3>::unpack(base + 32, kInStride, kBlock, kBlock, m.words + 8);
}

// The same loads and stores with nothing between them: per lane group, 8 32-byte loads stored
// to the 8 word arrays, 8 16-byte loads combined (vxorps, any FP pipe) into the 3 arrays of the
// second group.
void unpackMemoryOnly(Mesh& m, size_t first) {
  const char* base = m.in.data() + first * kInStride;
  for (size_t i = 0; i < kBlock; i += kWidth) {
    const char* at = base + i * kInStride;
    for (int l = 0; l < 8; ++l)
      _mm256_store_ps(m.words[l] + i,
                      _mm256_loadu_ps(reinterpret_cast<const float*>(at + l * kInStride)));
    __m128 q[8];
    for (int l = 0; l < 8; ++l)
      q[l] = _mm_loadu_ps(reinterpret_cast<const float*>(at + l * kInStride + 32));
    for (int w = 0; w < 3; ++w) {
      const __m256 low = _mm256_castps128_ps256(_mm_xor_ps(q[w], q[w + 4]));
      _mm256_store_ps(m.words[8 + w] + i, _mm256_xor_ps(low, _mm256_castps128_ps256(q[7])));
    }
  }
}

// The library's pack of one block: 5 floats a vertex, one 32-byte store each (the group tiles
// its vertex, so each store may run onto the next vertex, written after it).
void packBlock(Mesh& m, size_t first) {
  Format<5>::pack(m.out_rows, kBlock, kBlock, m.out.data() + first * kOutStride, kOutStride);
}

// Its loads and stores alone: 5 loads, 8 32-byte stores at the vertex stride.
void packMemoryOnly(Mesh& m, size_t first) {
  char* base = m.out.data() + first * kOutStride;
  for (size_t i = 0; i < kBlock; i += kWidth) {
    __m256 rows[5];
    for (int c = 0; c < 5; ++c) rows[c] = _mm256_load_ps(m.out_rows[c] + i);
    for (int l = 0; l < 8; ++l)
      _mm256_storeu_ps(reinterpret_cast<float*>(base + (i + l) * kOutStride), rows[l % 5]);
  }
}

template <void (*kStage)(Mesh&, size_t)>
void wholeMesh(Mesh& m) {
  for (size_t first = 0; first + kBlock <= m.vertices; first += kBlock) kStage(m, first);
}

}  // namespace

VERTEXPIPE_MEASURED_AVX2_END

int main() {
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
    std::printf("vertexpipe-format-floor: NOT RUN: this CPU has no AVX2 + FMA\n");
    return 0;
  }
  std::srand(1);
  struct Case {
    const char* name;
    void (*run)(Mesh&);
  };
  const Case cases[] = {
      {"unpack 44-byte vertex (8 + 3 words)", wholeMesh<unpackBlock>},
      {"  its loads and stores alone", wholeMesh<unpackMemoryOnly>},
      {"pack 20-byte vertex (5 floats, wide stores)", wholeMesh<packBlock>},
      {"  its loads and stores alone", wholeMesh<packMemoryOnly>},
  };
  std::printf("AVX2 format stages, blocks of %zu vertices; cycles per vertex, best of 2000\n",
              kBlock);
  for (size_t vertices : {size_t{4096}, size_t{100000}}) {
    Mesh mesh(vertices / kBlock * kBlock);
    for (int round = 0; round < 3; ++round) {
      std::printf("%zu vertices, round %d (core clock %.2f GHz)\n", mesh.vertices, round + 1,
                  1e-9 / vertexpipe::tools::coreCycleSeconds());
      for (const Case& c : cases) {
        const double cycles = vertexpipe::tools::cyclesPerVertex(
            [&] { c.run(mesh); }, static_cast<long>(mesh.vertices), vertices > 10000 ? 500 : 2000);
        std::printf("  %-52s %6.2f\n", c.name, cycles);
      }
    }
  }
  return 0;
}
#endif
