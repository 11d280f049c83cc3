// SPDX-License-Identifier: MIT
// Per-output tolerances of the fused kernels against the double reference, per precision mode.
// One place for them: the kernel tests use these, and the accuracy tools may read them.
//
// Error measure (max over vertices and components): |kernel - reference| / max(1, |reference|),
// where |reference| is the Euclidean length of the reference's whole output vector of that
// vertex (3 position, 4 clip, 3 normal, texcoord_count texcoord, 4 tangent, 3 bitangent
// components). Valid for the
// well-conditioned scenes of the kernel tests: positions of magnitude ~1..10, bones with scale
// 0.8..1.2, normals facing the camera, sphere-map m >= 1, per-vertex divisors >= 0.5.
#pragma once

#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::kernel_test {

struct OutputTolerance {
  double position;   // camera-space position: products only, no root in any mode
  double clip;       // projection of the position
  double normal;     // transformed (and normalized, if asked) normal
  double texcoord;   // generated coordinate after the texture matrix (and the divide)
  double tangent;    // T_c (normalized and orthogonalized, if asked) and its w
  double bitangent;  // cross(N_c, T_c) * w: the normal's and the tangent's errors add
};

// Fast: rsqrtps has 1.5 * 2^-12 relative error (3.7e-4; rsqrt14 2^-14). A reflection
// normalizes twice and the sphere map takes a third root; the texture matrix (entries up to
// ~4) scales that. Refined squares the estimate's error (~2e-7) plus a few roundings. Exact and
// deterministic: correctly rounded roots and divides, a few ulps of the largest term.
constexpr OutputTolerance kernelTolerance(Precision precision) {
  switch (precision) {
    case Precision::kFast:
      return {4e-6, 4e-6, 1e-3, 1.5e-2, 1e-3, 2e-3};
    case Precision::kRefined:
      return {4e-6, 4e-6, 2e-6, 2e-5, 2e-6, 4e-6};
    case Precision::kExact:
    case Precision::kDeterministic:
      break;
  }
  return {4e-6, 4e-6, 1e-6, 1e-5, 1e-6, 2e-6};
}

}  // namespace vertexpipe::kernel_test
