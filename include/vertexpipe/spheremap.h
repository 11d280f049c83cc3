// SPDX-License-Identifier: MIT
// Texture matrices for sphere maps (docs/semantics.md section 4).
//
// Two ways to reach a sphere map:
//  - the article's linear method: texgen kCameraSpaceNormal or kReflection, and a texture
//    matrix u = 1/2 + s x, v = 1/2 - s y (left-handed, v down; right-handed: v = 1/2 + s y).
//    With the camera-space normal, s = 1/2 is exact for an infinite viewer. With the
//    reflection vector, s = 1/4 is the first-order match near the centre; the article's
//    s = 1/2 puts a 45 degree normal on the rim. Cheap: no square root, no divide.
//  - texgen kSphereMap: the exact (s, t) of the reflection vector; the matrix then only places
//    that [0,1]^2 square (trim, atlas cell, ellipse) and the scale does not apply.
// Offsets always sit in the fourth column (multiplied by w = 1). Putting them in the third,
// where 2D texcoords keep them, multiplies them by Rz: a classic bug.
#pragma once

#include <cstdint>

#include <glm/mat4x4.hpp>

#include "vertexpipe/export.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {

enum class SphereMapSource : uint8_t {
  kLinear,  // t = (x, y, z, 1) is a camera-space normal or reflection vector
  kExact,   // t = (s, t, 0, 1) from TexGen::kSphereMap, already in [0,1]^2
};

struct SphereMapLayout {
  SphereMapSource source = SphereMapSource::kLinear;
  Handedness handedness = Handedness::kLeft;
  float scale = 0.25f;  // s, kLinear only: 1/2 for normals, 1/4 first-order for reflections
  // k < 1 pulls the disc's rim in, away from the distorted rim texels; see sphereMapTrim().
  float trim = 1.0f;
  // Separate x and y stretch, for elliptical sphere maps (1, 1 = circular).
  float ellipse_x = 1.0f;
  float ellipse_y = 1.0f;
  // Atlas: the map sits in cell (column, row) of a columns x rows grid of equal cells; row 0
  // is at v = 0. 1 x 1 is the whole texture.
  uint32_t atlas_columns = 1;
  uint32_t atlas_rows = 1;
  uint32_t cell_column = 0;
  uint32_t cell_row = 0;
};

// The texture matrix for `layout`: the disc's centre lands on the cell's centre.
//  - kLinear: u = cu + a x with a = scale * trim * ellipse_x / columns, and v = cv - b y
//    left-handed (v down) or v = cv + b y right-handed, b = scale * trim * ellipse_y / rows;
//    z never contributes, and the offsets (cu, cv) sit in the fourth column.
//  - kExact: (s, t) in [0,1]^2 is placed as a square of trim * ellipse of the cell around its
//    centre; `scale` is ignored (any value accepted) and so is `handedness`, which the exact
//    texgen has already applied.
// Rows 2 and 3 of the matrix output the constant 1, so a projected output of any count divides
// by one. Returns false (and leaves *out alone) for a null `out`, a zero-sized grid, a cell
// outside it, or a non-finite or non-positive scale (kLinear), trim or ellipse factor.
VERTEXPIPE_API bool sphereMapMatrix(const SphereMapLayout& layout, glm::mat4* out);

// The trim factor that keeps `margin_texels` texels free at the rim of a map `texels_wide`
// texels across: k = 1 - 2 * margin / width (k = 1 - 2/W for one texel). Returns 1 (no trim)
// for width 0 or a negative or non-finite margin, and 0 for a margin of half the width or
// more (which sphereMapMatrix() then refuses).
VERTEXPIPE_API float sphereMapTrim(uint32_t texels_wide, float margin_texels = 1.0f);

}  // namespace vertexpipe
