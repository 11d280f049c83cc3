// SPDX-License-Identifier: MIT
#include "mesh_io.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>
#include <utility>
#include <vector>

#include "child_process.h"
#include "loaders.h"

namespace vertexpipe::io {
namespace {

Result readFile(const std::string& path, std::vector<char>* out) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return Result::failure(path + ": cannot open the file");
  out->assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
  if (file.bad()) return Result::failure(path + ": read error");
  return Result::success();
}

Result load(const char* data, size_t size, const std::string& path, const std::string& name,
            const LoadOptions& options, LoadedMesh* out) {
  const std::string extension = extensionOf(name);
  if (extension.empty())
    return Result::failure(name + ": no file extension, so the format is unknown");
  if (size == 0) return Result::failure(name + ": the file is empty");
  if (extension == "gltf" || extension == "glb") {
    LoadedMesh loaded;
    if (Result r = detail::loadGltf(data, size, path, name, extension == "glb", options, &loaded);
        !r)
      return r;
    if (std::string problem = detail::loadedMeshProblem(loaded, options); !problem.empty())
      return Result::failure(name + ": " + problem);
    *out = std::move(loaded);
    return Result::success();
  }
  return detail::loadInChildProcess(data, size, path, name, extension, options, out);
}

}  // namespace

std::string extensionOf(const std::string& path) {
  const size_t slash = path.find_last_of("/\\");
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string extension = path.substr(dot + 1);
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

bool isStaticFormat(const std::string& extension) {
  return extension == "obj" || extension == "off" || extension == "ply" || extension == "stl" ||
         extension == "om";
}

Result loadMesh(const std::string& path, const LoadOptions& options, LoadedMesh* out) {
  std::vector<char> bytes;
  if (Result r = readFile(path, &bytes); !r) return r;
  // glTF's external buffers and the files Assimp's formats refer to resolve next to the file.
  const bool by_path = !isStaticFormat(extensionOf(path));
  return load(bytes.data(), bytes.size(), by_path ? path : std::string(), path, options, out);
}

Result loadMeshFromMemory(const void* data, size_t size, const std::string& name,
                          const LoadOptions& options, LoadedMesh* out) {
  return load(static_cast<const char*>(data), size, std::string(), name, options, out);
}

}  // namespace vertexpipe::io
