# SPDX-License-Identifier: MIT
# Command-line tools: vertexpipe (run/info/describe/render), vertexpipe-accuracy, tessellation.
foreach(tool vertexpipe accuracy tessellation)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
