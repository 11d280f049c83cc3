// SPDX-License-Identifier: MIT
#include "render_gl.h"

#include <GL/osmesa.h>

#include <cstdio>
#include <cstring>

#include <glm/gtc/type_ptr.hpp>

namespace vertexpipe::render {
namespace {

bool checkGl(const char* what, std::string* error) {
  const GLenum code = glGetError();
  if (code == GL_NO_ERROR) return true;
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%04x", static_cast<unsigned>(code));
  *error = std::string("OpenGL error ") + hex + " in " + what;
  return false;
}

// State shared by both draws: depth-tested, unlit, textured with the sphere map replacing the
// fragment colour, no culling. The procedural meshes face out counter-clockwise, which a
// left-handed scene's clip positions show clockwise (Direct3D's front faces) and a right-handed
// one counter-clockwise (OpenGL's); the depth test alone hides the back of a closed mesh, and
// so a mesh file wound the other way, or not consistently, is still drawn whole.
void beginDraw(int width, int height) {
  glViewport(0, 0, width, height);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glDisable(GL_LIGHTING);
  glEnable(GL_TEXTURE_2D);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
  glMatrixMode(GL_TEXTURE);
  glLoadIdentity();
}

}  // namespace

std::unique_ptr<OffscreenRenderer> OffscreenRenderer::create(int width, int height,
                                                             std::string* error) {
  std::unique_ptr<OffscreenRenderer> r(new OffscreenRenderer);
  r->context_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!r->context_) {
    *error = "OSMesaCreateContextExt failed (is Mesa's libOSMesa usable here?)";
    return nullptr;
  }
  r->width_ = width;
  r->height_ = height;
  r->colour_.assign(static_cast<size_t>(width) * height * 4, 0);
  if (!OSMesaMakeCurrent(r->context_, r->colour_.data(), GL_UNSIGNED_BYTE, width, height)) {
    *error = "OSMesaMakeCurrent failed for a " + std::to_string(width) + "x" +
             std::to_string(height) + " buffer";
    return nullptr;
  }
  return r;
}

OffscreenRenderer::~OffscreenRenderer() {
  if (!context_) return;
  if (texture_) glDeleteTextures(1, &texture_);
  OSMesaDestroyContext(context_);
}

std::string OffscreenRenderer::description() const {
  auto text = [](GLenum name) {
    const GLubyte* s = glGetString(name);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return text(GL_RENDERER) + ", OpenGL " + text(GL_VERSION);
}

bool OffscreenRenderer::setTexture(const Image& map, TexcoordOrigin origin, std::string* error) {
  // GL's first texel row is t = 0. A picture is stored top row first, so it goes up as it is
  // when t = 0 is its top, and bottom row first when t grows upwards.
  std::vector<uint8_t> rows(map.rgba.size());
  const size_t row_bytes = static_cast<size_t>(map.width) * 4;
  for (int y = 0; y < map.height; ++y) {
    const int source = origin == TexcoordOrigin::kTop ? y : map.height - 1 - y;
    std::memcpy(&rows[y * row_bytes], map.pixel(0, source), row_bytes);
  }
  if (!texture_) glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexParameteri(GL_TEXTURE_2D, GL_GENERATE_MIPMAP, GL_TRUE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, map.width, map.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
               rows.data());
  return checkGl("glTexImage2D (sphere map upload)", error);
}

bool OffscreenRenderer::drawClipSpace(const ClipSpaceMesh& mesh, Image* out, std::string* error) {
  beginDraw(width_, height_);
  // The library already produced clip coordinates: GL's transform must be the identity.
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glDisable(GL_TEXTURE_GEN_S);
  glDisable(GL_TEXTURE_GEN_T);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_TEXTURE_COORD_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  glVertexPointer(4, GL_FLOAT, 0, mesh.clip.data());
  glTexCoordPointer(4, GL_FLOAT, 0, mesh.texcoord.data());
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.triangles.size()), GL_UNSIGNED_INT,
                 mesh.triangles.data());
  glDisableClientState(GL_TEXTURE_COORD_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  if (!checkGl("drawing the library's clip-space mesh", error)) return false;
  return finish(out, error);
}

bool OffscreenRenderer::drawGlSphereMap(const ObjectSpaceMesh& mesh, Image* out,
                                        std::string* error) {
  beginDraw(width_, height_);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixf(glm::value_ptr(mesh.projection));
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixf(glm::value_ptr(mesh.modelview));
  glEnable(GL_NORMALIZE);
  glTexGeni(GL_S, GL_TEXTURE_GEN_MODE, GL_SPHERE_MAP);
  glTexGeni(GL_T, GL_TEXTURE_GEN_MODE, GL_SPHERE_MAP);
  glEnable(GL_TEXTURE_GEN_S);
  glEnable(GL_TEXTURE_GEN_T);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  glVertexPointer(3, GL_FLOAT, 0, mesh.position.data());
  glNormalPointer(GL_FLOAT, 0, mesh.normal.data());
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.triangles.size()), GL_UNSIGNED_INT,
                 mesh.triangles.data());
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  glDisable(GL_TEXTURE_GEN_S);
  glDisable(GL_TEXTURE_GEN_T);
  glDisable(GL_NORMALIZE);
  if (!checkGl("drawing with GL_SPHERE_MAP texgen", error)) return false;
  return finish(out, error);
}

bool OffscreenRenderer::finish(Image* out, std::string* error) {
  glFinish();
  if (!checkGl("glFinish", error)) return false;
  // OSMesa's buffer holds the bottom row first (OSMESA_Y_UP); pictures want the top first.
  Image picture(width_, height_);
  const size_t row_bytes = static_cast<size_t>(width_) * 4;
  for (int y = 0; y < height_; ++y)
    std::memcpy(picture.pixel(0, y), &colour_[(height_ - 1 - y) * row_bytes], row_bytes);
  *out = std::move(picture);
  return true;
}

}  // namespace vertexpipe::render
