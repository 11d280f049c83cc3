# SPDX-License-Identifier: MIT
# Mesh loaders (OpenMesh, Assimp), scene files (nlohmann-json), output writers and the skinned
# test-mesh generator, for the tools and tests. The core library stays free of all three.
find_package(OpenMesh REQUIRED)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(vertexpipe_io STATIC
  mesh_io.cpp openmesh_loader.cpp assimp_loader.cpp static_checks.cpp
  collada_check.cpp
  scene.cpp outputs.cpp tube.cpp run_scene.cpp)
target_include_directories(vertexpipe_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vertexpipe_io
  PUBLIC vertexpipe::vertexpipe vertexpipe_meshdata
  PRIVATE OpenMeshCore OpenMeshTools assimp::assimp nlohmann_json::nlohmann_json
          vertexpipe_warnings)
