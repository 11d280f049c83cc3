# SPDX-License-Identifier: MIT
# `vertexpipe-bench --peer ozz`: ozz-animation's SkinningJob, built twice into the bench.
# Included by bench/CMakeLists.txt when VERTEXPIPE_BENCH_OZZ is ON; nothing else uses ozz.
#
# Where the source comes from: FetchContent at a pinned commit (0.16.0). Without network,
# -DFETCHCONTENT_SOURCE_DIR_OZZ=<ozz-animation tree> uses a local checkout instead (FetchContent's
# own override variable). Only populated: ozz's CMake project (samples, tools, tests, its global
# flags such as -Werror) is never added; SOURCE_SUBDIR names a directory without a CMakeLists.txt
# for that, which FetchContent_MakeAvailable documents as "populate only".
#
# How the two builds live in one executable. The bench compares vertexpipe's SSE4.1 kernels with
# ozz as it ships (its default x86-64 build, SSE2) and its AVX2/AVX-512 kernels with ozz compiled
# for this machine (-march=native). Linking two builds of the same C++ code is an ODR violation:
# every inline function and template instantiation (ozz's SIMD math, SkinningJob's members, GLM's
# normalize in the post-pass) becomes a weak symbol, and the linker keeps one copy for both, so
# the "SSE2" run could silently execute the native code or the reverse. Each build is therefore
# compiled with its namespaces renamed by the preprocessor (-Dozz=vertexpipe_ozz_sse2,
# -Dglm=vertexpipe_glm_sse2, ...): every symbol of one build has its own mangled name, and no
# symbol is shared. The bench's ozz-calling file (peer_ozz_side.cpp, which also holds the GLM
# post-pass) is compiled twice the same way and exposes only a plain-C++ table of functions
# (peer_ozz_side.h) that names neither namespace. Quoted and angled #include paths are not
# macro-expanded, so the headers are found as usual. This needs no binutils post-processing
# (objcopy symbol surgery) and stays correct with any linker, LTO or a shared bench.
#
# skinning_job.cc needs nothing of ozz_base but headers (its SIMD math is inline), so only that
# one file is compiled, not the ozz libraries.
if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" OR
   NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  message(FATAL_ERROR "VERTEXPIPE_BENCH_OZZ needs GCC or Clang on x86-64 (its two ozz builds "
                      "are the default x86-64 one, SSE2, and -march=native)")
endif()

include(FetchContent)
set(VERTEXPIPE_OZZ_COMMIT 6cbdc790123aa4731d82e255df187b3a8a808256)  # ozz-animation 0.16.0
FetchContent_Declare(ozz
  GIT_REPOSITORY https://github.com/guillaumeblanc/ozz-animation.git
  GIT_TAG ${VERTEXPIPE_OZZ_COMMIT}
  SOURCE_SUBDIR vertexpipe-populate-only)
FetchContent_MakeAvailable(ozz)

set(_ozz_skinning ${ozz_SOURCE_DIR}/src/geometry/runtime/skinning_job.cc)
if(NOT EXISTS ${_ozz_skinning})
  message(FATAL_ERROR "VERTEXPIPE_BENCH_OZZ: ${ozz_SOURCE_DIR} is not an ozz-animation source "
                      "tree (no src/geometry/runtime/skinning_job.cc)")
endif()
# A local tree given through FETCHCONTENT_SOURCE_DIR_OZZ may be another version: say so, since
# the figures are then not comparable with those of the pinned one.
file(STRINGS ${ozz_SOURCE_DIR}/CMakeLists.txt _ozz_version_lines
     REGEX "set\\(OZZ_VERSION_(MAJOR|MINOR|PATCH) [0-9]+\\)")
string(REGEX REPLACE "[^;]*OZZ_VERSION_[A-Z]+ ([0-9]+)\\)" "\\1" _ozz_version "${_ozz_version_lines}")
string(REPLACE ";" "." _ozz_version "${_ozz_version}")
if(NOT _ozz_version STREQUAL "0.16.0")
  message(WARNING "VERTEXPIPE_BENCH_OZZ: ${ozz_SOURCE_DIR} is ozz-animation '${_ozz_version}', "
                  "not the pinned 0.16.0 (commit ${VERTEXPIPE_OZZ_COMMIT})")
endif()
message(STATUS "vertexpipe-bench --peer ozz: ozz-animation ${_ozz_version} from ${ozz_SOURCE_DIR}")

# Third-party code: compiled as it is, without our warning flags.
set_source_files_properties(${_ozz_skinning} PROPERTIES COMPILE_OPTIONS "-w")

# sse2: the default x86-64 target whatever CMAKE_CXX_FLAGS says (target options come last on
# the command line, so this -march wins). native: this machine, as an engine built for it.
foreach(_entry "sse2|Sse2|-march=x86-64 -mtune=generic" "native|Native|-march=native")
  string(REPLACE "|" ";" _entry "${_entry}")
  list(GET _entry 0 _build)
  list(GET _entry 1 _Build)
  list(GET _entry 2 _flags)
  separate_arguments(_flags UNIX_COMMAND "${_flags}")
  set(_target vertexpipe_bench_ozz_${_build})
  add_library(${_target} OBJECT ${_ozz_skinning} peer_ozz_side.cpp)
  target_include_directories(${_target} SYSTEM PRIVATE ${ozz_SOURCE_DIR}/include)
  target_include_directories(${_target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${_target} PRIVATE
    ozz=vertexpipe_ozz_${_build} glm=vertexpipe_glm_${_build}
    VERTEXPIPE_OZZ_SIDE=kOzzSide${_Build} VERTEXPIPE_OZZ_SIDE_NAME="${_build}"
    $<$<STREQUAL:${_build},sse2>:VERTEXPIPE_OZZ_SIDE_BASELINE=1>)
  # Aligned functions and loops, as vertexpipe's kernels (the top-level CMakeLists.txt says why).
  target_compile_options(${_target} PRIVATE ${_flags} ${VERTEXPIPE_ALIGNED_CODE_FLAGS})
  target_compile_features(${_target} PRIVATE cxx_std_17)
  # GLM headers for the post-pass; our warnings for peer_ozz_side.cpp (the ozz headers are
  # SYSTEM includes, skinning_job.cc has -w).
  target_link_libraries(${_target} PRIVATE glm::glm vertexpipe_warnings)
  target_sources(vertexpipe-bench PRIVATE $<TARGET_OBJECTS:${_target}>)
endforeach()

target_sources(vertexpipe-bench PRIVATE peer_ozz.cpp)
target_compile_definitions(vertexpipe-bench PRIVATE VERTEXPIPE_BENCH_HAVE_OZZ=1)
target_compile_definitions(vertexpipe-bench PRIVATE "VERTEXPIPE_BENCH_OZZ_VERSION=\"${_ozz_version}\"")
