// SPDX-License-Identifier: MIT
// Internal to vertexpipe_io: the two loader back ends and the structural checks that run before
// OpenMesh or Assimp sees a file (their readers trust counts and indices; these checks do not).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "mesh_io.h"

namespace vertexpipe::io::detail {

// The words of `s`, separated by runs of space, tab, CR and LF: the separators of the text
// formats once control characters are refused (what OpenMesh's `istream >>` skips) and XML's
// whitespace (what Assimp's Collada lists are split on).
std::vector<std::string_view> splitWords(std::string_view s);

// What OpenMesh's OBJ reader gives each vertex of the file (indexed as the file's `v` lines):
// a normal, or texture coordinates, only when some face corner names them for that vertex; the
// other vertices keep whatever the property held (OpenMesh leaves it uninitialised).
struct ObjCornerAttributes {
  std::vector<bool> named_normal;
  std::vector<bool> named_texcoord;
};

// Each returns an empty string when the bytes are acceptable, otherwise the problem (without
// the file name, which the caller prefixes). checkObj() also fills `corners` if given.
std::string checkObj(const char* data, size_t size, size_t max_vertices,
                     ObjCornerAttributes* corners = nullptr);
std::string checkPly(const char* data, size_t size, size_t max_vertices);
std::string checkStl(const char* data, size_t size, size_t max_vertices, bool* binary);
std::string checkOm(const char* data, size_t size, size_t max_vertices);

// An OFF file, read by vertexpipe itself: OpenMesh's OFF reader, given a stream, never parses
// the header's ST/C/N/4 prefix (so an NOFF file's normals are never read), takes the counts
// from the line after the keyword even when they follow it on its own line, and reads the body
// as one stream of words (a face colour becomes the next face's vertex count, a comment stops
// the stream and leaves the rest of the faces made of uninitialised indices). The mesh is then
// built through OpenMesh's importer, as its readers do.
struct OffData {
  std::vector<float> positions;      // x y z per vertex (homogeneous ones divided by w)
  std::vector<float> normals;        // x y z per vertex, empty unless the keyword has N
  std::vector<float> texcoords;      // s t per vertex, empty unless the keyword has ST
  std::vector<uint32_t> face_sizes;  // vertices of each face
  std::vector<uint32_t> face_indices;
};
std::string parseOff(const char* data, size_t size, size_t max_vertices, OffData* out);

// Run before Assimp sees a .glb: the container (chunk lengths within the file).
std::string checkGlb(const char* data, size_t size);
// Run before Assimp sees a .gltf or .glb (`binary`): the container, then the document's
// structure. `directory` holds the external buffers of a file loaded by path; a load from
// memory (`from_memory`) may have none.
std::string checkGltf(const char* data, size_t size, bool binary, const std::string& directory,
                      bool from_memory);
// Run before Assimp sees a .x: only the text flavour, walked with Assimp's grammar, its counts
// bounded by the file and its indices by what they index.
std::string checkX(const char* data, size_t size, size_t max_vertices);
// Run before Assimp sees a .fbx (ASCII or binary): no skin binds two bones of one name.
std::string checkFbx(const char* data, size_t size);
// Run before Assimp sees a .dae (collada_check.cpp): the XML, then every cross-reference Assimp
// follows (accessors against arrays, indices against inputs, skins against meshes and nodes).
std::string checkCollada(const char* data, size_t size);
// True if Assimp would hand these bytes to its Collada importer whatever their extension.
bool mayBeReadAsCollada(const char* data, size_t size);

Result loadWithOpenMesh(const char* data, size_t size, const std::string& name,
                        const std::string& extension, const LoadOptions& options, LoadedMesh* out);
// `path` non-empty: Assimp reads the file itself, so glTF's external buffers resolve.
Result loadWithAssimp(const char* data, size_t size, const std::string& path,
                      const std::string& name, const std::string& extension,
                      const LoadOptions& options, LoadedMesh* out);

}  // namespace vertexpipe::io::detail
