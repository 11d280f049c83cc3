// SPDX-License-Identifier: MIT
// Writes the binary seeds (docs/fuzzing.md): small skinned tubes as .gltf/.glb
// (corpus/fuzz_mesh_gltf, fuzz_mesh_glb) and as .dae, .x and .fbx, plus OpenMesh .om files,
// for fuzz_mesh_child (corpus/fuzz_mesh_child, each file after the byte that picks its format),
// and the answers a child sends for some of them (corpus/fuzz_answer). Run it once and commit
// its output:
//   cmake --build <dir> --target fuzz_make_mesh_seeds
//   <dir>/tests/fuzz/fuzz_make_mesh_seeds tests/fuzz/corpus
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "child_process.h"
#include "mesh_io.h"
#include "meshdata.h"
#include "tube.h"

namespace {

bool writeBytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  std::ofstream file(path, std::ios::binary);
  file.write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(file);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vertexpipe;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIRECTORY\n", argv[0]);
    return 2;
  }
  const std::string corpus = argv[1];
  // Small enough to mutate quickly; two variants so the corpus holds more than one shape.
  io::TubeOptions tiny;
  tiny.bones = 2;
  tiny.segments_per_bone = 1;
  tiny.sides = 3;
  tiny.keys = 3;
  io::TubeOptions chain = tiny;
  chain.bones = 5;
  chain.sides = 4;
  chain.bend_degrees = 90.0f;
  const struct {
    const char* name;
    const io::TubeOptions* options;
  } tubes[] = {{"tube2", &tiny}, {"tube5", &chain}};
  int failures = 0;
  // The format bytes of fuzz_mesh_child (fuzz_mesh.cpp): obj off ply stl om dae x fbx.
  const auto child_seed = [](unsigned char format, std::vector<unsigned char> bytes) {
    bytes.insert(bytes.begin(), format);
    return bytes;
  };
  // The .gltf seeds are made from the .glb ones by glb_to_gltf.py.
  const struct {
    const char* format;
    int child_byte;  // -1: fuzz_mesh_glb
  } formats[] = {{"glb", -1}, {"dae", 5}, {"x", 6}, {"fbx", 7}};
  for (const auto& [format, child_byte] : formats) {
    for (const auto& tube : tubes) {
      std::vector<unsigned char> blob;
      const std::string path = child_byte < 0
                                   ? corpus + "/fuzz_mesh_glb/" + tube.name + ".glb"
                                   : corpus + "/fuzz_mesh_child/" + format + "_" + tube.name;
      const io::Result r = io::tubeBlob(*tube.options, format, &blob);
      if (r && child_byte >= 0) blob = child_seed(static_cast<unsigned char>(child_byte), blob);
      if (!r || !writeBytes(path, blob)) {
        std::fprintf(stderr, "%s: %s\n", path.c_str(), r ? "cannot write" : r.error.c_str());
        ++failures;
      }
    }
  }
  const struct {
    const char* name;
    meshdata::MeshData mesh;
  } meshes[] = {{"torus", meshdata::makeTorus(1.0f, 0.4f, 6, 4)},
                {"sphere", meshdata::makeSphere(1.0f, 3, 4)}};
  for (const auto& [name, mesh] : meshes) {
    std::vector<char> om;
    const std::string path = corpus + "/fuzz_mesh_child/om_" + name;
    const io::Result r = io::staticMeshBlob(mesh, "om", &om);
    if (!r || !writeBytes(path, child_seed(4, std::vector<unsigned char>(om.begin(), om.end())))) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), r ? "cannot write" : r.error.c_str());
      ++failures;
    }
  }
  // Answers: a skinned tube read back from its .dae, a static torus, a failure.
  io::LoadedMesh tube, torus;
  std::vector<unsigned char> dae;
  std::vector<char> om;
  if (!io::tubeBlob(tiny, "dae", &dae) ||
      !io::loadMeshFromMemory(dae.data(), dae.size(), "tube2.dae", {}, &tube) ||
      !io::staticMeshBlob(meshdata::makeTorus(1.0f, 0.4f, 6, 4), "om", &om) ||
      !io::loadMeshFromMemory(om.data(), om.size(), "torus.om", {}, &torus)) {
    std::fprintf(stderr, "cannot load the meshes of the answer seeds\n");
    ++failures;
  }
  const struct {
    const char* name;
    std::string bytes;
  } answers[] = {{"tube2", io::detail::encodeAnswer(io::Result::success(), tube)},
                 {"torus", io::detail::encodeAnswer(io::Result::success(), torus)},
                 {"failed", io::detail::encodeAnswer(io::Result::failure("x.dae: bad"), {})}};
  for (const auto& [name, bytes] : answers) {
    const std::string path = corpus + "/fuzz_answer/" + name;
    if (!writeBytes(path, std::vector<unsigned char>(bytes.begin(), bytes.end()))) {
      std::fprintf(stderr, "%s: cannot write\n", path.c_str());
      ++failures;
    }
  }
  return failures == 0 ? 0 : 1;
}
