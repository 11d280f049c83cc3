// SPDX-License-Identifier: MIT
#include "render_scene.h"

#include <cstdio>
#include <vector>

#include <glm/ext/matrix_transform.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

#include "vertexpipe/spheremap.h"

namespace vertexpipe::render {
namespace {

bool failed(const Status& s, const char* call, std::string* error) {
  if (s) return false;
  *error = std::string(call) + ": " + errorCodeName(s.code) + " (" + s.field + "): " + s.message;
  return true;
}

// Runs `scene` (its outputs already chosen) over the workload's mesh.
bool runPlan(const meshdata::Workload& workload, const SceneDesc& scene, const PlanOptions& options,
             meshdata::OutputData* out, std::string* describe, std::string* error) {
  Plan plan;
  if (failed(Plan::create(scene, options, &plan), "Plan::create", error)) return false;
  if (failed(plan.setFrame(workload.frame()), "Plan::setFrame", error)) return false;
  const size_t n = workload.mesh.vertexCount();
  out->allocate(scene, n);
  std::vector<MorphTarget> morph_targets;
  if (failed(plan.run(workload.mesh.streams(scene, &morph_targets), out->streams(), n), "Plan::run",
             error))
    return false;
  if (describe) *describe = plan.describe();
  return true;
}

bool checkTriangles(const meshdata::MeshData& mesh, std::string* error) {
  if (mesh.triangles.empty() || mesh.triangles.size() % 3 != 0) {
    *error = "mesh '" + mesh.name + "' has no triangle list to draw";
    return false;
  }
  // GL would read vertex arrays at these indices: check them first.
  for (uint32_t index : mesh.triangles) {
    if (index >= mesh.vertexCount()) {
      *error = "mesh '" + mesh.name + "': triangle index " + std::to_string(index) +
               " is not below the vertex count " + std::to_string(mesh.vertexCount());
      return false;
    }
  }
  return true;
}

glm::mat4 sphereMapTexture(SphereMapSource source, float linear_scale) {
  SphereMapLayout layout;
  layout.source = source;
  layout.handedness = Handedness::kRight;
  layout.scale = linear_scale;
  glm::mat4 m(1.0f);
  sphereMapMatrix(layout, &m);
  return m;
}

// The GL_SPHERE_MAP draw's input. Unskinned meshes go through GL's own transform from object
// space; skinned ones (fixed-function GL cannot skin) use the library's camera-space position
// and normal with an identity modelview, so GL still computes the texture coordinate itself.
bool objectSpaceMesh(const meshdata::Workload& twin, const PlanOptions& options,
                     ObjectSpaceMesh* out, std::string* error) {
  const meshdata::MeshData& mesh = twin.mesh;
  const size_t n = mesh.vertexCount();
  out->position.resize(3 * n);
  out->normal.resize(3 * n);
  out->triangles = mesh.triangles;
  out->projection = twin.projection;
  if (twin.scene.influences == 0) {
    out->modelview = twin.view * twin.world;
    for (size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) {
        out->position[3 * i + c] = mesh.position[c][i];
        out->normal[3 * i + c] = mesh.normal[c][i];
      }
    }
    return true;
  }
  SceneDesc scene = twin.scene;
  scene.texgen = TexGen::kNone;
  scene.outputs = kOutputPosition | kOutputNormal;
  meshdata::OutputData camera_space;
  if (!runPlan(twin, scene, options, &camera_space, nullptr, error)) return false;
  out->modelview = glm::mat4(1.0f);
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      out->position[3 * i + c] = camera_space.position[c][i];
      out->normal[3 * i + c] = camera_space.normal[c][i];
    }
  }
  return true;
}

}  // namespace

bool runThroughLibrary(const meshdata::Workload& workload, const PlanOptions& options,
                       ClipSpaceMesh* out, std::string* describe, std::string* error) {
  SceneDesc scene = workload.scene;
  if (scene.texgen == TexGen::kNone) {
    *error = "the scene generates no texture coordinate (texgen none): nothing to map";
    return false;
  }
  if (!checkTriangles(workload.mesh, error)) return false;
  scene.outputs = kOutputClip | kOutputTexcoord;
  meshdata::OutputData result;
  if (!runPlan(workload, scene, options, &result, describe, error)) return false;

  const size_t n = workload.mesh.vertexCount();
  const uint32_t count = scene.texcoord_count;
  // A projected texture matrix without the per-vertex divide leaves the divisor in the last
  // component: it becomes GL's q, which GL divides by per pixel (perspective correct).
  const bool q_from_last = scene.projected && !scene.divide_per_vertex;
  const uint32_t st_components = q_from_last ? count - 1 : count;
  out->clip.resize(4 * n);
  out->texcoord.resize(4 * n);
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 4; ++c) out->clip[4 * i + c] = result.clip[c][i];
    float* t = &out->texcoord[4 * i];
    t[0] = result.texcoord[0][i];
    t[1] = st_components >= 2 ? result.texcoord[1][i] : 0.0f;
    t[2] = 0.0f;
    t[3] = q_from_last ? result.texcoord[count - 1][i] : 1.0f;
  }
  out->triangles = workload.mesh.triangles;
  return true;
}

TexcoordOrigin texcoordOrigin(Handedness handedness) {
  return handedness == Handedness::kLeft ? TexcoordOrigin::kTop : TexcoordOrigin::kBottom;
}

meshdata::Workload rightHandedTwin(const meshdata::Workload& workload) {
  meshdata::Workload twin = workload;
  if (workload.scene.handedness == Handedness::kRight) return twin;
  const glm::mat4 flip_z = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 1.0f, -1.0f));
  twin.view = flip_z * workload.view;
  twin.projection = workload.projection * flip_z;
  twin.scene.handedness = Handedness::kRight;
  return twin;
}

Image environmentBackground(int width, int height, const glm::mat4& projection,
                            Handedness handedness) {
  const glm::mat4 inverse = glm::inverse(projection);
  auto unproject = [&inverse](float x, float y, float z) {
    const glm::vec4 p = inverse * glm::vec4(x, y, z, 1.0f);
    return glm::vec3(p) / p.w;
  };
  Image background(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float ndc_x = 2.0f * (x + 0.5f) / width - 1.0f;
      const float ndc_y = 1.0f - 2.0f * (y + 0.5f) / height;
      // Two depths inside both the D3D (0..1) and the GL (-1..1) range: works for orthographic
      // projections too, where every pixel looks the same way.
      glm::vec3 d = unproject(ndc_x, ndc_y, 0.75f) - unproject(ndc_x, ndc_y, 0.25f);
      if (handedness == Handedness::kLeft) d.z = -d.z;
      const glm::vec3 colour = environment(d);
      uint8_t* p = background.pixel(x, y);
      for (int c = 0; c < 3; ++c) p[c] = static_cast<uint8_t>(colour[c] * 255.0f + 0.5f);
      p[3] = 255;
    }
  }
  return background;
}

void compositeOver(Image* picture, const Image& background) {
  for (size_t i = 0; i < picture->rgba.size(); i += 4) {
    const int alpha = picture->rgba[i + 3];
    for (int c = 0; c < 3; ++c)
      picture->rgba[i + c] = static_cast<uint8_t>(
          (picture->rgba[i + c] * alpha + background.rgba[i + c] * (255 - alpha) + 127) / 255);
    picture->rgba[i + 3] = 255;
  }
}

bool renderComparison(const meshdata::Workload& workload, const PlanOptions& options,
                      const Image& sphere_map, const ComparisonSettings& settings, Comparison* out,
                      std::string* error) {
  meshdata::Workload twin = rightHandedTwin(workload);
  twin.scene.viewer = Viewer::kLocal;  // GL_SPHERE_MAP always uses the local viewer
  twin.scene.normalize = true;         // as GL_NORMALIZE does for the GL draw
  twin.scene.texcoord_count = 2;
  twin.scene.projected = false;
  twin.scene.divide_per_vertex = false;
  twin.scene.precision = settings.precision;

  meshdata::Workload linear = twin;
  linear.scene.texgen = TexGen::kReflection;
  linear.texture = sphereMapTexture(SphereMapSource::kLinear, settings.linear_scale);
  meshdata::Workload exact = twin;
  exact.scene.texgen = TexGen::kSphereMap;
  exact.texture = sphereMapTexture(SphereMapSource::kExact, 1.0f);

  ClipSpaceMesh linear_mesh, exact_mesh;
  ObjectSpaceMesh gl_mesh;
  if (!runThroughLibrary(linear, options, &linear_mesh, nullptr, error) ||
      !runThroughLibrary(exact, options, &exact_mesh, nullptr, error) ||
      !objectSpaceMesh(twin, options, &gl_mesh, error))
    return false;

  const int ss = settings.supersample;
  std::unique_ptr<OffscreenRenderer> renderer =
      OffscreenRenderer::create(settings.width * ss, settings.height * ss, error);
  if (!renderer || !renderer->setTexture(sphere_map, TexcoordOrigin::kBottom, error)) return false;
  out->renderer = renderer->description();
  if (!renderer->drawClipSpace(linear_mesh, &out->linear, error) ||
      !renderer->drawClipSpace(exact_mesh, &out->exact, error) ||
      !renderer->drawGlSphereMap(gl_mesh, &out->opengl, error))
    return false;
  if (ss > 1) {
    out->linear = downsample(out->linear, ss);
    out->exact = downsample(out->exact, ss);
    out->opengl = downsample(out->opengl, ss);
  }
  out->stats =
      difference(out->exact, out->opengl, settings.tolerance, &out->difference, settings.amplify);
  return true;
}

Image comparisonPicture(const Comparison& comparison, const ComparisonSettings& settings) {
  const Image backdrop(comparison.exact.width, comparison.exact.height, 0x303038ffu);
  std::vector<Image> panels = {comparison.linear, comparison.exact, comparison.opengl};
  for (Image& panel : panels) compositeOver(&panel, backdrop);
  panels.push_back(comparison.difference);
  char linear_label[48], diff_label[48];
  std::snprintf(linear_label, sizeof linear_label, "LINEAR MATRIX S=%.3g", settings.linear_scale);
  std::snprintf(diff_label, sizeof diff_label, "|EXACT - GL| x%d", settings.amplify);
  return sideBySide(panels, {linear_label, "EXACT SPHERE MAP", "OPENGL GL_SPHERE_MAP", diff_label},
                    8);
}

}  // namespace vertexpipe::render
