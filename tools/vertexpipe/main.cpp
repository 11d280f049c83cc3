// SPDX-License-Identifier: MIT
// vertexpipe: run a scene file and write its per-vertex outputs, describe its plan, inspect a
// mesh, generate the meshes of meshes/, and (with the renderer built) render a scene.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "mesh_io.h"
#include "meshdata.h"
#include "outputs.h"
#include "run_scene.h"
#include "scene.h"
#include "tube.h"
#include "vertexpipe/vertexpipe.h"

#ifdef VERTEXPIPE_HAVE_RENDER
#include "render.h"
#endif

namespace {

using namespace vertexpipe;

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "vertexpipe: %s\n", message.c_str());
  throw CLI::RuntimeError(1);
}

void check(const io::Result& result) {
  if (!result) fail(result.error);
}

struct Overrides {
  std::string isa, precision;
};

void addOverrides(CLI::App* command, Overrides* o) {
  command->add_option("--isa", o->isa,
                      "Override the scene's ISA: auto, scalar, sse4.1, avx2, avx512");
  command->add_option("--precision", o->precision,
                      "Override the scene's precision: fast, refined, exact, deterministic");
}

io::LoadedScene loadSceneWithOverrides(const std::string& path, const Overrides& o) {
  io::LoadedScene scene;
  check(io::loadScene(path, &scene));
  if (!o.isa.empty() && !parseIsa(o.isa.c_str(), &scene.options.isa))
    fail("--isa: unknown ISA '" + o.isa + "' (auto, scalar, sse4.1, avx2, avx512)");
  if (!o.precision.empty() && !parsePrecision(o.precision.c_str(), &scene.workload.scene.precision))
    fail("--precision: unknown precision '" + o.precision +
         "' (fast, refined, exact, deterministic)");
  return scene;
}

void registerRun(CLI::App& app) {
  struct Args {
    std::string scene, out, format;
    Overrides overrides;
  };
  auto args = std::make_shared<Args>();
  CLI::App* run =
      app.add_subcommand("run", "Run a scene and write every requested output per vertex");
  run->add_option("scene", args->scene, "Scene file (JSON)")->required();
  run->add_option("--out,-o", args->out, "Output file: .csv or .ply")->required();
  run->add_option("--format", args->format, "csv or ply (default: from the extension)");
  addOverrides(run, &args->overrides);
  run->callback([args]() {
    const io::LoadedScene scene = loadSceneWithOverrides(args->scene, args->overrides);
    io::OutputFormat format = io::OutputFormat::kCsv;
    const std::string name = args->format.empty() ? io::extensionOf(args->out) : args->format;
    if (!io::parseOutputFormat(name, &format))
      fail(args->out + ": cannot tell the format (use .csv, .ply or --format csv|ply)");
    Plan plan;
    meshdata::OutputData outputs;
    check(io::runScene(scene, &plan, &outputs));
    check(io::writeOutputsFile(scene.workload.scene, outputs, scene.workload.mesh.vertexCount(),
                               format, args->out));
  });
}

void registerDescribe(CLI::App& app) {
  struct Args {
    std::string scene;
    Overrides overrides;
  };
  auto args = std::make_shared<Args>();
  CLI::App* describe = app.add_subcommand("describe", "Print the plan a scene builds");
  describe->add_option("scene", args->scene, "Scene file (JSON)")->required();
  addOverrides(describe, &args->overrides);
  describe->callback([args]() {
    const io::LoadedScene scene = loadSceneWithOverrides(args->scene, args->overrides);
    Plan plan;
    if (Status s = Plan::create(scene.workload.scene, scene.options, &plan); !s)
      fail(args->scene + ": plan: " + io::describeStatus(s));
    std::printf("%s\n", plan.describe());
  });
}

void printInfo(const std::string& path, const io::LoadedMesh& loaded) {
  const meshdata::MeshData& m = loaded.mesh;
  std::printf("mesh        %s (%s)\n", path.c_str(), loaded.loader.c_str());
  std::printf("vertices    %zu\n", m.vertexCount());
  std::printf("triangles   %zu\n", m.triangles.size() / 3);
  if (loaded.normals_from_file)
    std::printf("normals     from the file\n");
  else if (loaded.computed_normals < m.vertexCount())
    std::printf("normals     from the file, %zu computed (the file gives them none)\n",
                loaded.computed_normals);
  else
    std::printf("normals     computed\n");
  if (loaded.texcoords_from_file)
    std::printf("texcoords   from the file\n");
  else if (loaded.missing_texcoords < m.vertexCount())
    std::printf("texcoords   from the file, %zu vertices without (zero)\n",
                loaded.missing_texcoords);
  else
    std::printf("texcoords   none (zero)\n");
  std::printf("influences  %u\n", m.influences);
  if (m.influences == 0) return;
  const io::Skinning& skin = loaded.skinning;
  std::printf("bones       %u\n", m.bone_count);
  for (size_t b = 0; b < skin.bone_names.size(); ++b)
    std::printf("  %3zu %s\n", b, skin.bone_names[b].c_str());
  std::printf("influence histogram (bones per vertex, before the 8-bone limit)\n");
  for (size_t k = 0; k < skin.influence_histogram.size(); ++k)
    if (skin.influence_histogram[k] != 0)
      std::printf("  %zu%s %zu\n", k, k + 1 == skin.influence_histogram.size() ? "+" : " ",
                  skin.influence_histogram[k]);
  std::printf("over limit  %zu vertices (largest dropped weight %.6g)\n", skin.vertices_over_limit,
              static_cast<double>(skin.largest_dropped_weight));
  if (skin.rigid_meshes != 0)
    std::printf("rigid       %zu meshes attached to their node\n", skin.rigid_meshes);
  if (skin.animation_count != 0)
    std::printf("animation   '%s', %.6g s (%zu in the file)\n", skin.animation_name.c_str(),
                skin.animation_seconds, skin.animation_count);
}

void registerInfo(CLI::App& app) {
  struct Args {
    std::string mesh;
    double time = 0.0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* info =
      app.add_subcommand("info", "Print a mesh's counts, bones and influence histogram");
  info->add_option("mesh", args->mesh, "Mesh file")->required();
  info->add_option("--time", args->time, "Animation time in seconds");
  info->callback([args]() {
    io::LoadOptions options;
    options.time_seconds = args->time;
    io::LoadedMesh loaded;
    check(io::loadMesh(args->mesh, options, &loaded));
    printInfo(args->mesh, loaded);
  });
}

void registerGenerate(CLI::App& app) {
  struct Args {
    std::string out;
    uint32_t rings = 96, sides = 48, stacks = 32, slices = 64;
    io::TubeOptions tube;
  };
  auto args = std::make_shared<Args>();
  CLI::App* generate = app.add_subcommand("generate", "Write one of the meshes of meshes/");
  generate->require_subcommand(1);
  CLI::App* torus =
      generate->add_subcommand("torus", "The article's torus (obj, off, ply, stl, om)");
  torus->add_option("--out,-o", args->out, "Output file")->required();
  torus->add_option("--rings", args->rings, "Segments around the ring");
  torus->add_option("--sides", args->sides, "Segments around the tube");
  torus->callback([args]() {
    check(
        io::writeStaticMesh(meshdata::makeTorus(1.0f, 0.4f, args->rings, args->sides), args->out));
  });
  CLI::App* sphere = generate->add_subcommand("sphere", "A UV sphere (obj, off, ply, stl, om)");
  sphere->add_option("--out,-o", args->out, "Output file")->required();
  sphere->add_option("--stacks", args->stacks, "Segments pole to pole");
  sphere->add_option("--slices", args->slices, "Segments around");
  sphere->callback([args]() {
    check(io::writeStaticMesh(meshdata::makeSphere(1.0f, args->stacks, args->slices), args->out));
  });
  CLI::App* tube = generate->add_subcommand(
      "tube", "The skinned test tube bent by a chain of bones (glb, gltf, dae, x, fbx)");
  tube->add_option("--out,-o", args->out, "Output file")->required();
  tube->add_option("--bones", args->tube.bones, "Bones in the chain");
  tube->add_option("--segments", args->tube.segments_per_bone, "Rings per bone");
  tube->add_option("--sides", args->tube.sides, "Vertices around the tube");
  tube->add_option("--bend", args->tube.bend_degrees, "Largest bend of each joint, degrees");
  tube->add_option("--duration", args->tube.duration_seconds, "Animation length, seconds");
  tube->add_option("--blend", args->tube.blend_bones,
                   "Each bone's weight reaches this many bone lengths (3: up to 6 influences)");
  tube->add_option("--morph-weight", args->tube.morph_weight,
                   "Default weight of the 'bulge' morph target (glTF only)");
  tube->callback([args]() { check(io::writeTube(args->tube, args->out)); });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vertexpipe: fused SIMD vertex processing on scene files and meshes"};
  app.require_subcommand(1);
  registerRun(app);
  registerDescribe(app);
  registerInfo(app);
  registerGenerate(app);
#ifdef VERTEXPIPE_HAVE_RENDER
  registerRenderCommand(app);
#endif
  CLI11_PARSE(app, argc, argv);
  return 0;
}
