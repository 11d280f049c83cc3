# SPDX-License-Identifier: MIT
# Command-line tools: vertexpipe (run/info/describe/render), vertexpipe-accuracy, tessellation.
# Their support libraries (support/) are added by the top-level CMakeLists.txt, since the tests
# and the benchmark use them too.
foreach(tool vertexpipe accuracy tessellation)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
