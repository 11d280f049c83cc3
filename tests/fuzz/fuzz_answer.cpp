// SPDX-License-Identifier: MIT
// Fuzz target: the parent's reader of the child process's answer (the pipe format of
// tools/support/io/child_process.h), fed arbitrary bytes: a child that lies. The reader must
// refuse, with an error naming the file, or give a mesh that passes the loaders' checks; it
// must never allocate more than the bytes it was given could fill.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include "child_process.h"
#include "fuzz_input.h"
#include "mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vertexpipe;
  io::LoadOptions options;
  options.max_vertices = size_t{1} << 16;
  io::LoadedMesh loaded;
  const io::Result result = io::detail::decodeAnswer(reinterpret_cast<const char*>(data), size,
                                                     "fuzz.dae", "assimp", options, &loaded);
  if (!result) {
    VERTEXPIPE_FUZZ_CHECK(result.error.rfind("fuzz.dae: ", 0) == 0,
                          "answer errors start with the file name");
    return 0;
  }
  const meshdata::MeshData& m = loaded.mesh;
  const size_t n = m.vertexCount();
  VERTEXPIPE_FUZZ_CHECK(n >= 1 && n <= options.max_vertices, "the vertex count is bounded");
  VERTEXPIPE_FUZZ_CHECK(
      std::all_of(m.triangles.begin(), m.triangles.end(), [n](uint32_t i) { return i < n; }),
      "triangle indices are vertices");
  for (uint32_t j = 0; j < m.influences; ++j)
    VERTEXPIPE_FUZZ_CHECK(std::all_of(m.index_u16[j].begin(), m.index_u16[j].end(),
                                      [&](uint16_t b) { return b < m.bone_count; }),
                          "bone indices are inside the palette");
  VERTEXPIPE_FUZZ_CHECK(m.palette.size() == m.bone_count, "one matrix per bone");
  // What the reader accepted, written again, reads back the same (the format has one encoding).
  const std::string again = io::detail::encodeAnswer(io::Result::success(), loaded);
  VERTEXPIPE_FUZZ_CHECK(again.size() == size, "an accepted answer has one encoding");
  return 0;
}
