// SPDX-License-Identifier: MIT
// The sphere-map methods compared (issue 5 item 2): the article's linear texture-matrix method
// (scale 1/2 and 1/4, with the reflection vector and with the camera-space normal) against the
// exact sphere map, in texels over the whole visible hemisphere, with an error-map picture
// over the sphere map's disc and the speed of each method.
#pragma once

#include <string>
#include <vector>

#include "measure.h"
#include "trade.h"
#include "vertexpipe/spheremap.h"

namespace vertexpipe::accuracy_tool {

struct SphereMethod {
  const char* name;
  TexGen texgen;  // kSphereMap, kReflection or kCameraSpaceNormal
  SphereMapSource source;
  float scale;  // linear methods only
};

// The exact sphere map first, then the four linear variants.
const std::vector<SphereMethod>& sphereMethods();

// Errors over one viewer's samples, and the per-pixel maximum for the error map.
struct ViewerErrors {
  metrics::TexcoordErrors errors;
  std::vector<float> panel;  // panel_size^2 texel errors (1024 map); -1 where no sample fell
};

struct MethodResult {
  SphereMethod method;
  ViewerErrors orthogonal;            // every texel centre of a 1024 map's disc
  ViewerErrors local;                 // a unit sphere 4 units in front of the eye, its visible part
  std::vector<double> ns_per_vertex;  // per allPrecisions(), skinned mesh, best ISA
};

struct SphereComparison {
  Isa isa = Isa::kScalar;
  Precision precision = Precision::kRefined;
  int grid = 1024;       // samples per side of the disc grids
  int panel_size = 256;  // pixels per side of one error-map panel
  size_t orthogonal_samples = 0, local_samples = 0, timing_vertices = 0;
  std::vector<MethodResult> methods;
};

// Measures every method on `isa` in `precision`; times each on the skinned mesh of
// `timing_vertices` vertices in every precision mode.
bool compareSphereMethods(Isa isa, Precision precision, size_t timing_vertices,
                          const TimingOptions& timing, SphereComparison* out, std::string* error);

std::string sphereMethodsTable(const SphereComparison& c);

// Two rows of panels (orthogonal viewer, local viewer), one column per method in
// sphereMethods() order, and a logarithmic colour bar from 0.001 to 512 texels.
bool writeErrorMap(const SphereComparison& c, const std::string& path, std::string* error);

}  // namespace vertexpipe::accuracy_tool
