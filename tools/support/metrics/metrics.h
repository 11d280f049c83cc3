// SPDX-License-Identifier: MIT
// Accuracy metrics: how far a float run of the Plan is from the double-precision reference
// (docs/semantics.md section 6, docs/accuracy.md). Used by the benchmark's accuracy columns,
// the vertexpipe-accuracy tool and the accuracy tests; not part of the core library.
//
// Every comparison takes the float output (component c of vertex i at got[c][i], as in
// OutputStreams) and the double reference (ref[c][i], as in reference::OutputBuffers<double>)
// over vertices [0, count), and returns one ErrorStats per measure:
//   - positions (and clip positions): relative error |got - ref| / max(|ref|, kTinyMagnitude),
//     Euclidean norms over the components;
//   - directions (normals, tangents' x, y, z, bitangents, reflection vectors): the angle between
//   got and ref in radians, and
//     the length error | |got| - |ref| | / |ref|, which is |length - 1| for a unit reference;
//   - texture coordinates: the distance in (u, v) between got and ref, in uv units (multiply
//     by a map's width for texels; see TexcoordErrors::texels);
//   - for every output, ulps: max_c |got_c - ref_c| divided by the float spacing (ulp) at the
//     reference's largest component magnitude. Scaling by the largest component, not each
//     component's own ulp, keeps tiny components (where cancellation is expected and
//     harmless) from dominating; a correctly rounded result scores at most 0.5.
//
// Non-finite values: where got and ref are both NaN, or both the same infinity, the vertex
// agrees (error 0). Where exactly one of them is non-finite, or they differ in a non-finite
// way, the error is +Inf and the vertex is counted in ErrorStats::non_finite. The reference
// vector of length 0 has no direction: a zero got scores 0, any other got scores an angle of
// pi and a length error of |got| (absolute); a zero got against a non-zero ref scores an angle
// of pi and a length error of 1.
//
// Cost: O(count) with one pass per measure plus a selection for the percentile; about 2 ms
// for 100k vertices and every output on one core. Allocates scratch per call.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "vertexpipe/reference.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::metrics {

// Reference magnitudes below this are treated as this, so a position at the origin is
// measured against an absolute floor instead of dividing by zero.
inline constexpr double kTinyMagnitude = 1e-30;

// The texture widths the reports quote texel errors for.
inline constexpr double kSmallMapTexels = 1024.0;
inline constexpr double kLargeMapTexels = 2048.0;

// One error measure over a set of vertices.
struct ErrorStats {
  double max = 0.0;       // largest error (+Inf if any vertex was non-finite where ref was not)
  double p999 = 0.0;      // 99.9th percentile (nearest rank); equals max below 1000 samples
  double mean = 0.0;      // mean over the finite errors
  size_t count = 0;       // vertices measured
  size_t non_finite = 0;  // vertices whose error is +Inf (see the header comment)
  size_t worst_vertex = SIZE_MAX;  // the vertex with the largest error; SIZE_MAX if count == 0

  // The same statistics multiplied by `factor` (e.g. uv units -> texels).
  ErrorStats scaled(double factor) const;
  // Combines two measurements of disjoint vertex sets: max and worst vertex of the larger,
  // p999 as the larger of the two (an upper bound, not the percentile of the union).
  static ErrorStats merge(const ErrorStats& a, const ErrorStats& b);
};

struct PositionErrors {
  ErrorStats relative;  // |got - ref| / max(|ref|, kTinyMagnitude)
  ErrorStats ulps;
};

struct DirectionErrors {
  ErrorStats angle;   // radians
  ErrorStats length;  // | |got| - |ref| | / |ref|: |length - 1| for a unit reference
  ErrorStats ulps;
};

struct TexcoordErrors {
  ErrorStats uv;    // distance in (u, v), uv units; components 2 and 3 do not enter it
  ErrorStats ulps;  // over all compared components
  ErrorStats texels(double map_texels) const { return uv.scaled(map_texels); }
};

// Component arrays: got[c] and ref[c] point at `count` values of component c.
PositionErrors comparePositions(const float* const* got, const double* const* ref, int components,
                                size_t count);
DirectionErrors compareDirections(const float* const got[3], const double* const ref[3],
                                  size_t count);
TexcoordErrors compareTexcoords(const float* const* got, const double* const* ref, int components,
                                size_t count);

// Every output the scene writes, compared in one call.
struct OutputErrors {
  bool has_position = false, has_clip = false, has_normal = false, has_texcoord = false;
  bool has_tangent = false, has_bitangent = false;
  PositionErrors position;
  PositionErrors clip;
  DirectionErrors normal;
  TexcoordErrors texcoord;
  DirectionErrors tangent;  // x, y, z
  // Vertices whose handedness w is not the reference's (compared exactly: w is +-1 or the
  // input's bits, never rounded; NaN against NaN agrees).
  size_t tangent_w_mismatches = 0;
  DirectionErrors bitangent;
  // The texcoords measured as a direction: meaningful when the texture matrix is the identity
  // and the texgen is a reflection or a camera-space normal with texcoord_count >= 3, the way
  // the accuracy tool measures reflection vectors. Filled only when compareOutputs() is asked
  // to (texcoord_as_direction).
  bool has_texcoord_direction = false;
  DirectionErrors texcoord_direction;
};

// Compares vertices [0, count) of every output `scene` asks for. `got` must hold the streams a
// Plan for `scene` wrote (at least `count` elements each) and `ref` the buffers the double
// reference filled for the same vertices.
OutputErrors compareOutputs(const SceneDesc& scene, const OutputStreams& got,
                            const reference::OutputBuffers<double>& ref, size_t count,
                            bool texcoord_as_direction = false);

// The distance in float ulps between two floats (0 for equal values, including +0 and -0;
// UINT32_MAX when either is NaN). Exposed for the bit-exactness tests.
uint32_t ulpDistance(float a, float b);

}  // namespace vertexpipe::metrics
