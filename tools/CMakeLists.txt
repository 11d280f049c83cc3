# SPDX-License-Identifier: MIT
# Command-line tools: vertexpipe (run/info/describe/render), vertexpipe-accuracy, tessellation,
# and, on request only, port_limits (vertexpipe-port-limits: measured instruction throughputs)
# blend_floor (vertexpipe-blend-floor: the measured floor of the AVX2 blend) and format_floor
# (vertexpipe-format-floor: the AVX2 format stages against their loads and stores alone).
# Their support libraries (support/) are added by the top-level CMakeLists.txt, since the tests
# and the benchmark use them too.
# VERTEXPIPE_TOOLS narrows the set, e.g. for a test leg whose tests run the vertexpipe tool only.
set(VERTEXPIPE_TOOLS "vertexpipe;accuracy;tessellation"
    CACHE STRING "Which of the tools to build (with VERTEXPIPE_BUILD_TOOLS)")
foreach(tool IN LISTS VERTEXPIPE_TOOLS)
  if(NOT tool MATCHES "^(vertexpipe|accuracy|tessellation|port_limits|blend_floor|format_floor)$")
    message(FATAL_ERROR "VERTEXPIPE_TOOLS: unknown tool '${tool}'")
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
