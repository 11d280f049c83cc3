# SPDX-License-Identifier: MIT
# vertexpipe-format-floor: the AVX2 format stages on the engine path's vertices against their
# loads and stores alone (docs/benchmark.md, "The format stages' floor"). It compiles the
# library's own stage headers (src/kernels) with AVX2 + FMA. x86-64, GCC or Clang; not in the
# default tool set.
if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  message(WARNING "vertexpipe-format-floor SKIPPED: x86-64 only")
  return()
endif()
add_executable(vertexpipe-format-floor format_floor.cpp)
# -O3 whatever the build type, as the Release kernels are compiled.
target_compile_options(vertexpipe-format-floor PRIVATE -O3 ${VERTEXPIPE_ALIGNED_CODE_FLAGS})
target_include_directories(vertexpipe-format-floor PRIVATE ${PROJECT_SOURCE_DIR}/src
                                                           ${PROJECT_SOURCE_DIR}/tools/support)
target_link_libraries(vertexpipe-format-floor PRIVATE vertexpipe_warnings)
