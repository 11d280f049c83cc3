// SPDX-License-Identifier: MIT
// The renderer behind `vertexpipe render`, checked on small off-screen pictures (OSMesa):
//  - the torus GL draws from the library's clip positions covers exactly the pixels an
//    independent rasterization of those positions covers;
//  - the sphere map lands the right way up in both handednesses (sky on top of the torus);
//  - the library's exact sphere map and OpenGL's own GL_SPHERE_MAP give the same picture, while
//    the linear texture-matrix method visibly does not;
//  - PNG files round-trip;
//  - the torus's triangles that face the camera wind clockwise on screen in a left-handed scene
//    (Direct3D's default front faces) and counter-clockwise in a right-handed one (OpenGL's).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "meshdata.h"
#include "render_gl.h"
#include "render_image.h"
#include "render_scene.h"

namespace vertexpipe::render {
namespace {

constexpr int kWidth = 128;
constexpr int kHeight = 96;  // the default scene's 4:3

// Creates a renderer, or says loudly why the test cannot run here.
std::unique_ptr<OffscreenRenderer> makeRenderer(int width, int height) {
  std::string error;
  std::unique_ptr<OffscreenRenderer> r = OffscreenRenderer::create(width, height, &error);
  if (!r) std::fprintf(stderr, "SKIPPED render (osmesa: %s)\n", error.c_str());
  return r;
}

const Image& sphereMap() {
  static const Image map = makeEnvironmentSphereMap(256);
  return map;
}

Image drawLibrary(OffscreenRenderer& renderer, const meshdata::Workload& w) {
  ClipSpaceMesh mesh;
  std::string error;
  Image picture;
  EXPECT_TRUE(runThroughLibrary(w, {}, &mesh, nullptr, &error)) << error;
  EXPECT_TRUE(renderer.setTexture(sphereMap(), texcoordOrigin(w.scene.handedness), &error))
      << error;
  EXPECT_TRUE(renderer.drawClipSpace(mesh, &picture, &error)) << error;
  return picture;
}

// Pixel centres inside any triangle of `mesh`, by edge functions on the perspective-divided
// clip positions: a rasterizer that shares nothing with GL's.
std::vector<uint8_t> rasterizeCoverage(const ClipSpaceMesh& mesh, int width, int height) {
  std::vector<uint8_t> covered(static_cast<size_t>(width) * height, 0);
  auto screen = [&](uint32_t v) {
    const float* c = &mesh.clip[4 * v];
    EXPECT_GT(c[3], 0.0f);  // everything lies in front of the camera
    return std::array<double, 2>{(c[0] / c[3] * 0.5 + 0.5) * width,
                                 (0.5 - c[1] / c[3] * 0.5) * height};
  };
  for (size_t t = 0; t + 2 < mesh.triangles.size(); t += 3) {
    const auto a = screen(mesh.triangles[t]), b = screen(mesh.triangles[t + 1]),
               c = screen(mesh.triangles[t + 2]);
    auto edge = [](const std::array<double, 2>& p, const std::array<double, 2>& q, double x,
                   double y) { return (q[0] - p[0]) * (y - p[1]) - (q[1] - p[1]) * (x - p[0]); };
    const double area = edge(a, b, c[0], c[1]);
    if (area == 0.0) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a[0], b[0], c[0]}))));
    const int x1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({a[0], b[0], c[0]}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a[1], b[1], c[1]}))));
    const int y1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({a[1], b[1], c[1]}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double e0 = edge(a, b, px, py) / area, e1 = edge(b, c, px, py) / area,
                     e2 = edge(c, a, px, py) / area;
        if (e0 >= 0 && e1 >= 0 && e2 >= 0) covered[static_cast<size_t>(y) * width + x] = 1;
      }
    }
  }
  return covered;
}

// Mean colour of the covered pixels in rows [row0, row1).
std::array<double, 3> meanColour(const Image& image, int row0, int row1) {
  std::array<double, 3> sum{};
  size_t n = 0;
  for (int y = row0; y < row1; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.pixel(x, y);
      if (p[3] == 0) continue;
      for (int c = 0; c < 3; ++c) sum[c] += p[c];
      ++n;
    }
  }
  for (double& s : sum) s /= std::max<size_t>(n, 1);
  return sum;
}

// First and last row holding a covered pixel.
std::pair<int, int> coveredRows(const Image& image) {
  int first = image.height, last = -1;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (image.pixel(x, y)[3] > 0) {
        first = std::min(first, y);
        last = std::max(last, y);
      }
  return {first, last};
}

TEST(Render, TorusCoversWhatItsClipPositionsCover) {
  auto renderer = makeRenderer(kWidth, kHeight);
  if (!renderer) GTEST_SKIP() << "OSMesa context unavailable";
  const meshdata::Workload w = meshdata::defaultTorusScene();
  const Image picture = drawLibrary(*renderer, w);
  ClipSpaceMesh mesh;
  std::string error;
  ASSERT_TRUE(runThroughLibrary(w, {}, &mesh, nullptr, &error)) << error;
  const std::vector<uint8_t> expected = rasterizeCoverage(mesh, kWidth, kHeight);

  size_t covered = 0, expected_covered = 0, mismatched = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const bool gl = picture.pixel(x, y)[3] > 0;
      const bool cpu = expected[static_cast<size_t>(y) * kWidth + x] != 0;
      covered += gl;
      expected_covered += cpu;
      mismatched += gl != cpu;
    }
  }
  // The torus, tilted towards a camera 4 units away, fills roughly a fifth of the picture.
  const double fraction = static_cast<double>(covered) / (kWidth * kHeight);
  EXPECT_GT(fraction, 0.12);
  EXPECT_LT(fraction, 0.30);
  // Only pixel centres lying exactly on an edge may go either way.
  EXPECT_LE(mismatched, 2 + expected_covered / 500)
      << "GL " << covered << " CPU " << expected_covered;
  // The scene is symmetric about the camera's vertical plane (the torus turns about x, the
  // eye sits above the z axis): so is the silhouette, up to pixel centres on an edge.
  size_t asymmetric = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth / 2; ++x)
      asymmetric += (picture.pixel(x, y)[3] > 0) != (picture.pixel(kWidth - 1 - x, y)[3] > 0);
  EXPECT_LE(asymmetric, 2 + covered / 500);
}

// A wrong t origin turns the sphere map upside down: the torus's top would mirror the floor.
void expectSkyOnTop(const Image& picture, const char* what) {
  const auto [first, last] = coveredRows(picture);
  ASSERT_LT(first, last) << what;
  const int band = (last - first) / 5 + 1;
  const auto top = meanColour(picture, first, first + band);
  EXPECT_GT(top[2], top[0] + 40) << what << ": the torus's top should reflect the blue sky";
}

TEST(Render, SphereMapIsTheRightWayUpInBothHandednesses) {
  auto renderer = makeRenderer(kWidth, kHeight);
  if (!renderer) GTEST_SKIP() << "OSMesa context unavailable";
  meshdata::Workload left = meshdata::defaultTorusScene();
  left.scene.texgen = TexGen::kSphereMap;
  left.texture = glm::mat4(1.0f);
  const Image left_picture = drawLibrary(*renderer, left);
  expectSkyOnTop(left_picture, "left-handed");
  const Image right_picture = drawLibrary(*renderer, rightHandedTwin(left));
  expectSkyOnTop(right_picture, "right-handed twin");
  // The twin is the same picture: same clip positions, mirrored t and mirrored upload.
  Image diff;
  const DifferenceStats s = difference(left_picture, right_picture, 2, &diff, 1);
  EXPECT_LT(s.mean, 0.2);
  EXPECT_LE(s.differing_pixels, s.covered_pixels / 200);
}

TEST(Render, ExactSphereMapMatchesGlSphereMap) {
  if (!makeRenderer(8, 8)) GTEST_SKIP() << "OSMesa context unavailable";
  ComparisonSettings settings;
  settings.width = kWidth;
  settings.height = kHeight;
  Comparison cmp;
  std::string error;
  ASSERT_TRUE(
      renderComparison(meshdata::defaultTorusScene(), {}, sphereMap(), settings, &cmp, &error))
      << error;
  const DifferenceStats& s = cmp.stats;
  std::printf("exact vs GL_SPHERE_MAP at %dx%d: max %d, mean %.4f over %zu pixels (%s)\n", kWidth,
              kHeight, s.max, s.mean, s.covered_pixels, cmp.renderer.c_str());
  EXPECT_GT(s.covered_pixels, static_cast<size_t>(kWidth * kHeight / 10));
  EXPECT_EQ(coveredPixels(cmp.exact), coveredPixels(cmp.opengl));
  // Float rounding of (s, t) moves a bilinear sample by a fraction of a level, no more.
  EXPECT_LT(s.mean, 0.1);
  EXPECT_LE(s.max, 8);

  // The same metric tells the linear method apart: it is a different picture.
  Image diff;
  const DifferenceStats linear = difference(cmp.linear, cmp.exact, 2, &diff, 1);
  EXPECT_GT(linear.mean, 10.0);
  EXPECT_GT(linear.differing_pixels, linear.covered_pixels / 4);
}

TEST(Render, CompareRejectsAMeshWithoutTriangles) {
  meshdata::Workload w = meshdata::defaultTorusScene();
  w.mesh.triangles.clear();
  ClipSpaceMesh mesh;
  std::string error;
  EXPECT_FALSE(runThroughLibrary(w, {}, &mesh, nullptr, &error));
  EXPECT_NE(error.find("triangle"), std::string::npos) << error;
  w = meshdata::defaultTorusScene();
  w.mesh.triangles[7] = static_cast<uint32_t>(w.mesh.vertexCount());
  EXPECT_FALSE(runThroughLibrary(w, {}, &mesh, nullptr, &error));
  EXPECT_NE(error.find("triangle index"), std::string::npos) << error;
}

struct ScreenWinding {
  size_t facing = 0;     // triangles whose corners all face the camera clearly
  size_t clockwise = 0;  // of those, clockwise on screen (x right, y up)
};

// Camera-facing triangles of the workload's (unskinned) mesh and how they wind on screen. The
// normals come from GLM here; the screen positions from the library's clip output.
ScreenWinding screenWinding(const meshdata::Workload& w) {
  ClipSpaceMesh mesh;
  std::string error;
  EXPECT_TRUE(runThroughLibrary(w, {}, &mesh, nullptr, &error)) << error;
  const glm::mat4 model_view = w.view * w.world;
  const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(model_view)));
  const meshdata::MeshData& m = w.mesh;
  // A corner faces the camera when its normal and the eye direction are clearly apart from
  // perpendicular: a face's own normal is then on the same side, however the mesh is cut.
  auto faces_camera = [&](uint32_t v) {
    const glm::vec3 p(model_view *
                      glm::vec4(m.position[0][v], m.position[1][v], m.position[2][v], 1));
    const glm::vec3 n = normal_matrix * glm::vec3(m.normal[0][v], m.normal[1][v], m.normal[2][v]);
    return glm::dot(glm::normalize(n), glm::normalize(p)) < -0.2f;
  };
  auto screen = [&](uint32_t v) {
    const float* c = &mesh.clip[4 * v];
    return glm::vec2(c[0] / c[3], c[1] / c[3]);
  };
  ScreenWinding result;
  for (size_t t = 0; t + 2 < m.triangles.size(); t += 3) {
    const uint32_t* corner = &m.triangles[t];
    if (!faces_camera(corner[0]) || !faces_camera(corner[1]) || !faces_camera(corner[2])) continue;
    const glm::vec2 a = screen(corner[0]), b = screen(corner[1]), c = screen(corner[2]);
    const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    ++result.facing;
    result.clockwise += area < 0.0f;
  }
  return result;
}

TEST(Render, FrontFacesWindAsEachApiExpects) {
  const meshdata::Workload left = meshdata::defaultTorusScene();
  const ScreenWinding d3d = screenWinding(left);
  EXPECT_GT(d3d.facing, left.mesh.triangles.size() / 3 / 5);
  EXPECT_EQ(d3d.clockwise, d3d.facing) << "left-handed: front faces are clockwise";

  // meshes/torus-gl-sphere-map.json: the same view, right-handed, as OpenGL sets it up.
  meshdata::Workload right = left;
  right.scene.handedness = Handedness::kRight;
  right.world = glm::rotate(glm::mat4(1.0f), -0.6f, glm::vec3(1, 0, 0));
  right.view = glm::lookAtRH(glm::vec3(0, 0.8f, 4.0f), glm::vec3(0), glm::vec3(0, 1, 0));
  right.projection = glm::perspectiveRH_NO(0.9f, 4.0f / 3.0f, 0.1f, 100.0f);
  const ScreenWinding gl = screenWinding(right);
  EXPECT_GT(gl.facing, right.mesh.triangles.size() / 3 / 5);
  EXPECT_EQ(gl.clockwise, 0u) << "right-handed: front faces are counter-clockwise";
}

TEST(RenderImage, PngRoundTrips) {
  Image image(5, 3);
  for (size_t i = 0; i < image.rgba.size(); ++i) image.rgba[i] = static_cast<uint8_t>(i * 37);
  const std::string path = ::testing::TempDir() + "vertexpipe_render_roundtrip.png";
  std::string error;
  ASSERT_TRUE(writePng(path, image, &error)) << error;
  Image back;
  ASSERT_TRUE(readPng(path, &back, &error)) << error;
  EXPECT_EQ(back.width, 5);
  EXPECT_EQ(back.height, 3);
  EXPECT_EQ(back.rgba, image.rgba);
  std::remove(path.c_str());
  EXPECT_FALSE(readPng(path, &back, &error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
}

TEST(RenderImage, SphereMapShowsSkyAboveFloor) {
  const Image map = makeEnvironmentSphereMap(64);
  const uint8_t* top = map.pixel(32, 4);      // R points up: sky
  const uint8_t* bottom = map.pixel(32, 59);  // R points down: the checker floor
  EXPECT_GT(top[2], top[0] + 60);
  EXPECT_LT(bottom[2], bottom[0]);
}

}  // namespace
}  // namespace vertexpipe::render
