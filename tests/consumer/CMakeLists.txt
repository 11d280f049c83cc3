# SPDX-License-Identifier: MIT
# Consumer smoke tests: vertexpipe used the two ways engines use it, each building and running
# consumer.cpp (a skinned strip checked against hand-computed values).
#  - consumer_find_package: installs this build into a temporary prefix, then find_package()
#    and pkg-config consumers against it; with the tool built, also installs the "tools"
#    component there and runs the installed `vertexpipe` on a builtin scene. Needs
#    VERTEXPIPE_INSTALL (on when top level).
#  - consumer_subdirectory: add_subdirectory() of this source tree, built as a shared library
#    (VERTEXPIPE_SHARED: hidden symbols, the export macro). It recompiles the library, so it
#    builds the scalar kernel only to keep the test command short; the find_package consumer
#    links the full multi-ISA library.
# Both pass this build's sanitizer flags to the consumer, so they run in the sanitizer leg too.
set(_vp_consumer_flags "")
if(VERTEXPIPE_SANITIZE)
  list(JOIN VERTEXPIPE_SANITIZE "," _vp_sanitizers)
  set(_vp_consumer_flags
      "-fsanitize=${_vp_sanitizers} -fno-omit-frame-pointer -fno-sanitize-recover=all")
endif()
set(_vp_build_type ${CMAKE_BUILD_TYPE})
if(NOT _vp_build_type)
  set(_vp_build_type Release)
endif()
set(_vp_consumer_args
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DGENERATOR=${CMAKE_GENERATOR} -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DBUILD_TYPE=${_vp_build_type}
    "-DCXX_FLAGS=${_vp_consumer_flags}")

if(VERTEXPIPE_INSTALL)
  set(_vp_check_tool OFF)
  if(TARGET vertexpipe_tool)
    set(_vp_check_tool ON)
  endif()
  add_test(NAME consumer_find_package
           COMMAND ${CMAKE_COMMAND} ${_vp_consumer_args} -DMODE=install
                   -DCHECK_TOOL=${_vp_check_tool}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
  set_tests_properties(consumer_find_package PROPERTIES LABELS consumer TIMEOUT 600)
else()
  message(STATUS "vertexpipe: consumer_find_package not registered (VERTEXPIPE_INSTALL is OFF)")
endif()

add_test(NAME consumer_subdirectory
         COMMAND ${CMAKE_COMMAND} ${_vp_consumer_args} -DMODE=subdirectory
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/subdirectory
                 -DSUBPROJECT_SHARED=ON -DSUBPROJECT_SCALAR_ONLY=ON
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(consumer_subdirectory PROPERTIES LABELS consumer TIMEOUT 900)
