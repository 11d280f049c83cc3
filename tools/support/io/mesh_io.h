// SPDX-License-Identifier: MIT
// Mesh loading into meshdata::MeshData (structure of arrays, one triangle list).
//
// Untrusted files cannot take the tool down, and no third-party parser is re-implemented to
// screen them:
//   - glTF 2.0 (.gltf, .glb) is read in process by tinygltf (Debian's 2.7.0, compiled here with
//     no image decoding and no file access of its own: external buffers only from files in the
//     glTF file's directory, none for a load from memory), and then every accessor, buffer view,
//     buffer, index, joint, node, skin, sampler and count is checked against the glTF 2.0
//     specification before a byte of a buffer is read; a problem is an error naming the file and
//     the JSON path ("doc.gltf: meshes[0].primitives[0].attributes.POSITION: accessor 3 (48
//     bytes from byte 0) reaches past bufferView 1 of 36 bytes"). tinygltf itself is fuzzed
//     in process (docs/fuzzing.md).
//   - Everything else (OBJ, PLY, STL, OM through OpenMesh 9, OFF through vertexpipe's own reader
//     and OpenMesh's importer, and FBX, Collada .dae, DirectX .x and whatever else Assimp 5.2
//     reads) is loaded in a child process (fork, no exec; the tool is single-threaded while it
//     loads) with RLIMIT_CPU, RLIMIT_AS (in sanitizer builds, whose shadow memory defeats
//     RLIMIT_AS, the parent watches the child's resident memory instead) and a wall-clock limit
//     (LoadOptions::loader_*), its output closed. A crash, an abort, a hang, a CPU or memory
//     storm becomes an error naming the file and what happened ("foo.dae: assimp (in its child
//     process) was killed by signal 11 (Segmentation fault)"). The mesh comes back through a
//     pipe in a versioned, length-prefixed format (child_process.h) that the parent reads as
//     untrusted: every count bounded before anything is allocated, the sizes adding up exactly.
//   - Every loaded mesh, whichever path it took, then passes the same checks (streams of one
//     length, indices inside the mesh and the palette, finite values; loaders.h).
//
// Skinned files (glTF through tinygltf; FBX, Collada, .x through Assimp):
//   - every mesh (glTF: every primitive of every mesh node of the default scene) is merged into
//     one MeshData; a mesh without a skin that sits in a skinned file is attached rigidly to its
//     node (one extra palette entry, weight 1), so the node's animation moves it too; a file
//     without any skin is baked into object space with the node transforms at the time asked
//     and loaded with influences = 0;
//   - influences: the file's, sorted by weight, largest first. The 8 largest (kMaxInfluences;
//     glTF: JOINTS_0/WEIGHTS_0 and JOINTS_1/WEIGHTS_1), renormalised to sum 1, are the streams
//     (index_u16/index_u8/weight); more than 8 are reduced to those 8, and the report says how
//     many vertices had more and the largest weight dropped. MeshData::influences is the widest
//     vertex's count; a vertex with fewer has weight 0 (and bone 0) in the remaining slots, which
//     the skinning sum adds as zero (docs/semantics.md decision 17: one plan of the widest count
//     is correct for every vertex);
//   - the palette is sampled at LoadOptions::time_seconds: translation and scale keys
//     interpolated linearly, rotation keys by slerp along the shorter arc (glTF: STEP holds the
//     key before, CUBICSPLINE is the specification's Hermite spline), times outside the keys
//     clamped to the first or last key, composed through the node hierarchy.
//     palette[b] = global(node of b, t) * offset[b]: it maps the mesh's bind-pose vertices into
//     the file's root space (glTF: offset = the skin's inverse bind matrix, the identity without
//     inverseBindMatrices).
//   - glTF only: TANGENT (x, y, z, w) into MeshData::tangent, and morph targets (POSITION,
//     NORMAL and TANGENT deltas, sparse accessors too) into MeshData::morph_targets as dense
//     per-vertex deltas, with the weights at the loaded time (the node's or the mesh's default
//     weights, or the animation's). The scenes stream the tangents and the position, normal and
//     tangent deltas (scene.h).
//
// Normals, in every loader: a file's normals are kept as they are, zero and unnormalised ones
// too (the library keeps a zero normal zero, and the scene's normalize decides about length;
// a static file baked with its node transforms keeps each normal's length). They are computed
// from the faces (the normalised sum of the adjacent faces' unit normals; Assimp's smooth normals
// for its formats) only for the vertices the file gives none (an OBJ vertex that no face corner
// names a normal for, every vertex of a file or glTF primitive without normals), or for every
// vertex with Normals::kRecompute. A vertex that then has none (in no face, or only in
// degenerate ones) fails the load, naming the vertex, and so does a non-finite normal in the
// file. Texture coordinates are the file's (glTF: TEXCOORD_0); a vertex the file gives none gets
// (0, 0), and LoadedMesh counts them. When OpenMesh separates a non-manifold face onto copies of
// its vertices, the copies get the normals and texture coordinates of the vertices they copy.
//
// Both entry points come in two forms: a path, and a byte buffer plus a name whose extension
// picks the format (for fuzzing and for data already in memory). Malformed or unsupported input
// returns a Result naming the file and the problem; nothing is printed.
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
  // Limits of the child process that runs OpenMesh and Assimp (see above). Memory is the
  // address space the child may add (resident memory, watched by the parent, in sanitizer
  // builds); the answer it sends is held to the same size.
  double loader_cpu_seconds = 60.0;
  double loader_wall_seconds = 120.0;
  size_t loader_memory_bytes = size_t{4} << 30;
};

// What a skinned load found besides the streams, and the load report.
struct Skinning {
  std::vector<std::string> bone_names;  // node name of each palette entry
  std::vector<glm::mat4> offsets;       // inverse bind matrices: mesh space to bone space
  std::vector<glm::mat4> bind_pose;     // global node transform of each bone without animation
  std::string animation_name;           // the sampled animation, empty if none
  double animation_seconds = 0.0;       // its duration
  size_t animation_count = 0;
  // Influence histogram before the 8-largest limit: vertices with 0, 1, ..., 8 or more bones.
  std::vector<size_t> influence_histogram = std::vector<size_t>(9, 0);
  size_t vertices_over_limit = 0;       // vertices that had more than 8 influences
  float largest_dropped_weight = 0.0f;  // before renormalisation
  size_t rigid_meshes = 0;              // boneless meshes attached to their node as a bone
};

struct LoadedMesh {
  meshdata::MeshData mesh;  // mesh.palette holds the frame at LoadOptions::time_seconds
  Skinning skinning;        // empty for static meshes
  std::string loader;       // "gltf", "openmesh", "assimp" or "builtin" (the scene's meshes)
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
