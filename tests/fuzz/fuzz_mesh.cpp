// SPDX-License-Identifier: MIT
// Fuzz target: the mesh loaders, from memory.
//   fuzz_mesh_gltf, fuzz_mesh_glb (VERTEXPIPE_FUZZ_FORMAT "gltf" / "glb"): tinygltf and the glTF
//     validation, in process: their code is instrumented, so coverage guides the fuzzer.
//   fuzz_mesh_child (VERTEXPIPE_FUZZ_FORMAT "child"): the first byte picks one of the formats the
//     child process reads (obj, off, ply, stl, om, dae, x, fbx), the rest is the file. OpenMesh
//     and Assimp run in the forked child (uninstrumented libraries, and the child's coverage is
//     not the fuzzer's): what this checks is that nothing they do reaches the parent, and that
//     what comes back through the pipe holds.
//
// Beyond "no crash, no sanitizer report, no unbounded allocation", a load that succeeds must give
// a mesh the rest of vertexpipe can use without further checks: streams of one length, triangle
// indices inside the mesh, bone indices inside the palette, no more vertices than allowed. Then
// the mesh goes through a plan exactly as the tools use it (MeshData::streams), which must bind
// and run.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_input.h"
#include "mesh_io.h"
#include "meshdata.h"
#include "vertexpipe/vertexpipe.h"

#ifndef VERTEXPIPE_FUZZ_FORMAT
#error "VERTEXPIPE_FUZZ_FORMAT must name the format, e.g. \"obj\""
#endif

namespace vertexpipe::fuzz {
namespace {

// Small enough that a fuzzed header cannot make a load slow, large enough for any seed.
constexpr size_t kMaxVertices = size_t{1} << 16;

template <class T>
bool emptyOrSized(const std::vector<T>& v, size_t n) {
  return v.empty() || v.size() == n;
}

void checkMesh(const meshdata::MeshData& mesh) {
  const size_t n = mesh.vertexCount();
  VERTEXPIPE_FUZZ_CHECK(n <= kMaxVertices, "the loader honours max_vertices");
  VERTEXPIPE_FUZZ_CHECK(mesh.position[1].size() == n && mesh.position[2].size() == n,
                        "positions have one length");
  for (int c = 0; c < 3; ++c) {
    VERTEXPIPE_FUZZ_CHECK(
        mesh.normal[c].size() == mesh.normal[0].size() && emptyOrSized(mesh.normal[c], n),
        "normals are absent or one per vertex");
  }
  for (int c = 0; c < 2; ++c) {
    VERTEXPIPE_FUZZ_CHECK(
        mesh.texcoord[c].size() == mesh.texcoord[0].size() && emptyOrSized(mesh.texcoord[c], n),
        "texcoords are absent or one per vertex");
  }
  VERTEXPIPE_FUZZ_CHECK(mesh.triangles.size() % 3 == 0, "triangles come in threes");
  VERTEXPIPE_FUZZ_CHECK(
      std::all_of(mesh.triangles.begin(), mesh.triangles.end(), [n](uint32_t i) { return i < n; }),
      "triangle indices are vertices");
  for (int c = 0; c < 4; ++c)
    VERTEXPIPE_FUZZ_CHECK(
        emptyOrSized(mesh.tangent[c], n) && mesh.tangent[c].size() == mesh.tangent[0].size(),
        "tangents are absent or one per vertex");
  VERTEXPIPE_FUZZ_CHECK(mesh.morph_weights.size() == mesh.morph_targets.size(),
                        "one weight per morph target");
  for (const meshdata::MeshData::MorphTarget& target : mesh.morph_targets)
    for (int c = 0; c < 3; ++c)
      VERTEXPIPE_FUZZ_CHECK(emptyOrSized(target.position[c], n) &&
                                emptyOrSized(target.normal[c], n) &&
                                emptyOrSized(target.tangent[c], n),
                            "morph deltas are absent or one per vertex");
  VERTEXPIPE_FUZZ_CHECK(mesh.influences <= kMaxInfluences, "at most 8 influences");
  if (mesh.influences == 0) return;
  VERTEXPIPE_FUZZ_CHECK(mesh.bone_count >= 1 && mesh.bone_count <= 65536, "palette size");
  VERTEXPIPE_FUZZ_CHECK(mesh.palette.size() == mesh.bone_count, "one matrix per bone");
  for (uint32_t j = 0; j < mesh.influences; ++j) {
    VERTEXPIPE_FUZZ_CHECK(mesh.weight[j].size() == n, "one weight per vertex and influence");
    VERTEXPIPE_FUZZ_CHECK(mesh.index_u16[j].size() == n, "one index per vertex and influence");
    VERTEXPIPE_FUZZ_CHECK(std::all_of(mesh.index_u16[j].begin(), mesh.index_u16[j].end(),
                                      [&](uint16_t b) { return b < mesh.bone_count; }),
                          "bone indices are inside the palette");
    VERTEXPIPE_FUZZ_CHECK(
        mesh.bone_count > 256 || mesh.index_u8[j] == std::vector<uint8_t>(mesh.index_u16[j].begin(),
                                                                          mesh.index_u16[j].end()),
        "u8 indices match the u16 ones when the palette fits");
  }
}

// The mesh through a plan, the way the tools run a loaded mesh.
void runMesh(const meshdata::MeshData& mesh) {
  SceneDesc scene;
  scene.influences = mesh.influences;
  scene.bone_count = mesh.influences > 0 ? mesh.bone_count : 0;
  scene.index_type = mesh.bone_count <= 256 ? IndexType::kU8 : IndexType::kU16;
  scene.outputs = kOutputPosition;
  if (!mesh.normal[0].empty()) {
    scene.outputs |= kOutputNormal | kOutputTexcoord;
    scene.texgen = TexGen::kSphereMap;
  }
  PlanOptions options;
  options.honour_environment = false;
  Plan plan;
  VERTEXPIPE_FUZZ_CHECK(Plan::create(scene, options, &plan).ok(), "a loaded mesh's scene plans");
  FrameConstants frame;
  frame.bones = mesh.palette.data();
  frame.bone_count = scene.bone_count;
  frame.view[3][2] = 5.0f;  // the mesh in front of the camera
  VERTEXPIPE_FUZZ_CHECK(plan.setFrame(frame).ok(), "a loaded palette is a valid frame");
  meshdata::OutputData outputs;
  outputs.allocate(scene, mesh.vertexCount());
  const Status run = plan.run(mesh.streams(scene), outputs.streams(), mesh.vertexCount());
  VERTEXPIPE_FUZZ_CHECK(run.ok(), "a loaded mesh binds and runs");
}

}  // namespace
}  // namespace vertexpipe::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vertexpipe;
  io::LoadOptions options;
  options.max_vertices = fuzz::kMaxVertices;
  std::string name = "fuzz." VERTEXPIPE_FUZZ_FORMAT;
  if (name == "fuzz.child") {
    static const char* const kFormats[] = {"obj", "off", "ply", "stl", "om", "dae", "x", "fbx"};
    if (size == 0) return 0;
    name = std::string("fuzz.") + kFormats[data[0] % 8];
    ++data;
    --size;
    // Well inside libFuzzer's -timeout and -rss_limit_mb: a child that hangs or allocates is
    // stopped and reported, and the run goes on.
    options.loader_cpu_seconds = 1.0;
    options.loader_wall_seconds = 4.0;
    options.loader_memory_bytes = size_t{512} << 20;
  }
  io::LoadedMesh loaded;
  const io::Result result = io::loadMeshFromMemory(data, size, name, options, &loaded);
  if (!result) {
    VERTEXPIPE_FUZZ_CHECK(result.error.rfind(name + ": ", 0) == 0,
                          "load errors start with the file name");
    return 0;
  }
  fuzz::checkMesh(loaded.mesh);
  fuzz::runMesh(loaded.mesh);
  return 0;
}
