// SPDX-License-Identifier: MIT
// Internal to vertexpipe_io: the two loader back ends and the structural checks that run before
// OpenMesh sees a file (OpenMesh's readers trust counts and indices; these checks do not).
#pragma once

#include <cstddef>
#include <string>

#include "mesh_io.h"

namespace vertexpipe::io::detail {

// Each returns an empty string when the bytes are acceptable, otherwise the problem (without
// the file name, which the caller prefixes).
std::string checkObj(const char* data, size_t size, size_t max_vertices);
std::string checkOff(const char* data, size_t size, size_t max_vertices);
std::string checkPly(const char* data, size_t size, size_t max_vertices);
std::string checkStl(const char* data, size_t size, size_t max_vertices, bool* binary);
std::string checkOm(const char* data, size_t size, size_t max_vertices);
// Run before Assimp sees a .glb.
std::string checkGlb(const char* data, size_t size);

Result loadWithOpenMesh(const char* data, size_t size, const std::string& name,
                        const std::string& extension, const LoadOptions& options,
                        LoadedMesh* out);
// `path` non-empty: Assimp reads the file itself, so glTF's external buffers resolve.
Result loadWithAssimp(const char* data, size_t size, const std::string& path,
                      const std::string& name, const std::string& extension,
                      const LoadOptions& options, LoadedMesh* out);

}  // namespace vertexpipe::io::detail
