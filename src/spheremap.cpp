// SPDX-License-Identifier: MIT
// Sphere-map texture matrices (docs/semantics.md section 4).
#include "vertexpipe/spheremap.h"

#include <algorithm>
#include <cmath>

namespace vertexpipe {
namespace {

bool positiveFinite(float x) { return std::isfinite(x) && x > 0.0f; }

}  // namespace

bool sphereMapMatrix(const SphereMapLayout& layout, glm::mat4* out) {
  if (out == nullptr) return false;
  if (layout.atlas_columns == 0 || layout.atlas_rows == 0) return false;
  if (layout.cell_column >= layout.atlas_columns || layout.cell_row >= layout.atlas_rows) {
    return false;
  }
  if (layout.handedness != Handedness::kLeft && layout.handedness != Handedness::kRight) {
    return false;
  }
  const bool linear = layout.source == SphereMapSource::kLinear;
  if (!linear && layout.source != SphereMapSource::kExact) return false;
  // The scale only exists for the linear method; an exact layout may leave it at any value.
  if ((linear && !positiveFinite(layout.scale)) || !positiveFinite(layout.trim) ||
      !positiveFinite(layout.ellipse_x) || !positiveFinite(layout.ellipse_y)) {
    return false;
  }

  // Work in double so the cell arithmetic of a large atlas rounds once, at the end.
  const double columns = layout.atlas_columns;
  const double rows = layout.atlas_rows;
  const double centre_u = (layout.cell_column + 0.5) / columns;
  const double centre_v = (layout.cell_row + 0.5) / rows;
  // A unit vector's x in [-1, 1] (linear) or the exact s - 1/2 in [-1/2, 1/2] is mapped to
  // this many cell widths; with s = 1/2 and no trim the disc touches the cell's edges.
  const double source_scale = linear ? double{layout.scale} : 1.0;
  const double common = source_scale * double{layout.trim};
  const double scale_u = common * layout.ellipse_x / columns;
  double scale_v = common * layout.ellipse_y / rows;
  // Linear input is a camera-space vector whose +y is up. Direct3D's v grows downward, so the
  // left-handed map flips y; OpenGL's t grows upward. The exact texgen already applied the
  // handedness when it computed (s, t), so its matrix never flips.
  if (linear && layout.handedness == Handedness::kLeft) scale_v = -scale_v;
  // The exact source is centred on 1/2, the linear one on 0: fold the difference into the
  // offset so a single affine row maps the centre to the cell's centre.
  const double source_centre = linear ? 0.0 : 0.5;

  glm::mat4 m(0.0f);  // m[column][row]
  m[0][0] = static_cast<float>(scale_u);
  m[3][0] = static_cast<float>(centre_u - scale_u * source_centre);
  m[1][1] = static_cast<float>(scale_v);
  m[3][1] = static_cast<float>(centre_v - scale_v * source_centre);
  // Rows 2 and 3 produce the constant 1 (from t.w = 1), so a projected output of any count
  // divides by one and a 3- or 4-component fetch sees a sensible coordinate.
  m[3][2] = 1.0f;
  m[3][3] = 1.0f;
  *out = m;
  return true;
}

float sphereMapTrim(uint32_t texels_wide, float margin_texels) {
  // A negative or non-finite margin has no meaningful trim; leaving the map untrimmed is the
  // harmless answer.
  if (texels_wide == 0 || !std::isfinite(margin_texels) || margin_texels < 0.0f) return 1.0f;
  const double k = 1.0 - 2.0 * double{margin_texels} / static_cast<double>(texels_wide);
  return static_cast<float>(std::max(k, 0.0));
}

}  // namespace vertexpipe
