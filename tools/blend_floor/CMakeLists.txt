# SPDX-License-Identifier: MIT
# vertexpipe-blend-floor: the measured floor of the AVX2 positions + normals blend, on a
# hand-written copy of its loop (docs/benchmark.md, "Offsets ahead, rows by input, and the
# floor"). x86-64, GCC or Clang; not in the default tool set.
if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  message(WARNING "vertexpipe-blend-floor SKIPPED: x86-64 only")
  return()
endif()
add_executable(vertexpipe-blend-floor blend_floor.cpp)
# -O3 whatever the build type: the figures are those of the loop as the Release kernels are
# compiled (at -O2 GCC leaves the blend's lambdas and loops rolled, and the copy measures that).
target_compile_options(vertexpipe-blend-floor PRIVATE -O3 ${VERTEXPIPE_ALIGNED_CODE_FLAGS})
target_include_directories(vertexpipe-blend-floor PRIVATE ${PROJECT_SOURCE_DIR}/tools/support)
target_link_libraries(vertexpipe-blend-floor PRIVATE vertexpipe_warnings)
