// SPDX-License-Identifier: MIT
#include "render.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "render_gl.h"
#include "render_image.h"
#include "render_scene.h"
#include "scene.h"

namespace {

using vertexpipe::render::Image;

struct RenderArgs {
  std::string scene_path;
  std::string out_path;
  std::string sphere_map_path;       // empty: the procedural environment
  std::string save_sphere_map_path;  // write the sphere map used, for documentation
  std::string isa, precision;        // override the scene's when set
  bool compare = false;
  int width = 0;  // 0: from the projection's aspect ratio
  int height = 0;
  int supersample = 2;
  int sphere_map_size = 512;
  float linear_scale = 0.25f;
};

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "vertexpipe render: %s\n", message.c_str());
  throw CLI::RuntimeError(1);
}

// Width over height of a projection matrix (GLM or D3D layout): P[1][1] / P[0][0].
double aspectOf(const glm::mat4& projection) {
  const double a = std::fabs(projection[1][1] / projection[0][0]);
  return std::isfinite(a) && a > 0.05 && a < 20.0 ? a : 1.0;
}

void pickSize(const vertexpipe::meshdata::Workload& w, int default_height, RenderArgs* args) {
  const double aspect = aspectOf(w.projection);
  if (args->height <= 0 && args->width > 0)
    args->height = static_cast<int>(std::lround(args->width / aspect));
  if (args->height <= 0) args->height = default_height;
  if (args->width <= 0) args->width = static_cast<int>(std::lround(args->height * aspect));
  if (args->width > 8192 || args->height > 8192 || args->supersample < 1 || args->supersample > 8)
    fail("image size at most 8192 x 8192 and --supersample 1..8");
}

Image sphereMap(const RenderArgs& args) {
  Image map;
  std::string error;
  if (!args.sphere_map_path.empty()) {
    if (!vertexpipe::render::readPng(args.sphere_map_path, &map, &error)) fail(error);
  } else {
    map = vertexpipe::render::makeEnvironmentSphereMap(args.sphere_map_size);
  }
  if (!args.save_sphere_map_path.empty() &&
      !vertexpipe::render::writePng(args.save_sphere_map_path, map, &error))
    fail(error);
  return map;
}

void renderScene(const vertexpipe::meshdata::Workload& w, const vertexpipe::PlanOptions& options,
                 RenderArgs args) {
  using namespace vertexpipe::render;
  pickSize(w, 600, &args);
  const Image map = sphereMap(args);
  std::string error, describe;
  ClipSpaceMesh mesh;
  if (!runThroughLibrary(w, options, &mesh, &describe, &error)) fail(error);
  const int ss = args.supersample;
  auto renderer = OffscreenRenderer::create(args.width * ss, args.height * ss, &error);
  if (!renderer) fail(error);
  Image picture;
  if (!renderer->setTexture(map, texcoordOrigin(w.scene.handedness), &error) ||
      !renderer->drawClipSpace(mesh, &picture, &error))
    fail(error);
  const size_t covered = coveredPixels(picture) / static_cast<size_t>(ss * ss);
  compositeOver(&picture, environmentBackground(picture.width, picture.height, w.projection,
                                                w.scene.handedness));
  if (ss > 1) picture = downsample(picture, ss);
  if (!writePng(args.out_path, picture, &error)) fail(error);
  std::printf(
      "renderer: %s\nplan: %s\n%s: %dx%d (supersampled %dx), mesh covers %zu pixels "
      "(%.1f%%)\n",
      renderer->description().c_str(), describe.c_str(), args.out_path.c_str(), args.width,
      args.height, ss, covered, 100.0 * covered / (static_cast<double>(args.width) * args.height));
}

void renderCompare(const vertexpipe::meshdata::Workload& w, const vertexpipe::PlanOptions& options,
                   RenderArgs args) {
  using namespace vertexpipe::render;
  pickSize(w, 300, &args);
  ComparisonSettings settings;
  settings.width = args.width;
  settings.height = args.height;
  settings.supersample = args.supersample;
  settings.linear_scale = args.linear_scale;
  if (!args.precision.empty() &&
      !vertexpipe::parsePrecision(args.precision.c_str(), &settings.precision))
    fail("unknown precision '" + args.precision + "'");
  Comparison cmp;
  std::string error;
  if (!renderComparison(w, options, sphereMap(args), settings, &cmp, &error)) fail(error);
  if (!writePng(args.out_path, comparisonPicture(cmp, settings), &error)) fail(error);
  const DifferenceStats& s = cmp.stats;
  std::printf(
      "renderer: %s\n%s: panels %dx%d (supersampled %dx): linear (s = %g) | exact sphere "
      "map | GL_SPHERE_MAP | |exact - GL| x%d\n"
      "exact sphere map vs GL_SPHERE_MAP: max %d, mean %.4f (levels of 255, RGB, over %zu "
      "covered pixels); %zu pixels (%.3f%%) differ by more than %d\n",
      cmp.renderer.c_str(), args.out_path.c_str(), args.width, args.height, args.supersample,
      args.linear_scale, settings.amplify, s.max, s.mean, s.covered_pixels, s.differing_pixels,
      s.covered_pixels ? 100.0 * s.differing_pixels / s.covered_pixels : 0.0, s.tolerance);
}

}  // namespace

void registerRenderCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Render a scene's mesh with the library's texture coordinates through OpenGL (OSMesa, "
      "off-screen on the CPU) into a PNG");
  auto args = std::make_shared<RenderArgs>();
  cmd->add_option("scene", args->scene_path, "Scene file (JSON)")->required();
  cmd->add_option("--out", args->out_path, "Output PNG")->required();
  cmd->add_flag("--compare", args->compare,
                "Side by side: linear texture-matrix method, exact sphere map, OpenGL's "
                "GL_SPHERE_MAP (right-handed twin of the scene), and |exact - GL|; prints the "
                "pixel difference");
  cmd->add_option("--sphere-map", args->sphere_map_path,
                  "Sphere-map PNG (default: a generated environment: sky, sun, checker floor)");
  cmd->add_option("--save-sphere-map", args->save_sphere_map_path,
                  "Also write the sphere map used to this PNG");
  cmd->add_option("--sphere-map-size", args->sphere_map_size, "Generated sphere map size")
      ->check(CLI::Range(16, 4096));
  cmd->add_option("--width", args->width, "Image (or panel) width; default from the aspect");
  cmd->add_option("--height", args->height, "Image (or panel) height; default 600 (compare 300)");
  cmd->add_option("--supersample", args->supersample, "Render N times larger, then filter down")
      ->capture_default_str();
  cmd->add_option("--linear-scale", args->linear_scale,
                  "--compare: the linear method's scale s (1/4 first-order, 1/2 the article's)")
      ->capture_default_str();
  cmd->add_option("--isa", args->isa, "Override the scene's ISA (scalar, sse4.1, avx2, avx512)");
  cmd->add_option("--precision", args->precision,
                  "Override the scene's precision (fast, refined, exact, deterministic; "
                  "--compare defaults to exact)");
  cmd->callback([args] {
    vertexpipe::io::LoadedScene scene;
    if (vertexpipe::io::Result r = vertexpipe::io::loadScene(args->scene_path, &scene); !r)
      fail(r.error);
    vertexpipe::PlanOptions options = scene.options;
    if (!args->isa.empty() && !vertexpipe::parseIsa(args->isa.c_str(), &options.isa))
      fail("unknown ISA '" + args->isa + "'");
    vertexpipe::meshdata::Workload& w = scene.workload;
    if (!args->compare && !args->precision.empty() &&
        !vertexpipe::parsePrecision(args->precision.c_str(), &w.scene.precision))
      fail("unknown precision '" + args->precision + "'");
    if (args->compare)
      renderCompare(w, options, *args);
    else
      renderScene(w, options, *args);
  });
}
