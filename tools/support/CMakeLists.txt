# SPDX-License-Identifier: MIT
# What the tools, the tests and the benchmark share, and nothing installed uses: owning SoA meshes
# and procedural shapes (meshdata), accuracy metrics against the double reference (metrics), and
# mesh files, scene files and output writers (io).
foreach(support meshdata metrics io)
  if(support STREQUAL "io" AND NOT VERTEXPIPE_BUILD_IO)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${support}/CMakeLists.txt)
    add_subdirectory(${support})
  endif()
endforeach()
