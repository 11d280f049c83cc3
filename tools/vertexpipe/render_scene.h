// SPDX-License-Identifier: MIT
// From a scene to pictures: runs a meshdata::Workload through a vertexpipe::Plan, hands the
// clip positions and texture coordinates to the off-screen renderer, and builds the comparison
// of the linear texture-matrix method, the exact sphere map and OpenGL's GL_SPHERE_MAP.
// Independent of the scene-file parser: anything that yields a Workload can be drawn.
#pragma once

#include <string>

#include "meshdata.h"
#include "render_gl.h"
#include "render_image.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::render {

// Runs the workload's mesh through a Plan of its scene (outputs replaced by clip position and
// texture coordinate; the rest of the scene, precision included, as given) and packs the result
// for GL. Fails for scenes that generate no texture coordinate or meshes without triangles.
// `describe` (optional) receives the plan's one-line description.
bool runThroughLibrary(const meshdata::Workload& workload, const PlanOptions& options,
                       ClipSpaceMesh* out, std::string* describe, std::string* error);

// Where t = 0 lies in the sphere-map picture for a scene of this handedness.
TexcoordOrigin texcoordOrigin(Handedness handedness);

// The same picture in a right-handed camera space: with S = diag(1, 1, -1), view' = S * view and
// projection' = projection * S, so clip positions are unchanged. Right-handed input is copied.
meshdata::Workload rightHandedTwin(const meshdata::Workload& workload);

// environment() as seen through a camera with this projection, one direction per pixel centre:
// the background that matches the sphere map's reflections.
Image environmentBackground(int width, int height, const glm::mat4& projection,
                            Handedness handedness);

// Pixels of `picture` with alpha 0 take the background's colour; every pixel becomes opaque.
void compositeOver(Image* picture, const Image& background);

struct ComparisonSettings {
  int width = 400;  // of each panel
  int height = 300;
  int supersample = 1;         // render at this multiple and box-filter down
  float linear_scale = 0.25f;  // the linear method's s (1/4: first-order match of the centre)
  int tolerance = 2;           // channel difference counted as "differing" in the statistics
  int amplify = 8;             // the difference panel shows 40 + amplify * difference
  Precision precision = Precision::kExact;  // of the library's two renders
};

struct Comparison {
  Image linear;      // reflection vector through the linear sphere-map texture matrix
  Image exact;       // the library's exact sphere map (TexGen::kSphereMap)
  Image opengl;      // OpenGL's own glTexGen(GL_SPHERE_MAP) on the object-space mesh
  Image difference;  // |exact - opengl|
  DifferenceStats stats;
  std::string renderer;  // GL_RENDERER and GL_VERSION
};

// Renders the three methods on the right-handed twin of `workload` (its mesh, world, camera and
// projection; local viewer, normals normalized) with `sphere_map`, and their difference.
bool renderComparison(const meshdata::Workload& workload, const PlanOptions& options,
                      const Image& sphere_map, const ComparisonSettings& settings, Comparison* out,
                      std::string* error);

// The four panels side by side with their labels.
Image comparisonPicture(const Comparison& comparison, const ComparisonSettings& settings);

}  // namespace vertexpipe::render
