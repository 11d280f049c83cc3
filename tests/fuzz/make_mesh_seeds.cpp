// SPDX-License-Identifier: MIT
// Writes the skinned seeds of the Assimp fuzz targets (corpus/fuzz_mesh_<format>/): small
// skinned tubes, exported by Assimp, in every format the tube generator writes, plus the
// OpenMesh binary (.om) seeds, which are impractical to write by hand. Run it once and commit
// its output (docs/fuzzing.md):
//   cmake --build <dir> --target fuzz_make_mesh_seeds
//   <dir>/tests/fuzz/fuzz_make_mesh_seeds tests/fuzz/corpus
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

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
  for (const char* format : {"gltf", "glb", "dae", "x", "fbx"}) {
    for (const auto& tube : tubes) {
      std::vector<unsigned char> blob;
      const std::string path = corpus + "/fuzz_mesh_" + format + "/" + tube.name + "." + format;
      const io::Result r = io::tubeBlob(*tube.options, format, &blob);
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
    const std::string path = corpus + "/fuzz_mesh_om/" + name + ".om";
    if (const io::Result r = io::writeStaticMesh(mesh, path); !r) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), r.error.c_str());
      ++failures;
    }
  }
  return failures == 0 ? 0 : 1;
}
