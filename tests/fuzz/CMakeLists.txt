# SPDX-License-Identifier: MIT
# Fuzz targets; docs/fuzzing.md says how to run them for hours.
#
# With clang and VERTEXPIPE_BUILD_FUZZERS=ON each target is a libFuzzer binary, and CTest runs
# each one for VERTEXPIPE_FUZZ_SECONDS from its seed corpus (corpus/<target>) and its saved
# crashes (regressions/<target>), label "fuzz"; any crash, sanitizer report or broken check
# fails the test. `cmake --build <dir> --target vertexpipe_fuzzers` builds just these.
#
# Otherwise each target is linked with a replay driver and CTest runs the seed corpus and the
# regressions once (label "fuzz-replay"), so inputs that once crashed keep running in the GCC
# builds, the sanitizer leg included.

set(VERTEXPIPE_FUZZ_SECONDS 20 CACHE STRING "Length of each fuzz target's CTest run, in seconds")
set(VERTEXPIPE_FUZZ_RSS_MB 2048 CACHE STRING "Memory limit of a fuzz run (libFuzzer -rss_limit_mb)")

set(_vp_libfuzzer OFF)
if(VERTEXPIPE_BUILD_FUZZERS)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    set(_vp_libfuzzer ON)
  else()
    message(WARNING "VERTEXPIPE_BUILD_FUZZERS=ON needs clang (libFuzzer ships with it); with "
                    "${CMAKE_CXX_COMPILER_ID} only the replay tests of the corpus and the "
                    "regressions are built. Configure a separate build directory with "
                    "-DCMAKE_CXX_COMPILER=clang++ to get the fuzzers.")
  endif()
endif()

add_custom_target(vertexpipe_fuzzers)

# Re-run CMake when a regressions/<target> directory appears.
file(GLOB _vp_regression_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/*)

# vertexpipe_add_fuzzer(NAME SOURCES ... LIBS ... [DEFINITIONS ...] [DICT file]): the target
# NAME (libFuzzer) or NAME_replay (replay driver), and its CTest test.
function(vertexpipe_add_fuzzer name)
  cmake_parse_arguments(ARG "NO_BOUNDED_RUN" "DICT" "SOURCES;LIBS;DEFINITIONS" ${ARGN})
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()

  if(_vp_libfuzzer)
    set(target ${name})
    add_executable(${target} ${ARG_SOURCES})
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    add_dependencies(vertexpipe_fuzzers ${target})
    # New inputs go to the first corpus directory, so it lives in the build tree; the seed
    # corpus and the regressions are only read.
    set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
    file(MAKE_DIRECTORY ${work}/corpus ${work}/artifacts)
    set(dict)
    if(ARG_DICT)
      set(dict -dict=${CMAKE_CURRENT_SOURCE_DIR}/dict/${ARG_DICT})
    endif()
    set(test ${name})
    add_test(NAME ${test}
             COMMAND ${target} -max_total_time=${VERTEXPIPE_FUZZ_SECONDS}
                     -rss_limit_mb=${VERTEXPIPE_FUZZ_RSS_MB} -timeout=30 -print_final_stats=1
                     -artifact_prefix=${work}/artifacts/ ${dict} ${work}/corpus ${inputs})
    math(EXPR timeout "${VERTEXPIPE_FUZZ_SECONDS} + 180")
    set_tests_properties(${test} PROPERTIES LABELS fuzz TIMEOUT ${timeout})
    if(ARG_NO_BOUNDED_RUN)
      # Built for long runs, but the bounded run would only rediscover a known crash.
      set_tests_properties(${test} PROPERTIES DISABLED TRUE)
    endif()
  else()
    set(target ${name}_replay)
    add_executable(${target} ${ARG_SOURCES} replay_main.cpp)
    set(test ${target})
    add_test(NAME ${test} COMMAND ${target} ${inputs})
    # A regression that once hung must fail, not stall the test command.
    set_tests_properties(${test} PROPERTIES LABELS fuzz-replay TIMEOUT 60)
  endif()
  set_tests_properties(${test} PROPERTIES ENVIRONMENT
                       "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} vertexpipe_warnings)
  target_compile_definitions(${target} PRIVATE ${ARG_DEFINITIONS})
endfunction()

vertexpipe_add_fuzzer(fuzz_plan SOURCES fuzz_plan.cpp LIBS vertexpipe::vertexpipe)

if(TARGET vertexpipe_io)
  vertexpipe_add_fuzzer(fuzz_scene SOURCES fuzz_scene.cpp LIBS vertexpipe_io DICT scene.dict)
  # glTF is read in process (tinygltf and vertexpipe's validation, both instrumented): one target
  # per container. Every other format is read by OpenMesh or Assimp in a child process:
  # fuzz_mesh_child loads each of them through that boundary (the first byte picks the format),
  # and fuzz_answer fuzzes the parent's reader of the child's answer.
  foreach(format gltf glb)
    vertexpipe_add_fuzzer(fuzz_mesh_${format} SOURCES fuzz_mesh.cpp LIBS vertexpipe_io
                          DEFINITIONS VERTEXPIPE_FUZZ_FORMAT="${format}" DICT ${format}.dict)
  endforeach()
  vertexpipe_add_fuzzer(fuzz_mesh_child SOURCES fuzz_mesh.cpp LIBS vertexpipe_io
                        DEFINITIONS VERTEXPIPE_FUZZ_FORMAT="child")
  vertexpipe_add_fuzzer(fuzz_answer SOURCES fuzz_answer.cpp LIBS vertexpipe_io)
else()
  message(STATUS "vertexpipe: no vertexpipe_io target, so no scene or mesh fuzz targets")
endif()

# Writes the binary seeds (docs/fuzzing.md); built on request only.
if(TARGET vertexpipe_io)
  add_executable(fuzz_make_mesh_seeds EXCLUDE_FROM_ALL make_mesh_seeds.cpp)
  target_link_libraries(fuzz_make_mesh_seeds PRIVATE vertexpipe_io vertexpipe_warnings)
endif()
