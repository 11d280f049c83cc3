// SPDX-License-Identifier: MIT
// vertexpipe-tessellation: how much the article's sphere-map methods distort at low
// tessellation. A rasterizer interpolates the per-vertex texture coordinate linearly across each
// triangle; the "right" value at a point is the one computed there, from the point's position and
// interpolated normal. This tool measures the gap at triangle centres, where it is largest for a
// smooth field, for the torus of the default scene at several subdivision levels (OpenMesh's
// Loop or sqrt3 subdivision of a coarse torus), in texels of a square map, for the exact sphere
// map and the linear texture-matrix method. Both values come from the library (vertexpipe::Plan
// in exact precision), so only the interpolation is measured.
// GCC 12 reports -Wmaybe-uninitialized inside OpenMesh's property code once it is inlined here
// (a temporary default-constructed VectorT passed by reference), although it is a system header.
#pragma GCC diagnostic push
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/Sqrt3T.hh>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "meshdata.h"
#include "vertexpipe/spheremap.h"
#include "vertexpipe/vertexpipe.h"

namespace {

using namespace vertexpipe;
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;

struct Options {
  uint32_t rings = 12;
  uint32_t sides = 6;
  int levels = 4;
  std::string subdivider = "loop";
  std::string surface = "torus";
  float texels = 1024.0f;
  float linear_scale = 0.25f;
};

constexpr float kMajor = 1.0f;  // the default scene's torus
constexpr float kMinor = 0.4f;

// The coarse torus of meshdata::makeTorus with its seam vertices welded, so subdivision sees a
// closed surface instead of a cut one with boundary rules along the seams.
TriMesh coarseTorus(uint32_t rings, uint32_t sides) {
  const meshdata::MeshData grid = meshdata::makeTorus(kMajor, kMinor, rings, sides);
  TriMesh mesh;
  std::vector<TriMesh::VertexHandle> handles;
  for (uint32_t r = 0; r < rings; ++r)
    for (uint32_t s = 0; s < sides; ++s) {
      const size_t i = static_cast<size_t>(r) * (sides + 1) + s;
      handles.push_back(mesh.add_vertex(
          TriMesh::Point(grid.position[0][i], grid.position[1][i], grid.position[2][i])));
    }
  auto welded = [&](uint32_t grid_index) {
    const uint32_t r = grid_index / (sides + 1) % rings, s = grid_index % (sides + 1) % sides;
    return handles[static_cast<size_t>(r) * sides + s];
  };
  for (size_t t = 0; t < grid.triangles.size(); t += 3)
    mesh.add_face(welded(grid.triangles[t]), welded(grid.triangles[t + 1]),
                  welded(grid.triangles[t + 2]));
  return mesh;
}

bool subdivide(TriMesh* mesh, const std::string& scheme) {
  if (scheme == "loop") {
    OpenMesh::Subdivider::Uniform::LoopT<TriMesh> loop;
    return loop(*mesh, 1);
  }
  OpenMesh::Subdivider::Uniform::Sqrt3T<TriMesh> sqrt3;
  return sqrt3(*mesh, 1);
}

// Positions, normals and triangles for the library. "torus": every vertex moved to the nearest
// point of the exact torus with its exact normal, so levels differ only in tessellation.
// "subdivided": the subdivision surface as OpenMesh made it, with OpenMesh's vertex normals.
meshdata::MeshData toMeshData(TriMesh& mesh, bool onto_torus) {
  mesh.request_face_normals();
  mesh.request_vertex_normals();
  mesh.update_normals();
  meshdata::MeshData out;
  out.name = "subdivided torus";
  for (TriMesh::VertexHandle v : mesh.vertices()) {
    glm::vec3 p(mesh.point(v)[0], mesh.point(v)[1], mesh.point(v)[2]);
    glm::vec3 n(mesh.normal(v)[0], mesh.normal(v)[1], mesh.normal(v)[2]);
    if (onto_torus) {
      const glm::vec3 centre = kMajor * glm::normalize(glm::vec3(p.x, 0.0f, p.z));
      n = glm::normalize(p - centre);
      p = centre + kMinor * n;
    }
    for (int c = 0; c < 3; ++c) {
      out.position[c].push_back(p[c]);
      out.normal[c].push_back(n[c]);
    }
  }
  for (TriMesh::FaceHandle f : mesh.faces())
    for (TriMesh::VertexHandle v : mesh.fv_range(f))
      out.triangles.push_back(static_cast<uint32_t>(v.idx()));
  return out;
}

// Triangle centres: the centroid and the mean of the three normals (the interpolated normal;
// the scene normalizes it).
meshdata::MeshData centres(const meshdata::MeshData& mesh) {
  meshdata::MeshData out;
  out.name = "triangle centres";
  for (size_t t = 0; t < mesh.triangles.size(); t += 3) {
    for (int c = 0; c < 3; ++c) {
      float p = 0.0f, n = 0.0f;
      for (int k = 0; k < 3; ++k) {
        p += mesh.position[c][mesh.triangles[t + k]];
        n += mesh.normal[c][mesh.triangles[t + k]];
      }
      out.position[c].push_back(p / 3.0f);
      out.normal[c].push_back(n / 3.0f);
    }
  }
  return out;
}

bool run(const meshdata::Workload& w, const meshdata::MeshData& mesh, meshdata::OutputData* out) {
  Plan plan;
  Status s = Plan::create(w.scene, {}, &plan);
  if (s) s = plan.setFrame(w.frame());
  if (s) {
    out->allocate(w.scene, mesh.vertexCount());
    s = plan.run(mesh.streams(w.scene), out->streams(), mesh.vertexCount());
  }
  if (!s)
    std::fprintf(stderr, "vertexpipe-tessellation: %s (%s): %s\n", errorCodeName(s.code), s.field,
                 s.message);
  return static_cast<bool>(s);
}

struct Errors {
  double max = 0.0, p99 = 0.0, mean = 0.0;  // p99: the 99th percentile
  size_t triangles = 0;                     // front-facing triangles measured
};

// Texel distance between the interpolated and the evaluated coordinate at each front-facing
// triangle's centre. Back faces are skipped: they are never seen, and their reflection vectors
// point into the sphere map's singular rim.
bool measure(const meshdata::Workload& scene, const meshdata::MeshData& mesh, float texels,
             Errors* errors) {
  meshdata::Workload w = scene;
  w.scene.outputs = kOutputTexcoord | kOutputPosition | kOutputNormal;
  const meshdata::MeshData centre_mesh = centres(mesh);
  meshdata::OutputData at_vertices, at_centres;
  if (!run(w, mesh, &at_vertices) || !run(w, centre_mesh, &at_centres)) return false;
  std::vector<double> texel_errors;
  for (size_t t = 0; t < centre_mesh.vertexCount(); ++t) {
    double facing = 0.0;
    for (int c = 0; c < 3; ++c) facing += at_centres.normal[c][t] * at_centres.position[c][t];
    if (facing >= 0.0) continue;
    double d2 = 0.0;
    for (int c = 0; c < 2; ++c) {
      double interpolated = 0.0;
      for (int k = 0; k < 3; ++k)
        interpolated += at_vertices.texcoord[c][mesh.triangles[3 * t + k]];
      const double d = interpolated / 3.0 - at_centres.texcoord[c][t];
      d2 += d * d;
    }
    texel_errors.push_back(std::sqrt(d2) * texels);
  }
  *errors = Errors{};
  errors->triangles = texel_errors.size();
  if (texel_errors.empty()) return true;
  std::sort(texel_errors.begin(), texel_errors.end());
  errors->max = texel_errors.back();
  errors->p99 = texel_errors[(texel_errors.size() - 1) * 99 / 100];
  double sum = 0.0;
  for (double e : texel_errors) sum += e;
  errors->mean = sum / static_cast<double>(texel_errors.size());
  return true;
}

glm::mat4 sphereMapTexture(SphereMapSource source, Handedness h, float scale) {
  SphereMapLayout layout;
  layout.source = source;
  layout.handedness = h;
  layout.scale = scale;
  glm::mat4 m(1.0f);
  sphereMapMatrix(layout, &m);
  return m;
}

int runTool(const Options& opt) {
  // The default scene's camera, world and projection; the exact and the linear method.
  meshdata::Workload exact = meshdata::defaultTorusScene();
  exact.scene.precision = Precision::kExact;
  exact.scene.texgen = TexGen::kSphereMap;
  exact.texture = sphereMapTexture(SphereMapSource::kExact, exact.scene.handedness, 1.0f);
  meshdata::Workload linear = exact;
  linear.scene.texgen = TexGen::kReflection;
  linear.texture =
      sphereMapTexture(SphereMapSource::kLinear, linear.scene.handedness, opt.linear_scale);

  std::printf(
      "Interpolated vs evaluated sphere-map coordinate at front-facing triangle centres, "
      "in texels of a %g-texel map.\n",
      opt.texels);
  std::printf(
      "Torus %ux%u (R = %g, r = %g), %s subdivision, %s; default scene (left-handed, "
      "local viewer, camera 4 units away), exact precision; linear method: reflection "
      "through the s = %g matrix.\n\n",
      opt.rings, opt.sides, kMajor, kMinor, opt.subdivider.c_str(),
      opt.surface == "torus" ? "vertices projected onto the exact torus with exact normals"
                             : "OpenMesh's subdivided surface and vertex normals",
      opt.linear_scale);
  std::printf(
      "| level | triangles | front-facing | exact max | exact p99 | exact mean | "
      "linear max | linear p99 | linear mean |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  TriMesh mesh = coarseTorus(opt.rings, opt.sides);
  for (int level = 0; level <= opt.levels; ++level) {
    if (level > 0 && !subdivide(&mesh, opt.subdivider)) {
      std::fprintf(stderr, "vertexpipe-tessellation: %s subdivision failed at level %d\n",
                   opt.subdivider.c_str(), level);
      return 1;
    }
    TriMesh copy = mesh;  // normals are requested on the copy; the next level starts clean
    const meshdata::MeshData data = toMeshData(copy, opt.surface == "torus");
    Errors e_exact, e_linear;
    if (!measure(exact, data, opt.texels, &e_exact) ||
        !measure(linear, data, opt.texels, &e_linear))
      return 1;
    std::printf("| %d | %zu | %zu | %.2f | %.2f | %.3f | %.2f | %.2f | %.3f |\n", level,
                data.triangles.size() / 3, e_exact.triangles, e_exact.max, e_exact.p99,
                e_exact.mean, e_linear.max, e_linear.p99, e_linear.mean);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Sphere-map distortion at low tessellation: interpolated vs exact texture "
      "coordinates at triangle centres of a subdivided torus"};
  Options opt;
  app.add_option("--rings", opt.rings, "Coarse torus: segments around the ring")
      ->check(CLI::Range(3u, 4096u))
      ->capture_default_str();
  app.add_option("--sides", opt.sides, "Coarse torus: segments around the tube")
      ->check(CLI::Range(3u, 4096u))
      ->capture_default_str();
  app.add_option("--levels", opt.levels, "Subdivision steps (rows 0..levels)")
      ->check(CLI::Range(0, 6))
      ->capture_default_str();
  app.add_option("--subdivider", opt.subdivider, "OpenMesh uniform subdivision")
      ->check(CLI::IsMember({"loop", "sqrt3"}))
      ->capture_default_str();
  app.add_option("--surface", opt.surface,
                 "torus: project vertices onto the exact torus; subdivided: keep OpenMesh's "
                 "surface and normals")
      ->check(CLI::IsMember({"torus", "subdivided"}))
      ->capture_default_str();
  app.add_option("--texels", opt.texels, "Map size for the texel unit")->capture_default_str();
  app.add_option("--linear-scale", opt.linear_scale, "The linear method's scale s")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return runTool(opt);
}
