# SPDX-License-Identifier: MIT
# Procedural meshes and owning SoA containers for tests, bench and tools (not installed).
add_library(vertexpipe_meshdata STATIC meshdata.cpp)
target_include_directories(vertexpipe_meshdata PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vertexpipe_meshdata PUBLIC vertexpipe::vertexpipe PRIVATE vertexpipe_warnings)
