// SPDX-License-Identifier: MIT
// `vertexpipe render`: draws a scene's mesh with the texture coordinates the library generates,
// through Mesa's OSMesa (a real OpenGL implementation running off-screen on the CPU), into a PNG.
//
// Sources: render.cpp render_image.cpp render_gl.cpp render_scene.cpp. Link requirements:
//   - OSMesa: pkg-config module `osmesa` (Debian libosmesa6-dev), which also provides the legacy
//     OpenGL 1.x entry points render.cpp calls (glTexGen, glTexImage2D, ...);
//   - libpng: find_package(PNG) -> PNG::PNG (Debian libpng-dev);
//   - vertexpipe::vertexpipe and vertexpipe_meshdata; render.cpp also vertexpipe_io (scene.h).
// tests/render compiles render_image.cpp, render_gl.cpp and render_scene.cpp itself.
#pragma once

namespace CLI {
class App;
}

// Adds the `render` subcommand to `app`. The subcommand's callback does all the work and throws
// CLI::RuntimeError with a nonzero exit code (after printing the reason) when it fails.
void registerRenderCommand(CLI::App& app);
