// SPDX-License-Identifier: MIT
#include "spheremap_methods.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "png_image.h"

namespace vertexpipe::accuracy_tool {
namespace {

// The local viewer's test object: a unit sphere whose centre is this far down the view axis.
constexpr float kSphereDistance = 4.0f;
// The colour bar's range, in texels of a 1024 map.
constexpr double kLowestTexels = 1e-3;
constexpr double kHighestTexels = 512.0;

struct Samples {
  meshdata::MeshData mesh;
  std::vector<int> grid_x, grid_y;  // the disc-grid cell each sample came from
};

// Camera-space normals on a grid over the sphere map's disc: texel centre (s, t) of a
// grid x grid map is the point (x, y) = (2s - 1, 1 - 2t) of the unit disc, whose hemisphere
// normal (x, y, -sqrt(1 - x^2 - y^2)) faces the left-handed camera. For an orthogonal viewer the
// exact sphere map sends that normal back to (s, t), so the grid covers the visible hemisphere
// exactly once per texel. `keep` filters the normals (the local viewer keeps the visible ones).
template <class Keep>
Samples discSamples(int grid, float distance, Keep keep) {
  Samples s;
  for (int j = 0; j < grid; ++j) {
    for (int i = 0; i < grid; ++i) {
      const double x = 2.0 * (i + 0.5) / grid - 1.0;
      const double y = 1.0 - 2.0 * (j + 0.5) / grid;
      const double r2 = x * x + y * y;
      if (r2 >= 1.0) continue;
      const glm::vec3 n(static_cast<float>(x), static_cast<float>(y),
                        static_cast<float>(-std::sqrt(1.0 - r2)));
      if (!keep(n)) continue;
      const glm::vec3 p = n + glm::vec3(0.0f, 0.0f, distance);
      for (int c = 0; c < 3; ++c) {
        s.mesh.position[c].push_back(p[c]);
        s.mesh.normal[c].push_back(n[c]);
      }
      s.grid_x.push_back(i);
      s.grid_y.push_back(j);
    }
  }
  return s;
}

SceneDesc methodScene(const SphereMethod& m, Viewer viewer, Precision precision) {
  SceneDesc s;
  s.normalize = true;
  s.texgen = m.texgen;
  s.viewer = viewer;
  s.handedness = Handedness::kLeft;
  s.texcoord_count = 2;
  s.outputs = kOutputTexcoord;
  s.precision = precision;
  return s;
}

glm::mat4 methodMatrix(const SphereMethod& m) {
  SphereMapLayout layout;
  layout.source = m.source;
  layout.handedness = Handedness::kLeft;
  layout.scale = m.scale;
  glm::mat4 matrix(1.0f);
  sphereMapMatrix(layout, &matrix);
  return matrix;
}

// Runs `m` over the samples and measures it against the exact sphere map in double. Samples
// land in the error-map panel at the exact (s, t) of their reflection.
bool measureViewer(const SphereMethod& m, Viewer viewer, const Samples& samples, Isa isa,
                   Precision precision, int panel_size, ViewerErrors* out, std::string* error) {
  const SphereMethod& exact = sphereMethods().front();
  FrameConstants truth_frame;
  truth_frame.texture = methodMatrix(exact);
  const SceneDesc truth_scene = methodScene(exact, viewer, precision);
  const reference::OutputBuffers<double> truth =
      runReference(truth_scene, truth_frame, samples.mesh);

  FrameConstants frame;
  frame.texture = methodMatrix(m);
  const SceneDesc scene = methodScene(m, viewer, precision);
  meshdata::OutputData got;
  if (!runPlan(scene, frame, samples.mesh, isa, &got, error)) return false;
  const size_t n = samples.mesh.vertexCount();
  const float* g[2] = {got.texcoord[0].data(), got.texcoord[1].data()};
  const double* r[2] = {truth.texcoord[0].data(), truth.texcoord[1].data()};
  out->errors = metrics::compareTexcoords(g, r, 2, n);

  out->panel.assign(static_cast<size_t>(panel_size) * panel_size, -1.0f);
  for (size_t i = 0; i < n; ++i) {
    const double du = g[0][i] - r[0][i], dv = g[1][i] - r[1][i];
    const double texels = std::sqrt(du * du + dv * dv) * metrics::kSmallMapTexels;
    const int px = std::clamp(static_cast<int>(r[0][i] * panel_size), 0, panel_size - 1);
    const int py = std::clamp(static_cast<int>(r[1][i] * panel_size), 0, panel_size - 1);
    float& cell = out->panel[static_cast<size_t>(py) * panel_size + px];
    // NaN compares false: keep it visible as the worst value.
    const float value = std::isfinite(texels) ? static_cast<float>(texels) : 1e30f;
    cell = std::max(cell, value);
  }
  return true;
}

std::string texelCell(const metrics::ErrorStats& s) {
  if (s.non_finite > 0) return "inf (" + std::to_string(s.non_finite) + ")";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, s.max < 0.1 ? "%.2g" : "%.1f", s.max);
  return buffer;
}

std::string texelP999(const metrics::ErrorStats& s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, s.p999 < 0.1 ? "%.2g" : "%.1f", s.p999);
  return std::isinf(s.p999) ? "inf" : buffer;
}

std::string texelMean(const metrics::ErrorStats& s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, s.mean < 0.1 ? "%.2g" : "%.1f", s.mean);
  return buffer;
}

}  // namespace

const std::vector<SphereMethod>& sphereMethods() {
  static const std::vector<SphereMethod> kMethods = {
      {"exact sphere map (TexGen::kSphereMap)", TexGen::kSphereMap, SphereMapSource::kExact, 1.0f},
      {"linear, reflection, s = 1/4", TexGen::kReflection, SphereMapSource::kLinear, 0.25f},
      {"linear, reflection, s = 1/2 (the article)", TexGen::kReflection, SphereMapSource::kLinear,
       0.5f},
      {"linear, normal, s = 1/2", TexGen::kCameraSpaceNormal, SphereMapSource::kLinear, 0.5f},
      {"linear, normal, s = 1/4", TexGen::kCameraSpaceNormal, SphereMapSource::kLinear, 0.25f},
  };
  return kMethods;
}

bool compareSphereMethods(Isa isa, Precision precision, size_t timing_vertices,
                          const TimingOptions& timing, SphereComparison* out, std::string* error) {
  out->isa = isa;
  out->precision = precision;
  out->timing_vertices = timing_vertices;
  const Samples orthogonal =
      discSamples(out->grid, kSphereDistance, [](glm::vec3) { return true; });
  // Visible from the eye at the origin: the normal faces it, N . (c + N) < 0.
  const Samples local = discSamples(
      out->grid, kSphereDistance, [](glm::vec3 n) { return n.z * kSphereDistance + 1.0f < 0.0f; });
  out->orthogonal_samples = orthogonal.mesh.vertexCount();
  out->local_samples = local.mesh.vertexCount();
  meshdata::Workload skinned = meshdata::skinnedScene(timing_vertices);
  for (const SphereMethod& m : sphereMethods()) {
    MethodResult result{m, {}, {}, {}};
    if (!measureViewer(m, Viewer::kOrthogonal, orthogonal, isa, precision, out->panel_size,
                       &result.orthogonal, error) ||
        !measureViewer(m, Viewer::kLocal, local, isa, precision, out->panel_size, &result.local,
                       error)) {
      return false;
    }
    skinned.scene.texgen = m.texgen;
    skinned.scene.viewer = Viewer::kLocal;
    skinned.texture = methodMatrix(m);
    for (Precision p : allPrecisions()) {
      skinned.scene.precision = p;
      const double ns = medianNsPerVertex(skinned.scene, skinned.frame(), skinned.mesh, isa,
                                          timing.samples, timing.min_sample_seconds, error);
      if (ns < 0.0) return false;
      result.ns_per_vertex.push_back(ns);
    }
    out->methods.push_back(std::move(result));
  }
  return true;
}

std::string sphereMethodsTable(const SphereComparison& c) {
  std::vector<std::string> header = {"method",
                                     "orthogonal viewer: max texels@1024",
                                     "p99.9",
                                     "mean",
                                     "local viewer: max texels@1024",
                                     "p99.9",
                                     "mean",
                                     "local max texels@2048"};
  for (Precision p : allPrecisions())
    header.push_back(std::string("ns/vertex ") + precisionName(p));
  MarkdownTable t(header);
  for (const MethodResult& r : c.methods) {
    const metrics::ErrorStats o = r.orthogonal.errors.texels(metrics::kSmallMapTexels);
    const metrics::ErrorStats l = r.local.errors.texels(metrics::kSmallMapTexels);
    std::vector<std::string> row = {
        r.method.name, texelCell(o),
        texelP999(o),  texelMean(o),
        texelCell(l),  texelP999(l),
        texelMean(l),  texelCell(r.local.errors.texels(metrics::kLargeMapTexels))};
    for (double ns : r.ns_per_vertex) row.push_back(formatFixed(ns, 2));
    t.addRow(row);
  }
  return t.str();
}

bool writeErrorMap(const SphereComparison& c, const std::string& path, std::string* error) {
  const int p = c.panel_size, margin = 8, bar_height = 16, tick = 6;
  const int columns = static_cast<int>(c.methods.size());
  const int width = columns * p + (columns + 1) * margin;
  const int height = 2 * p + 3 * margin + bar_height + tick + margin;
  RgbImage image(width, height, {255, 255, 255});
  const double log_low = std::log10(kLowestTexels), log_high = std::log10(kHighestTexels);
  auto colourOf = [&](double texels) {
    const double x = (std::log10(std::max(texels, kLowestTexels)) - log_low) / (log_high - log_low);
    return rampColour(x);
  };
  for (int m = 0; m < columns; ++m) {
    const ViewerErrors* rows[2] = {&c.methods[m].orthogonal, &c.methods[m].local};
    for (int row = 0; row < 2; ++row) {
      const int x0 = margin + m * (p + margin), y0 = margin + row * (p + margin);
      for (int y = 0; y < p; ++y) {
        for (int x = 0; x < p; ++x) {
          const double dx = 2.0 * (x + 0.5) / p - 1.0, dy = 2.0 * (y + 0.5) / p - 1.0;
          const float v = rows[row]->panel[static_cast<size_t>(y) * p + x];
          Rgb colour{255, 255, 255};
          if (v >= 0.0f)
            colour = colourOf(v);
          else if (dx * dx + dy * dy < 1.0)
            colour = {160, 160, 160};  // inside the disc, no sample landed here
          image.at(x0 + x, y0 + y) = colour;
        }
      }
    }
  }
  // The colour bar: 0.001 texel at the left, 512 at the right, a tick at every power of ten.
  const int bar_y = 2 * p + 3 * margin, bar_x0 = margin, bar_w = width - 2 * margin;
  for (int x = 0; x < bar_w; ++x) {
    const Rgb colour = rampColour(static_cast<double>(x) / (bar_w - 1));
    for (int y = 0; y < bar_height; ++y) image.at(bar_x0 + x, bar_y + y) = colour;
  }
  for (double decade = log_low; decade <= log_high; decade += 1.0) {
    const int x =
        bar_x0 + static_cast<int>((decade - log_low) / (log_high - log_low) * (bar_w - 1));
    for (int y = 0; y < tick; ++y) image.at(x, bar_y + bar_height + y) = {0, 0, 0};
  }
  return image.writePng(path, error);
}

}  // namespace vertexpipe::accuracy_tool
