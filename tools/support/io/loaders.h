// SPDX-License-Identifier: MIT
// Internal to vertexpipe_io: the loader back ends, the check every loaded mesh passes, and the
// influence rule they share.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "mesh_io.h"

namespace vertexpipe::io::detail {

// glTF 2.0 in process (gltf_loader.cpp): tinygltf, then the validation of everything it read.
// `path` non-empty: external buffers are read from files in its directory.
Result loadGltf(const char* data, size_t size, const std::string& path, const std::string& name,
                bool binary, const LoadOptions& options, LoadedMesh* out);

// Run in the child process only (child_process.cpp): the third-party readers.
Result loadWithOpenMesh(const char* data, size_t size, const std::string& name,
                        const std::string& extension, const LoadOptions& options, LoadedMesh* out);
// `path` non-empty: Assimp reads the file itself, so external references resolve.
Result loadWithAssimp(const char* data, size_t size, const std::string& path,
                      const std::string& name, const std::string& extension,
                      const LoadOptions& options, LoadedMesh* out);

// An OFF file, read by vertexpipe itself (off_reader.cpp): OpenMesh's OFF reader, given a
// stream, never parses the header's ST/C/N/4 prefix (so an NOFF file's normals are never read)
// and reads the body as one stream of words (a face colour becomes the next face's vertex
// count). The mesh is then built through OpenMesh's importer, as its readers do.
struct OffData {
  std::vector<float> positions;      // x y z per vertex (homogeneous ones divided by w)
  std::vector<float> normals;        // x y z per vertex, empty unless the keyword has N
  std::vector<float> texcoords;      // s t per vertex, empty unless the keyword has ST
  std::vector<uint32_t> face_sizes;  // vertices of each face
  std::vector<uint32_t> face_indices;
};
std::string parseOff(const char* data, size_t size, size_t max_vertices, OffData* out);

// The promises of a LoadedMesh (streams of one length, indices inside the mesh and the palette,
// weights in [0, 1], finite positions, normals and palette, at most max_vertices vertices): an
// empty string, or the first problem. Every load ends with it, whichever loader ran.
std::string loadedMeshProblem(const LoadedMesh& loaded, const LoadOptions& options);

// One bone's influence on a vertex.
struct Influence {
  uint32_t bone;
  float weight;
};
// The influence rule of every skinned loader (mesh_io.h): per vertex the influences sorted by
// weight, largest first; the 8 largest (kMaxInfluences), renormalised to sum 1, into
// index_u16/index_u8/weight, influences = the widest vertex's count, narrower vertices padded
// with weight 0 (bone 0); the histogram and the over-8 report into loaded->skinning.
// loaded->mesh.bone_count must be set.
void keepLargestInfluences(std::vector<std::vector<Influence>>* lists, LoadedMesh* loaded);

// Per vertex of `n` (positions x y z per vertex), the sum of the unit normals of its
// non-degenerate triangles: normalised, the smooth normal the glTF loader and the tube compute
// (what OpenMesh computes for the static formats); zero for a vertex in no such triangle.
std::vector<glm::dvec3> smoothNormals(const std::vector<double>& positions,
                                      const std::vector<uint32_t>& triangles, size_t n);

// The node transform of a translation, a rotation and a scale, T * R * S (glTF's and Assimp's
// order), in double as both loaders sample their animations.
glm::dmat4 composeTrs(const glm::dvec3& translation, const glm::dquat& rotation,
                      const glm::dvec3& scale);

}  // namespace vertexpipe::io::detail
