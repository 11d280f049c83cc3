// SPDX-License-Identifier: MIT
// The last check of every load, whatever produced the mesh (the glTF loader, or the child
// process of the OpenMesh and Assimp loaders through the pipe): the promises LoadedMesh makes to
// the tools and the plan.
#include <cmath>
#include <string>

#include "loaders.h"

namespace vertexpipe::io::detail {
namespace {

bool finite(const glm::mat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

template <class Array>
bool sizedOrEmpty(const Array& arrays, int count, size_t n) {
  const bool empty = arrays[0].empty();
  for (int c = 0; c < count; ++c)
    if (arrays[c].size() != (empty ? 0 : n)) return false;
  return true;
}

}  // namespace

std::string loadedMeshProblem(const LoadedMesh& loaded, const LoadOptions& options) {
  const meshdata::MeshData& m = loaded.mesh;
  const size_t n = m.vertexCount();
  if (n == 0) return "no vertices";
  if (n > options.max_vertices)
    return std::to_string(n) + " vertices, more than the limit " +
           std::to_string(options.max_vertices);
  for (int c = 0; c < 3; ++c)
    if (m.position[c].size() != n || m.normal[c].size() != n)
      return "position and normal arrays of different lengths";
  for (int c = 0; c < 2; ++c)
    if (m.texcoord[c].size() != n) return "texture coordinate arrays of the wrong length";
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(m.position[c][i]))
        return "vertex " + std::to_string(i) + ": the position is not finite";
      if (!std::isfinite(m.normal[c][i]))
        return "vertex " + std::to_string(i) + ": the normal is not finite";
    }
  }
  if (m.triangles.size() % 3 != 0) return "a triangle list that is not a multiple of 3";
  if (m.triangles.empty()) return "no triangles";
  for (size_t t = 0; t < m.triangles.size(); ++t)
    if (m.triangles[t] >= n)
      return "triangle " + std::to_string(t / 3) + " names vertex " +
             std::to_string(m.triangles[t]) + " of " + std::to_string(n);
  if (!sizedOrEmpty(m.tangent, 4, n)) return "tangent arrays of the wrong length";
  for (const meshdata::MeshData::MorphTarget& target : m.morph_targets) {
    if (!sizedOrEmpty(target.position, 3, n) || !sizedOrEmpty(target.normal, 3, n) ||
        !sizedOrEmpty(target.tangent, 3, n))
      return "morph target arrays of the wrong length";
  }
  if (m.morph_weights.size() != m.morph_targets.size())
    return "a morph weight count unlike the target count";

  if (m.influences > kMaxInfluences)
    return std::to_string(m.influences) + " influences, more than 8";
  if (m.influences == 0) {
    if (m.bone_count != 0 || !m.palette.empty()) return "bones without influences";
    return {};
  }
  if (m.bone_count == 0 || m.bone_count > 65536)
    return std::to_string(m.bone_count) + " bones (1 to 65536)";
  if (m.palette.size() != m.bone_count) return "a palette unlike the bone count";
  for (size_t b = 0; b < m.palette.size(); ++b)
    if (!finite(m.palette[b])) return "bone " + std::to_string(b) + ": the matrix is not finite";
  const Skinning& skin = loaded.skinning;
  if (skin.bone_names.size() != m.bone_count || skin.offsets.size() != m.bone_count ||
      skin.bind_pose.size() != m.bone_count || skin.influence_histogram.size() != 9)
    return "a skinning report unlike the bone count";
  const auto weights_problem = [&](uint32_t count, const std::vector<uint16_t>* index,
                                   const std::vector<float>* weight) -> std::string {
    for (uint32_t j = 0; j < count; ++j)
      if (index[j].size() != n || weight[j].size() != n)
        return "influence arrays of the wrong length";
    for (size_t i = 0; i < n; ++i) {
      for (uint32_t j = 0; j < count; ++j) {
        if (index[j][i] >= m.bone_count)
          return "vertex " + std::to_string(i) + " names bone " + std::to_string(index[j][i]) +
                 " of " + std::to_string(m.bone_count);
        if (!(weight[j][i] >= 0.0f && weight[j][i] <= 1.0f))
          return "vertex " + std::to_string(i) + ": a weight outside [0, 1]";
      }
    }
    return {};
  };
  if (std::string p = weights_problem(m.influences, m.index_u16, m.weight); !p.empty()) return p;
  for (uint32_t j = 0; j < kMaxInfluences; ++j) {
    if (m.index_u8[j].empty()) continue;
    if (m.bone_count > 256 || j >= m.influences || m.index_u8[j].size() != n)
      return "8-bit bone indices that do not match the 16-bit ones";
    for (size_t i = 0; i < n; ++i)
      if (m.index_u8[j][i] != m.index_u16[j][i])
        return "8-bit bone indices that do not match the 16-bit ones";
  }
  return {};
}

}  // namespace vertexpipe::io::detail
