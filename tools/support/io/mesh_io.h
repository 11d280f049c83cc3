// SPDX-License-Identifier: MIT
// Mesh loading into meshdata::MeshData (structure of arrays, one triangle list).
//
// Static meshes (OBJ, OFF, PLY, STL, OM) go through OpenMesh. Skinned meshes (glTF 2.0 .gltf/.glb,
// FBX, Collada .dae, DirectX .x, and whatever else Assimp reads) go through Assimp:
//   - every mesh of the file is merged into one MeshData; a mesh without bones that sits in a
//     skinned file is attached rigidly to its node (one extra palette entry, weight 1), so the
//     node's animation moves it too; a file without any bones is baked into object space with
//     the node transforms and loaded with influences = 0;
//   - per vertex the 4 largest influences are kept and renormalised to sum 1; the report says how
//     many vertices had more and the largest weight dropped;
//   - the palette is sampled at LoadOptions::time_seconds: position and scale keys interpolated
//     linearly, rotation keys by slerp, times outside the keys clamped to the first or last key,
//     composed through the node hierarchy. palette[b] = global(node of b, t) * offset[b]: it maps
//     the mesh's bind-pose vertices into the file's root space.
//
// Normals, in both loaders: a file's normals are kept as they are, zero and unnormalised ones
// too (the library keeps a zero normal zero, and the scene's normalize decides about length;
// a static Assimp file baked with its node transforms keeps each normal's length). They are
// computed from the faces, by OpenMesh (the normalised sum of the adjacent faces' normals) or by
// Assimp (smooth normals), only for the vertices the file gives none (an OBJ vertex that no
// face corner names a normal for, every vertex of a file or Assimp mesh without normals), or for
// every vertex with Normals::kRecompute. A vertex that then has none (in no face, or only in
// degenerate ones) fails the load, naming the vertex, and so does a non-finite normal in the
// file. Texture coordinates are the file's; a vertex the file gives none gets (0, 0), and
// LoadedMesh counts them. When OpenMesh separates a non-manifold face onto copies of its
// vertices, the copies get the normals and texture coordinates of the vertices they copy.
//
// Both entry points come in two forms: a path, and a byte buffer plus a name whose extension
// picks the format (for fuzzing and for data already in memory). Malformed or unsupported input
// returns a Result naming the file and the problem; nothing is printed (OpenMesh's and Assimp's
// loggers are silenced). OBJ, PLY, STL, OM, glTF/.glb, text .x, FBX and Collada files are
// checked before the library reads them (static_checks.cpp, collada_check.cpp: structure,
// counts bounded by the file's size, indices by what they index), which refuses every crash,
// hang and oversized allocation the fuzzers found in OpenMesh 9 and Assimp 5.2; OFF is parsed
// here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

#include "meshdata.h"
#include "result.h"

namespace vertexpipe::io {

// Where a mesh's normals come from (see above).
enum class Normals {
  kFile,       // the file's, computed only for the vertices it gives none
  kRecompute,  // computed from the faces for every vertex, whatever the file has
};

struct LoadOptions {
  double time_seconds = 0.0;  // animation time of the palette (skinned meshes)
  uint32_t animation = 0;     // which of the file's animations; ignored if it has none
  // Refuse files with more vertices than this (a garbage header must not allocate gigabytes).
  size_t max_vertices = size_t{1} << 24;
  Normals normals = Normals::kFile;
};

// What a skinned load found besides the streams, and the load report.
struct Skinning {
  std::vector<std::string> bone_names;  // node name of each palette entry
  std::vector<glm::mat4> offsets;       // inverse bind matrices: mesh space to bone space
  std::vector<glm::mat4> bind_pose;     // global node transform of each bone without animation
  std::string animation_name;           // the sampled animation, empty if none
  double animation_seconds = 0.0;       // its duration
  size_t animation_count = 0;
  // Influence histogram before the 4-largest limit: vertices with 0, 1, ..., 8 or more bones.
  std::vector<size_t> influence_histogram = std::vector<size_t>(9, 0);
  size_t vertices_over_limit = 0;       // vertices that had more than 4 influences
  float largest_dropped_weight = 0.0f;  // before renormalisation
  size_t rigid_meshes = 0;              // boneless meshes attached to their node as a bone
};

struct LoadedMesh {
  meshdata::MeshData mesh;  // mesh.palette holds the frame at LoadOptions::time_seconds
  Skinning skinning;        // empty for static meshes
  std::string loader;       // "openmesh" or "assimp"
  // Every vertex's normal is the file's; otherwise `computed_normals` of them were computed from
  // the faces (all of them for a file without normals, or with Normals::kRecompute). OFF is
  // parsed by vertexpipe (OpenMesh's stream reader ignores the header's ST/C/N/4 prefix), so
  // the normals and texture coordinates of an NOFF / STOFF file are the file's.
  bool normals_from_file = false;
  size_t computed_normals = 0;
  // Every vertex has the file's texture coordinates; otherwise `missing_texcoords` of them
  // have none and hold (0, 0).
  bool texcoords_from_file = false;
  size_t missing_texcoords = 0;
};

// Lower-case extension without the dot ("glb"), empty if none.
std::string extensionOf(const std::string& path);
// True for the formats read through OpenMesh (obj, off, ply, stl, om).
bool isStaticFormat(const std::string& extension);

Result loadMesh(const std::string& path, const LoadOptions& options, LoadedMesh* out);
// `name` is used in messages and its extension picks the loader and the format.
Result loadMeshFromMemory(const void* data, size_t size, const std::string& name,
                          const LoadOptions& options, LoadedMesh* out);

// Writes a static mesh (positions, normals, texcoords, triangles) through OpenMesh; the format
// follows the extension (obj, off, ply, stl, om). PLY is written binary.
Result writeStaticMesh(const meshdata::MeshData& mesh, const std::string& path);
// The same file in memory; `extension` as above.
Result staticMeshBlob(const meshdata::MeshData& mesh, const std::string& extension,
                      std::vector<char>* out);

}  // namespace vertexpipe::io
