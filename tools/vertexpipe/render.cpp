// SPDX-License-Identifier: MIT
#include "render.h"

#include <string>

#include <CLI/CLI.hpp>

void registerRenderCommand(CLI::App& app) {
  CLI::App* render = app.add_subcommand("render", "Render a scene's mesh off-screen into a PNG");
  auto scene_path = std::make_shared<std::string>();
  auto out_path = std::make_shared<std::string>();
  render->add_option("scene", *scene_path, "Scene file (JSON)")->required();
  render->add_option("--out", *out_path, "Output PNG")->required();
  render->callback([] {
    // Work in progress (helper h6): the OSMesa renderer lands in the next commits.
    throw CLI::RuntimeError("vertexpipe render: not built yet", 2);
  });
}
