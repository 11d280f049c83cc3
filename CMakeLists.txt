# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(vertexpipe VERSION 0.1.0
        DESCRIPTION "Fused SIMD vertex processing: skinning, normals, texgen, texture matrix"
        LANGUAGES CXX)

# Tests, bench and tools default on only when vertexpipe is the top-level project, so an engine
# that add_subdirectory()s it builds the library alone. Parent-set values win (CMP0077 is NEW).
option(VERTEXPIPE_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(VERTEXPIPE_BUILD_BENCH "Build vertexpipe-bench" ${PROJECT_IS_TOP_LEVEL})
# vertexpipe-bench --peer ozz: fetches ozz-animation (pinned commit; FETCHCONTENT_SOURCE_DIR_OZZ
# for a local tree). Only the bench uses it.
option(VERTEXPIPE_BENCH_OZZ "Build vertexpipe-bench --peer ozz (fetches ozz-animation)" OFF)
option(VERTEXPIPE_BUILD_TOOLS "Build the mesh I/O library and the vertexpipe tool" ${PROJECT_IS_TOP_LEVEL})
# OFF: the tests and the bench are built without the mesh I/O library (the loaders and scene
# files, which do not depend on the ISA): what the scalar-only test leg leaves out.
option(VERTEXPIPE_BUILD_IO "Build the mesh I/O support library for the tests and the bench" ON)
# The examples check their own results and run as tests (label `example`), so they follow the
# tests by default.
option(VERTEXPIPE_BUILD_EXAMPLES "Build the examples and run them as tests" ${VERTEXPIPE_BUILD_TESTS})
option(VERTEXPIPE_INSTALL "Generate install and package-config rules" ${PROJECT_IS_TOP_LEVEL})
option(VERTEXPIPE_SCALAR_ONLY "Build only the portable scalar kernel (no SIMD)" OFF)
option(VERTEXPIPE_ENABLE_AVX512 "Build the AVX-512 kernel" ON)
option(VERTEXPIPE_SHARED "Build a shared library with hidden symbols" OFF)
option(VERTEXPIPE_WERROR "Treat warnings as errors (on in CI, off by default)" OFF)
option(VERTEXPIPE_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
set(VERTEXPIPE_SANITIZE "" CACHE STRING "Sanitizers for the whole build, e.g. address;undefined")
# With this OFF the stage objects are built uninstrumented inside an instrumented build (faster
# to build; the guard-page tests still prove they read and write nothing past their streams).
option(VERTEXPIPE_SANITIZE_KERNELS "Instrument the kernel objects too when sanitizing" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES AND PROJECT_IS_TOP_LEVEL)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_EXTENSIONS OFF)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

find_package(glm CONFIG REQUIRED)

# Warnings for vertexpipe's own targets only; never exported to consumers.
add_library(vertexpipe_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(vertexpipe_warnings INTERFACE -Wall -Wextra -Wshadow
                         $<$<BOOL:${VERTEXPIPE_WERROR}>:-Werror>)
elseif(MSVC)
  target_compile_options(vertexpipe_warnings INTERFACE /W4 $<$<BOOL:${VERTEXPIPE_WERROR}>:/WX>)
endif()

# libFuzzer targets (tests/fuzz) only find what the code they call is built to show: every
# target gets coverage instrumentation and, unless other sanitizers were asked for, ASan+UBSan.
# libFuzzer's main is linked into the fuzz targets alone. Other compilers: see tests/fuzz.
if(VERTEXPIPE_BUILD_FUZZERS AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  if(NOT VERTEXPIPE_SANITIZE)
    set(VERTEXPIPE_SANITIZE address undefined)
  endif()
  list(APPEND VERTEXPIPE_SANITIZE fuzzer-no-link)
endif()

if(VERTEXPIPE_SANITIZE)
  list(JOIN VERTEXPIPE_SANITIZE "," _vp_sanitizers)
  add_compile_options(-fsanitize=${_vp_sanitizers} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_vp_sanitizers})
endif()

# The kernel objects and the benchmark's peer start their functions and loops on 64-byte
# boundaries. Otherwise where the linker happens to place a loop moves its speed by up to a
# tenth (ozz's SSE2 build: a third) with the same instructions, which hides changes of a few
# per cent between two builds (docs/benchmark.md, "Code placement").
include(CheckCXXCompilerFlag)
set(CMAKE_REQUIRED_QUIET ON)
check_cxx_compiler_flag("-falign-functions=64 -falign-loops=64" VERTEXPIPE_COMPILER_ALIGNS_CODE)
set(VERTEXPIPE_ALIGNED_CODE_FLAGS "")
if(VERTEXPIPE_COMPILER_ALIGNS_CODE)
  set(VERTEXPIPE_ALIGNED_CODE_FLAGS -falign-functions=64 -falign-loops=64)
endif()

add_subdirectory(src)

# Support libraries for tests, bench and tools (tools/support); never installed. Its io needs
# OpenMesh, Assimp and nlohmann-json; meshdata and metrics need GLM only.
if(VERTEXPIPE_BUILD_TESTS OR VERTEXPIPE_BUILD_BENCH OR VERTEXPIPE_BUILD_TOOLS)
  add_subdirectory(tools/support)
endif()
if(VERTEXPIPE_BUILD_TOOLS)
  if(NOT VERTEXPIPE_BUILD_IO)
    message(FATAL_ERROR "VERTEXPIPE_BUILD_TOOLS needs VERTEXPIPE_BUILD_IO")
  endif()
  add_subdirectory(tools)
endif()
if(VERTEXPIPE_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(VERTEXPIPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VERTEXPIPE_BUILD_EXAMPLES)
  enable_testing()
  add_subdirectory(examples)
endif()
if(VERTEXPIPE_INSTALL AND EXISTS ${PROJECT_SOURCE_DIR}/cmake/install.cmake)
  include(install)
endif()

message(STATUS "vertexpipe ${PROJECT_VERSION}: scalar-only=${VERTEXPIPE_SCALAR_ONLY} "
               "avx512=${VERTEXPIPE_ENABLE_AVX512} shared=${VERTEXPIPE_SHARED} "
               "tests=${VERTEXPIPE_BUILD_TESTS} bench=${VERTEXPIPE_BUILD_BENCH} "
               "tools=${VERTEXPIPE_BUILD_TOOLS} examples=${VERTEXPIPE_BUILD_EXAMPLES} "
               "sanitize='${VERTEXPIPE_SANITIZE}'")
