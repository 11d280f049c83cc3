# SPDX-License-Identifier: MIT
# vertexpipe-tessellation: sphere-map error of linear interpolation at triangle centres of an
# OpenMesh-subdivided torus (docs/tessellation.md).
find_package(OpenMesh QUIET)
if(NOT TARGET OpenMeshCore OR NOT TARGET OpenMeshTools)
  message(WARNING "vertexpipe-tessellation SKIPPED: needs OpenMesh (libopenmesh-dev)")
  return()
endif()
find_package(CLI11 QUIET)

add_executable(vertexpipe-tessellation main.cpp)
target_link_libraries(vertexpipe-tessellation PRIVATE vertexpipe_meshdata OpenMeshCore
                      OpenMeshTools vertexpipe_warnings)
if(TARGET CLI11::CLI11)
  target_link_libraries(vertexpipe-tessellation PRIVATE CLI11::CLI11)
endif()
