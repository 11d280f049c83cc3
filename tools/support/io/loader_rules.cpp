// SPDX-License-Identifier: MIT
// The rules the loaders share (loaders.h): influences and computed normals.
#include <algorithm>
#include <cmath>

#include "loaders.h"

namespace vertexpipe::io::detail {

void keepLargestInfluences(std::vector<std::vector<Influence>>* lists, LoadedMesh* loaded) {
  meshdata::MeshData& m = loaded->mesh;
  Skinning& skin = loaded->skinning;
  uint32_t widest = 1;
  for (std::vector<Influence>& list : *lists) {
    skin.influence_histogram[std::min<size_t>(list.size(), 8)]++;
    std::stable_sort(list.begin(), list.end(),
                     [](const Influence& a, const Influence& b) { return a.weight > b.weight; });
    if (list.size() > kMaxInfluences) {
      ++skin.vertices_over_limit;
      skin.largest_dropped_weight =
          std::max(skin.largest_dropped_weight, list[kMaxInfluences].weight);
      list.resize(kMaxInfluences);
    }
    widest = std::max(widest, static_cast<uint32_t>(list.size()));
  }
  m.influences = widest;
  const size_t n = lists->size();
  for (uint32_t j = 0; j < widest; ++j) {
    m.index_u16[j].assign(n, 0);
    m.weight[j].assign(n, 0.0f);
  }
  for (size_t i = 0; i < n; ++i) {
    const std::vector<Influence>& list = (*lists)[i];
    double sum = 0.0;
    for (const Influence& influence : list) sum += influence.weight;
    for (size_t j = 0; j < list.size(); ++j) {
      m.index_u16[j][i] = static_cast<uint16_t>(list[j].bone);
      m.weight[j][i] = static_cast<float>(list[j].weight / sum);
    }
  }
  if (m.bone_count <= 256)
    for (uint32_t j = 0; j < widest; ++j)
      m.index_u8[j].assign(m.index_u16[j].begin(), m.index_u16[j].end());
}

std::vector<glm::dvec3> smoothNormals(const std::vector<double>& positions,
                                      const std::vector<uint32_t>& triangles, size_t n) {
  std::vector<glm::dvec3> sum(n, glm::dvec3(0.0));
  const auto at = [&](uint32_t v) {
    return glm::dvec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
  };
  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    const glm::dvec3 a = at(triangles[t]), b = at(triangles[t + 1]), c = at(triangles[t + 2]);
    const glm::dvec3 face = glm::cross(b - a, c - a);
    const double length = glm::length(face);
    if (!(length > 0.0) || !std::isfinite(length)) continue;
    for (int k = 0; k < 3; ++k) sum[triangles[t + k]] += face / length;
  }
  return sum;
}

glm::dmat4 composeTrs(const glm::dvec3& translation, const glm::dquat& rotation,
                      const glm::dvec3& scale) {
  glm::dmat4 m = glm::mat4_cast(rotation);
  m[0] *= scale.x;
  m[1] *= scale.y;
  m[2] *= scale.z;
  m[3] = glm::dvec4(translation, 1.0);
  return m;
}

}  // namespace vertexpipe::io::detail
