// SPDX-License-Identifier: MIT
// Off-screen OpenGL through Mesa's OSMesa: a real GL implementation (llvmpipe or softpipe)
// rendering on the CPU into memory, so pictures can be made on a machine without a display.
// Legacy (compatibility) GL is enough: vertex arrays, one 2D texture, glTexGen.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

#include "render_image.h"

struct osmesa_context;  // <GL/osmesa.h>'s OSMesaContext points to one

namespace vertexpipe::render {

// What the library computed, ready for the rasterizer: clip-space positions and texture
// coordinates (s, t, r, q) that GL interpolates perspective-correctly and divides by q per
// pixel (q = 1 unless the scene's texture matrix is projected).
struct ClipSpaceMesh {
  std::vector<float> clip;      // x, y, z, w per vertex
  std::vector<float> texcoord;  // s, t, r, q per vertex
  std::vector<uint32_t> triangles;
};

// Object-space input for OpenGL's own fixed-function transform and GL_SPHERE_MAP texgen.
struct ObjectSpaceMesh {
  std::vector<float> position;  // x, y, z per vertex
  std::vector<float> normal;    // x, y, z per vertex
  std::vector<uint32_t> triangles;
  glm::mat4 modelview{1.0f};  // right-handed: GL's eye space looks down -z
  glm::mat4 projection{1.0f};
};

// Where texture coordinate t = 0 lies in a sphere-map picture (row 0 at the top).
enum class TexcoordOrigin : uint8_t {
  kTop,     // Direct3D, left-handed scenes: v grows downwards
  kBottom,  // OpenGL, right-handed scenes and GL_SPHERE_MAP: t grows upwards
};

// One OSMesa context with its own colour (RGBA8) and 24-bit depth buffers, current on the
// calling thread while it exists. Renders return pictures with row 0 at the top and alpha 0
// where nothing was drawn, so coverage can be counted and a background composited.
class OffscreenRenderer {
 public:
  static std::unique_ptr<OffscreenRenderer> create(int width, int height, std::string* error);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // "Mesa/X.org llvmpipe (LLVM 15.0.6, 256 bits)" or similar, from GL_RENDERER / GL_VERSION.
  std::string description() const;

  // Uploads `map` (mipmapped, trilinear) as the texture of the following draws.
  bool setTexture(const Image& map, TexcoordOrigin origin, std::string* error);

  // Draws the library's clip positions and texture coordinates with identity GL matrices.
  bool drawClipSpace(const ClipSpaceMesh& mesh, Image* out, std::string* error);

  // Draws with GL's own modelview/projection transform, GL_NORMALIZE and GL_SPHERE_MAP texgen
  // on s and t. Use a texture uploaded with TexcoordOrigin::kBottom.
  bool drawGlSphereMap(const ObjectSpaceMesh& mesh, Image* out, std::string* error);

 private:
  OffscreenRenderer() = default;
  bool finish(Image* out, std::string* error);

  osmesa_context* context_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  std::vector<uint8_t> colour_;
  unsigned texture_ = 0;
};

}  // namespace vertexpipe::render
