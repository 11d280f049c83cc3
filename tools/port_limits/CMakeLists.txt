# SPDX-License-Identifier: MIT
# vertexpipe-port-limits: the instruction throughputs of one core that bound the blend
# (docs/benchmark.md, "Load slots"). x86-64, GCC or Clang; not in the default tool set.
if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  message(WARNING "vertexpipe-port-limits SKIPPED: x86-64 only")
  return()
endif()
add_executable(vertexpipe-port-limits port_limits.cpp)
target_link_libraries(vertexpipe-port-limits PRIVATE vertexpipe_warnings)
