# SPDX-License-Identifier: MIT
# Mesh loaders (tinygltf in process; OpenMesh and Assimp in a child process), scene files
# (nlohmann-json), output writers and the skinned test-mesh generator, for the tools and tests.
# The core library stays free of all of them.
find_package(OpenMesh REQUIRED)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Debian's libtinygltf-dev: only its header is used (tinygltf_implementation.cpp compiles it,
# without image support), so sanitizers and fuzzer coverage reach it.
find_path(VERTEXPIPE_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)

add_library(vertexpipe_io STATIC
  mesh_io.cpp gltf_loader.cpp tinygltf_implementation.cpp child_process.cpp
  loaded_mesh_check.cpp loader_rules.cpp openmesh_loader.cpp off_reader.cpp assimp_loader.cpp
  scene.cpp outputs.cpp tube.cpp run_scene.cpp)
target_include_directories(vertexpipe_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(vertexpipe_io SYSTEM PRIVATE ${VERTEXPIPE_TINYGLTF_INCLUDE_DIR})
target_link_libraries(vertexpipe_io
  PUBLIC vertexpipe::vertexpipe vertexpipe_meshdata
  PRIVATE OpenMeshCore OpenMeshTools assimp::assimp nlohmann_json::nlohmann_json
          vertexpipe_warnings)
