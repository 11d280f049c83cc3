// SPDX-License-Identifier: MIT
// `vertexpipe render`: draws a scene's mesh with the texture coordinates the library generates,
// through Mesa's OSMesa (a real OpenGL implementation running off-screen on the CPU), into a PNG.
//
// Link requirements of render*.cpp (tools/vertexpipe/CMakeLists.txt):
//   - OSMesa: pkg-config module `osmesa` (Debian libosmesa6-dev), which also provides the legacy
//     OpenGL 1.x entry points render.cpp calls (glTexGen, glTexImage2D, ...);
//   - libpng: find_package(PNG) -> PNG::PNG (Debian libpng-dev);
//   - vertexpipe::vertexpipe and vertexpipe_meshdata (and vertexpipe_io for scene files).
#pragma once

namespace CLI {
class App;
}

// Adds the `render` subcommand to `app`. The subcommand's callback does all the work and throws
// CLI::RuntimeError with a nonzero exit code (after printing the reason) when it fails.
void registerRenderCommand(CLI::App& app);
