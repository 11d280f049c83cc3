// SPDX-License-Identifier: MIT
// The sphere-map texture-matrix helpers (docs/semantics.md section 4): hand-computed matrices,
// their failure cases, and a cross-check of the linear method against the exact reference.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "vertexpipe/reference.h"
#include "vertexpipe/spheremap.h"

namespace vertexpipe {
namespace {

// (u, v) of the matrix applied to (x, y, z, w).
glm::vec2 apply(const glm::mat4& m, float x, float y, float z, float w = 1.0f) {
  const glm::vec4 t = m * glm::vec4(x, y, z, w);
  return glm::vec2(t.x, t.y);
}

void expectUv(glm::vec2 got, float u, float v) {
  EXPECT_NEAR(got.x, u, 1e-6f);
  EXPECT_NEAR(got.y, v, 1e-6f);
}

glm::mat4 matrixFor(const SphereMapLayout& layout) {
  glm::mat4 m(-7.0f);
  EXPECT_TRUE(sphereMapMatrix(layout, &m));
  return m;
}

TEST(SphereMapMatrix, DefaultIsTheLeftHandedFirstOrderReflectionMatch) {
  const glm::mat4 m = matrixFor(SphereMapLayout{});  // linear, left-handed, s = 1/4
  expectUv(apply(m, 0, 0, 0), 0.5f, 0.5f);
  expectUv(apply(m, 1, 0, 0), 0.75f, 0.5f);
  // v = 1/2 - s y: camera-space up is toward v = 0, the top of a Direct3D texture.
  expectUv(apply(m, 0, 1, 0), 0.5f, 0.25f);
  // z never moves the coordinate: the offset sits in the fourth column, not the third.
  expectUv(apply(m, 0, 0, 1), 0.5f, 0.5f);
  expectUv(apply(m, 0, 0, -1), 0.5f, 0.5f);
}

TEST(SphereMapMatrix, RightHandedKeepsTheUpwardT) {
  SphereMapLayout layout;
  layout.handedness = Handedness::kRight;
  layout.scale = 0.5f;
  const glm::mat4 m = matrixFor(layout);
  expectUv(apply(m, 0, 1, 0), 0.5f, 1.0f);  // v = 1/2 + s y
  expectUv(apply(m, -1, 0, 0), 0.0f, 0.5f);
}

TEST(SphereMapMatrix, ProjectedRowsDivideByOne) {
  const glm::mat4 m = matrixFor(SphereMapLayout{});
  const glm::vec4 t = m * glm::vec4(0.3f, -0.2f, 0.9f, 1.0f);
  EXPECT_EQ(t.z, 1.0f);
  EXPECT_EQ(t.w, 1.0f);
}

TEST(SphereMapMatrix, TrimPullsTheRimIn) {
  SphereMapLayout layout;
  layout.scale = 0.5f;
  layout.trim = sphereMapTrim(256);  // one texel of 256: k = 1 - 2/256 = 0.9921875
  const glm::mat4 m = matrixFor(layout);
  expectUv(apply(m, 1, 0, 0), 0.5f + 0.5f * 0.9921875f, 0.5f);
  expectUv(apply(m, 0, -1, 0), 0.5f, 0.5f + 0.5f * 0.9921875f);
}

TEST(SphereMapMatrix, AtlasCell) {
  SphereMapLayout layout;
  layout.scale = 0.5f;
  layout.atlas_columns = 4;
  layout.atlas_rows = 2;
  layout.cell_column = 3;
  layout.cell_row = 1;
  // Cell (3, 1) of 4 x 2: u in [0.75, 1], v in [0.5, 1], centre (0.875, 0.75).
  const glm::mat4 m = matrixFor(layout);
  expectUv(apply(m, 0, 0, 0), 0.875f, 0.75f);
  expectUv(apply(m, 1, 0, 0), 1.0f, 0.75f);
  expectUv(apply(m, -1, 0, 0), 0.75f, 0.75f);
  expectUv(apply(m, 0, 1, 0), 0.875f, 0.5f);  // up: the cell's top edge (left-handed)
  expectUv(apply(m, 0, -1, 0), 0.875f, 1.0f);
  layout.handedness = Handedness::kRight;
  expectUv(apply(matrixFor(layout), 0, 1, 0), 0.875f, 1.0f);
}

TEST(SphereMapMatrix, Ellipse) {
  SphereMapLayout layout;
  layout.scale = 0.5f;
  layout.ellipse_x = 0.8f;
  layout.ellipse_y = 0.5f;
  const glm::mat4 m = matrixFor(layout);
  expectUv(apply(m, 1, 0, 0), 0.9f, 0.5f);   // 1/2 + 1/2 * 0.8
  expectUv(apply(m, 0, 1, 0), 0.5f, 0.25f);  // 1/2 - 1/2 * 0.5
}

TEST(SphereMapMatrix, ExactSourceOnlyPlacesTheSquare) {
  SphereMapLayout layout;
  layout.source = SphereMapSource::kExact;
  layout.scale = 0.0f;  // the scale does not apply to the exact source; any value is fine
  const glm::mat4 whole = matrixFor(layout);
  // (s, t, 0, 1): the identity on the square.
  expectUv(apply(whole, 0.5f, 0.5f, 0), 0.5f, 0.5f);
  expectUv(apply(whole, 1.0f, 0.25f, 0), 1.0f, 0.25f);
  // In a trimmed atlas cell: cell (1, 0) of 2 x 2, centre (0.75, 0.25), half-size 0.25 * k.
  layout.atlas_columns = 2;
  layout.atlas_rows = 2;
  layout.cell_column = 1;
  layout.trim = 0.5f;
  const glm::mat4 cell = matrixFor(layout);
  expectUv(apply(cell, 0.5f, 0.5f, 0), 0.75f, 0.25f);
  expectUv(apply(cell, 1.0f, 0.0f, 0), 0.875f, 0.125f);
  // The exact texgen already applied the handedness: no second flip.
  layout.handedness = Handedness::kRight;
  expectUv(apply(matrixFor(layout), 1.0f, 0.0f, 0), 0.875f, 0.125f);
}

TEST(SphereMapMatrix, RejectsBadLayoutsAndLeavesTheOutputAlone) {
  const glm::mat4 untouched(-7.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const auto rejects = [&](const SphereMapLayout& layout) {
    glm::mat4 m = untouched;
    const bool ok = sphereMapMatrix(layout, &m);
    return !ok && m == untouched;
  };
  {
    SphereMapLayout l;
    l.atlas_columns = 0;
    EXPECT_TRUE(rejects(l));
  }
  {
    SphereMapLayout l;
    l.atlas_rows = 0;
    EXPECT_TRUE(rejects(l));
  }
  {
    SphereMapLayout l;
    l.atlas_columns = 3;
    l.cell_column = 3;
    EXPECT_TRUE(rejects(l));
  }
  {
    SphereMapLayout l;
    l.atlas_rows = 2;
    l.cell_row = 2;
    EXPECT_TRUE(rejects(l));
  }
  for (const float bad : {0.0f, -0.5f, nan, inf}) {
    SCOPED_TRACE(bad);
    SphereMapLayout l;
    l.scale = bad;
    EXPECT_TRUE(rejects(l)) << "scale";
    l = SphereMapLayout{};
    l.trim = bad;
    EXPECT_TRUE(rejects(l)) << "trim";
    l = SphereMapLayout{};
    l.ellipse_x = bad;
    EXPECT_TRUE(rejects(l)) << "ellipse_x";
    l = SphereMapLayout{};
    l.ellipse_y = bad;
    EXPECT_TRUE(rejects(l)) << "ellipse_y";
    l = SphereMapLayout{};
    l.source = SphereMapSource::kExact;
    l.trim = bad;
    EXPECT_TRUE(rejects(l)) << "exact trim";
  }
  EXPECT_FALSE(sphereMapMatrix(SphereMapLayout{}, nullptr));
}

TEST(SphereMapTrim, Values) {
  EXPECT_EQ(sphereMapTrim(256), 0.9921875f);          // 1 - 2/256
  EXPECT_EQ(sphereMapTrim(1024, 2.0f), 0.99609375f);  // 1 - 4/1024
  EXPECT_EQ(sphereMapTrim(4, 1.0f), 0.5f);
  EXPECT_EQ(sphereMapTrim(256, 0.0f), 1.0f);
  EXPECT_EQ(sphereMapTrim(0), 1.0f);        // no map, no trim
  EXPECT_EQ(sphereMapTrim(2, 5.0f), 0.0f);  // a margin wider than the map clamps to 0
  EXPECT_EQ(sphereMapTrim(256, -1.0f), 1.0f);
  EXPECT_EQ(sphereMapTrim(256, std::numeric_limits<float>::quiet_NaN()), 1.0f);
  EXPECT_EQ(sphereMapTrim(256, std::numeric_limits<float>::infinity()), 1.0f);
}

// With the camera-space normal and s = 1/2 the linear matrix is the exact sphere map of an
// infinite (orthogonal) viewer: for a unit normal facing the camera the reflection's half
// vector is parallel to the normal itself. This ties the helper's handedness to the
// reference's.
TEST(SphereMapMatrix, LinearNormalMethodIsExactForTheOrthogonalViewer) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const Handedness h : {Handedness::kLeft, Handedness::kRight}) {
    SphereMapLayout layout;
    layout.handedness = h;
    layout.scale = 0.5f;
    const glm::dmat4 linear(matrixFor(layout));
    const double toward_viewer = h == Handedness::kLeft ? -1.0 : 1.0;
    for (int i = 0; i < 100; ++i) {
      glm::dvec3 n(unit(gen), unit(gen), 0);
      if (glm::dot(n, n) > 0.98) continue;  // keep the normal clearly facing the camera
      n.z = toward_viewer * std::sqrt(1 - glm::dot(n, n));
      const glm::dvec3 r = reference::reflectOrthogonalViewer(n, h);
      const glm::dvec2 exact = reference::sphereMapCoordinates(r, h);
      const glm::dvec4 approx = linear * glm::dvec4(n, 1);
      EXPECT_NEAR(approx.x, exact.x, 1e-7) << "normal " << n.x << " " << n.y << " " << n.z;
      EXPECT_NEAR(approx.y, exact.y, 1e-7) << "normal " << n.x << " " << n.y << " " << n.z;
    }
  }
}

}  // namespace
}  // namespace vertexpipe
