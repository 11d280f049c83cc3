# SPDX-License-Identifier: MIT
# The scalar reference pipeline (docs/semantics.md, include/vertexpipe/reference.h): the accuracy
# oracle in double and the benchmark baseline in float, installed beside the library as
# vertexpipe::reference so that users can check their own streams against it. It uses
# vertexpipe.h's types only, so it links GLM and the public include directory, not the
# vertexpipe library. Built without FMA contraction, so its results
# do not depend on the compiler's choice to fuse a * b + c.
add_library(vertexpipe_reference STATIC stages.cpp pipeline.cpp)
add_library(vertexpipe::reference ALIAS vertexpipe_reference)
target_include_directories(vertexpipe_reference
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(vertexpipe_reference PUBLIC cxx_std_17)
target_link_libraries(vertexpipe_reference PUBLIC glm::glm
                      PRIVATE $<BUILD_INTERFACE:vertexpipe_warnings>)
target_compile_options(vertexpipe_reference PRIVATE
                       $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
set_target_properties(vertexpipe_reference PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME reference)
