// SPDX-License-Identifier: MIT
// Fuzz target: the scene-file parser. The bytes are the JSON text. A document that parses and
// names a builtin mesh is also built and run, since buildScene() promises a scene ready to
// run: its plan, when the plan accepts the scene, must bind the workload's streams and run.
// Documents naming a mesh file stop after parsing (the fuzzer must not read the disk).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_input.h"
#include "meshdata.h"
#include "scene.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::fuzz {
namespace {

constexpr const char* kName = "fuzz/scene.json";

void runScene(const io::LoadedScene& built) {
  const meshdata::Workload& w = built.workload;
  PlanOptions options = built.options;
  options.honour_environment = false;
  Plan plan;
  if (!Plan::create(w.scene, options, &plan)) return;  // e.g. an ISA this CPU lacks
  VERTEXPIPE_FUZZ_CHECK(plan.setFrame(w.frame()).ok(), "a built scene's frame is valid");
  meshdata::OutputData outputs;
  outputs.allocate(w.scene, w.mesh.vertexCount());
  std::vector<MorphTarget> morph_targets;  // in.morph_targets points here (a scene with morphs)
  const Status run =
      plan.run(w.mesh.streams(w.scene, &morph_targets), outputs.streams(), w.mesh.vertexCount());
  VERTEXPIPE_FUZZ_CHECK(run.ok(), "a built scene binds and runs");
}

}  // namespace
}  // namespace vertexpipe::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vertexpipe;
  const std::string text(reinterpret_cast<const char*>(data), size);
  io::SceneSpec spec;
  const io::Result parsed = io::parseScene(text, fuzz::kName, &spec);
  if (!parsed) {
    VERTEXPIPE_FUZZ_CHECK(parsed.error.rfind(fuzz::kName, 0) == 0,
                          "parse errors start with the file name");
    return 0;
  }
  if (spec.mesh_path.rfind("builtin:", 0) != 0) return 0;
  io::LoadedScene built;
  const io::Result result = io::buildScene(spec, fuzz::kName, &built);
  if (!result) return 0;
  fuzz::runScene(built);
  return 0;
}
