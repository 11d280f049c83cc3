# SPDX-License-Identifier: MIT
# The core library: the plan, CPU detection, threads helper, skinning scan, sphere-map helpers,
# the stream allocation helper (MeshBuffers) and the per-ISA kernels (src/kernels). Depends on GLM headers only.
if(VERTEXPIPE_SHARED)
  add_library(vertexpipe SHARED)
  set_target_properties(vertexpipe PROPERTIES CXX_VISIBILITY_PRESET hidden
                                              VISIBILITY_INLINES_HIDDEN ON
                                              VERSION ${PROJECT_VERSION}
                                              SOVERSION ${PROJECT_VERSION_MAJOR})
  target_compile_definitions(vertexpipe PUBLIC VERTEXPIPE_SHARED PRIVATE VERTEXPIPE_BUILDING)
else()
  add_library(vertexpipe STATIC)
endif()
add_library(vertexpipe::vertexpipe ALIAS vertexpipe)

target_sources(vertexpipe PRIVATE
  plan.cpp             # Plan: create, prepare, bind, run
  scene_validation.cpp # SceneDesc checks
  stream_checks.cpp    # stream presence, bounds and overlap (bind, scanSkinning)
  stream_rules.cpp     # requiredStreams(): which streams a scene needs
  pose.cpp             # Pose storage and the palette
  plan_description.cpp # Plan::describe()
  pipeline.cpp         # the stage chain over blocks of vertices
  cpu.cpp              # CPU detection and the ISA choice
  status.cpp threads.cpp scan.cpp influence_ranges.cpp spheremap.cpp mesh_buffers.cpp)
target_include_directories(vertexpipe
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(vertexpipe PUBLIC cxx_std_17)
# runParallel() uses std::thread. The warnings target is build-only: it must not appear in the
# installed export (cmake/install.cmake), where a static library lists its private links.
find_package(Threads REQUIRED)
target_link_libraries(vertexpipe PUBLIC glm::glm
                      PRIVATE Threads::Threads $<BUILD_INTERFACE:vertexpipe_warnings>)
set_target_properties(vertexpipe PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The block loop and its inlined copies (the whole-line writer's, the tails') run per block of
# vertices: their loops start on 64-byte boundaries too, as the kernels' do (CMakeLists.txt).
if(VERTEXPIPE_ALIGNED_CODE_FLAGS)
  set_source_files_properties(pipeline.cpp PROPERTIES COMPILE_OPTIONS
                              "${VERTEXPIPE_ALIGNED_CODE_FLAGS}")
endif()

add_subdirectory(kernels)
add_subdirectory(reference)
